// methods.cpp - the timed methods of ppj_core_bench (methods.hpp).
#include "methods.hpp"

#include <algorithm>
#include <cstring>
#include <map>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "inline_sample.hpp"
#include "paper_pj.hpp"

namespace ppj::bench {

namespace {

Method backend_method(const std::string& name, const std::string& backend, ppj::Kernel kernel, ppj::DType dtype,
                      const std::string& what, ppj::Algorithm algorithm = ppj::Algorithm::pj1,
                      std::uint32_t dimensions = 0) {
    Method m;
    m.name = name;
    m.what = what;
    m.pj1 = algorithm == ppj::Algorithm::pj1;
    m.pmj02 = algorithm == ppj::Algorithm::pmj02;
    m.dimensions = dimensions;
    m.bytes_per_sample = std::max<std::size_t>(1, dimensions) * 2 * ppj::dtype_size(dtype);
    try {
        ppj::Backend& b = ppj::backend(backend);
        m.what += " [" + b.device() + "]";
        m.run = [&b, kernel, dtype, algorithm, dimensions, bytes = m.bytes_per_sample](void* out, std::uint64_t count,
                                                                                       std::uint64_t seed) {
            const ppj::Request r = ppj::request_of(algorithm, count, 0, dimensions, dtype, kernel);
            ppj::generate_into(b.name(), &seed, 1, r, out, static_cast<std::size_t>(count) * bytes);
        };
    } catch (const std::exception& e) {
        m.available = false;
        m.reason = e.what();
    }
    return m;
}

#if defined(__SSE2__)
// Fills `bytes` at `out` with `value`: 16-byte non-temporal stores for the aligned middle.
void stream_fill(void* out, std::size_t bytes, unsigned char value) {
    auto* p = static_cast<unsigned char*>(out);
    const std::size_t head = std::min(bytes, (16 - (reinterpret_cast<std::uintptr_t>(p) & 15)) & 15);
    std::memset(p, value, head);
    const __m128i v = _mm_set1_epi8(static_cast<char>(value));
    std::size_t i = head;
    for (; i + 16 <= bytes; i += 16) {
        _mm_stream_si128(reinterpret_cast<__m128i*>(p + i), v);
    }
    std::memset(p + i, value, bytes - i);
    _mm_sfence();
}
#endif

Method paper_method(const std::string& name) {
    Method m;
    m.name = name;
    m.what =
        "the published PJ loop as the seed paper timed it: double coordinates, drand48, one thread "
        "(writes 16 bytes per sample)";
    m.bytes_per_sample = 16;
    m.run = [](void* out, std::uint64_t count, std::uint64_t seed) {
        ppj::bench::paper_pj<double>(count, static_cast<long>(seed), static_cast<double*>(out));
    };
    return m;
}

// The cpu backend's kernels and code path with a pool of one thread: the figure per core.
Method one_thread_method(const std::string& name, ppj::DType dtype) {
    Method m;
    m.name = name;
    m.what = std::string("backend cpu on one thread [") + ppj::cpu::best_kernels().name + "]";
    m.pj1 = true;
    m.bytes_per_sample = 2 * ppj::dtype_size(dtype);
    m.run = [dtype](void* out, std::uint64_t count, std::uint64_t seed) {
        static ppj::ThreadPool one_thread(1);
        ppj::cpu::generate(ppj::cpu::best_kernels(), one_thread, &seed, 1,
                           ppj::request_of(ppj::Algorithm::pj1, count, 0, 0, dtype), out);
    };
    return m;
}

// ppj/sample.hpp as a renderer calls it: one sample at a time, one thread.
Method inline_method(const std::string& name, ppj::DType dtype) {
    const bool pj1 = name == "inline-pj1";
    Method m;
    m.name = name;
    m.what = pj1 ? "ppj/sample.hpp inline, ppj::pj1::Sequence(seed)(i) per sample, one thread"
                 : "ppj/sample.hpp inline, ppj::pmj02::Sequence(seed)(i) per sample (pmj02-1), one thread";
    m.pj1 = pj1;
    m.pmj02 = !pj1;
    m.bytes_per_sample = 2 * ppj::dtype_size(dtype);
    m.run = [pj1, dtype](void* out, std::uint64_t count, std::uint64_t seed) {
        (pj1 ? ppj::bench::inline_pj1 : ppj::bench::inline_pmj02)(out, count, seed, dtype);
    };
    return m;
}

Method memset_method(const std::string& name, ppj::DType dtype) {
    Method m;
    m.name = name;
    m.what = name == "memset" ? "memset of the same bytes into the same buffer (the floor; 2 MiB pages)"
                              : "memset of the same bytes into a buffer of 4 KiB pages (MADV_NOHUGEPAGE)";
    m.pages = name == "memset" ? ppj::memory::Pages::automatic : ppj::memory::Pages::small;
    m.bytes_per_sample = 2 * ppj::dtype_size(dtype);
    m.run = [bytes = m.bytes_per_sample](void* out, std::uint64_t count, std::uint64_t seed) {
        std::memset(out, static_cast<int>(seed & 0x7f), static_cast<std::size_t>(count) * bytes);
    };
    return m;
}

Method streaming_method(const std::string& name, ppj::DType dtype) {
    Method m;
    m.name = name;
    m.what =
        "the same bytes written with non-temporal (streaming) stores, one thread: the floor for a "
        "writer that bypasses the cache";
    m.bytes_per_sample = 2 * ppj::dtype_size(dtype);
#if defined(__SSE2__)
    m.run = [bytes = m.bytes_per_sample](void* out, std::uint64_t count, std::uint64_t seed) {
        stream_fill(out, static_cast<std::size_t>(count) * bytes, static_cast<unsigned char>(seed & 0x7f));
    };
#else
    m.available = false;
    m.reason = "no SSE2 streaming stores on this target";
#endif
    return m;
}

using Maker = std::function<Method(const std::string& name, ppj::DType dtype)>;

Maker on_backend(const char* backend, ppj::Kernel kernel, const char* what,
                 ppj::Algorithm algorithm = ppj::Algorithm::pj1, std::uint32_t dimensions = 0) {
    return [=](const std::string& name, ppj::DType dtype) {
        return backend_method(name, backend, kernel, dtype, what, algorithm, dimensions);
    };
}

// Each method's maker, by name (every name of all_methods()).
const std::map<std::string, Maker>& makers() {
    using ppj::Algorithm;
    using ppj::Kernel;
    static const std::map<std::string, Maker> table = {
        {"paper-cpu-pj", [](const std::string& name, ppj::DType) { return paper_method(name); }},
        {"cpu-reference", on_backend("cpu-reference", Kernel::level, "backend cpu-reference (the specification loop)")},
        {"cpu", on_backend("cpu", Kernel::automatic, "backend cpu")},
        {"cpu-1t", one_thread_method},
        {"cpu-index", on_backend("cpu", Kernel::index, "backend cpu, index kernel")},
        {"vulkan-level", on_backend("vulkan", Kernel::level, "backend vulkan, level kernel (the seed paper's method)")},
        {"vulkan-index", on_backend("vulkan", Kernel::index, "backend vulkan, index kernel")},
        {"cpu-reference-pmj02", on_backend("cpu-reference", Kernel::automatic,
                                           "pmj02-1, backend cpu-reference (the readable loops)", Algorithm::pmj02)},
        {"cpu-pmj02", on_backend("cpu", Kernel::automatic, "pmj02-1, backend cpu", Algorithm::pmj02)},
        {"vulkan-pmj02", on_backend("vulkan", Kernel::automatic, "pmj02-1, backend vulkan", Algorithm::pmj02)},
        {"cpu-d4", on_backend("cpu", Kernel::automatic, "pj-1, 4 padded pairs per sample (dimensions=4), backend cpu",
                              Algorithm::pj1, 4)},
        {"cpu-pmj02-d4",
         on_backend("cpu", Kernel::automatic, "pmj02-1, 4 padded pairs per sample (dimensions=4), backend cpu",
                    Algorithm::pmj02, 4)},
        {"inline-pj1", inline_method},
        {"inline-pmj02", inline_method},
        {"memset", memset_method},
        {"memset-4k", memset_method},
        {"memset-nt", streaming_method},
    };
    return table;
}

}  // namespace

ppj::Algorithm algorithm_of(const Method& m) {
    return m.pmj02 ? ppj::Algorithm::pmj02 : ppj::Algorithm::pj1;
}

std::vector<Method> make_methods(const Options& o) {
    std::vector<Method> methods;
    for (const auto& name : o.methods) {
        const auto maker = makers().find(name);
        if (maker != makers().end()) {
            methods.push_back(maker->second(name, o.dtype));
        }
    }
    return methods;
}

}  // namespace ppj::bench
