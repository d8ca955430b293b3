// timing.cpp - the clock, statistics, buffers and timed runs of ppj_core_bench (timing.hpp).
#include "timing.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "json.hpp"

namespace ppj::bench {

namespace {

void* allocate_or_throw(std::size_t bytes, ppj::memory::Pages pages) {
    const ppj::memory::Block block = ppj::memory::allocate(bytes, pages);
    if (block.data == nullptr) {
        throw std::runtime_error("cannot allocate " + std::to_string(bytes) + " bytes");
    }
    return block.data;
}

volatile unsigned char g_sink;

}  // namespace

Stats stats_of(std::vector<double> v) {
    Stats s;
    s.all = v;
    if (v.empty()) {
        return s;
    }
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    s.median = (n % 2 == 1) ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    s.min = v.front();
    return s;
}

Buffer::Buffer(std::size_t bytes, ppj::memory::Pages pages_) : size(bytes), pages(pages_) {
    const long long fallbacks = ppj::memory::vmstat("thp_fault_fallback");
    const ppj::memory::Block block = ppj::memory::allocate(bytes, pages);
    if (block.data == nullptr) {
        throw std::runtime_error("cannot allocate " + std::to_string(bytes) + " bytes");
    }
    data = static_cast<unsigned char*>(block.data);
    alignment = block.alignment;
    huge_advice = block.huge_advice;
    std::memset(data, 0, bytes);
    huge_bytes = ppj::memory::huge_bytes(data, bytes);
    fallbacks_while_touched = fallbacks < 0 ? -1 : ppj::memory::vmstat("thp_fault_fallback") - fallbacks;
}

std::string Buffer::why_not_huge() const {
    if (pages == ppj::memory::Pages::small) {
        return "4 KiB pages asked for (MADV_NOHUGEPAGE)";
    }
    const std::string mode = ppj::memory::thp_mode();
    if (mode.empty()) {
        return "this kernel has no transparent huge pages (no /sys/kernel/mm/transparent_hugepage/enabled)";
    }
    if (mode == "never") {
        return "transparent huge pages are off (/sys/kernel/mm/transparent_hugepage/enabled: never)";
    }
    if (!huge_advice) {
        return "madvise(MADV_HUGEPAGE) failed or the buffer is under 4 MiB";
    }
    if (huge_bytes < 0) {
        return "/proc/self/smaps cannot be read";
    }
    if (static_cast<std::size_t>(huge_bytes) < size / ppj::memory::kHugePage * ppj::memory::kHugePage) {
        return "the kernel gave " + std::to_string(huge_bytes >> 20) +
               " MiB of huge pages (thp_fault_fallback rose by " + std::to_string(fallbacks_while_touched) +
               " during the first touch: no free 2 MiB pages)";
    }
    return "";
}

std::string Buffer::json() const {
    return Json::object()
        .str("pages", page_name())
        .integer("bytes", size)
        .integer("alignment", alignment)
        .boolean("huge_page_advice", huge_advice)
        .str("thp_enabled", ppj::memory::thp_mode())
        .add("huge_bytes", std::to_string(huge_bytes))
        .add("thp_fault_fallback_during_touch", std::to_string(fallbacks_while_touched))
        .str("why_not_huge", why_not_huge())
        .text();
}

std::uint64_t calibrate(double one_call_ms, double target_ms) {
    if (!(one_call_ms > 0.0)) {
        return 1000;
    }
    const double reps = std::ceil(target_ms / one_call_ms);
    return static_cast<std::uint64_t>(std::clamp(reps, 1.0, 100000.0));
}

double time_in_place(const Method& m, void* out, std::uint64_t count, std::uint64_t seed, std::uint64_t reps) {
    const auto start = Clock::now();
    for (std::uint64_t r = 0; r < reps; ++r) {
        m.run(out, count, seed);
    }
    const double ms = ms_since(start);
    g_sink = static_cast<unsigned char*>(out)[0];
    return ms / static_cast<double>(reps);
}

double time_e2e(const Method& m, std::size_t bytes, std::uint64_t count, std::uint64_t seed, std::uint64_t reps) {
    if (reps == 1) {
        const auto start = Clock::now();
        void* p = allocate_or_throw(bytes, m.pages);
        m.run(p, count, seed);
        const double ms = ms_since(start);
        g_sink = static_cast<unsigned char*>(p)[bytes - 1];
        ppj::memory::release(p);
        return ms;
    }
    const auto start = Clock::now();
    for (std::uint64_t r = 0; r < reps; ++r) {
        void* p = allocate_or_throw(bytes, m.pages);
        m.run(p, count, seed);
        g_sink = static_cast<unsigned char*>(p)[bytes - 1];
        ppj::memory::release(p);
    }
    return ms_since(start) / static_cast<double>(reps);
}

}  // namespace ppj::bench
