// memory.hpp - sample buffers: the one allocation rule of the Python package and the benchmark.
//
// Large buffers are aligned to 2 MiB and advised MADV_HUGEPAGE, so the kernel backs them with
// transparent huge pages where it can: the first touch faults once per 2 MiB instead of once
// per 4 KiB, and the TLB covers the whole buffer, which makes a pass over a 32 MiB buffer
// about three times faster than over 4 KiB pages on the development machine. The benchmark also
// allocates a 4 KiB-page buffer (MADV_NOHUGEPAGE) to report both floors, and reads back from
// /proc/self/smaps which pages it was given.
//
// Spare blocks. Fresh huge pages cost more than the samples written into them (the kernel clears
// every 2 MiB page on its first touch, and under a hypervisor the host may have to back it first:
// a new 8 MiB array took 8-37 ms where generating into it takes 0.5 ms on the development
// machine). So a huge-page block the Python package is done with is kept, up to PPJ_SPARE_BYTES
// (default 64 MiB) in all, for the next array of a close size, as the C allocator keeps freed
// memory below its trim threshold for the next malloc.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "environment.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace ppj::memory {

inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

enum class Pages {
    automatic,  // huge pages from 4 MiB (the Python package's arrays)
    small,      // 4 KiB pages, even where the kernel would give huge pages unasked
};

struct Block {
    void* data = nullptr;       // nullptr when the allocation failed; free with release()
    std::size_t size = 0;       // bytes allocated: the request rounded up to the alignment
    std::size_t alignment = 0;  // 2 MiB, 4096 or 64
    bool huge_advice = false;   // MADV_HUGEPAGE was given
};

// `bytes` (0 allowed) of uninitialised memory: from 4 MiB aligned to 2 MiB with huge-page
// advice, from 64 KiB aligned to a page (a backend may map it), else to a cache line.
inline Block allocate(std::size_t bytes, Pages pages = Pages::automatic) noexcept {
    Block block;
    block.alignment = pages == Pages::small || bytes < 2 * kHugePage
                          ? (bytes >= (std::size_t{1} << 16) || pages == Pages::small ? 4096 : 64)
                          : kHugePage;
    std::size_t size = bytes == 0 ? block.alignment : bytes;
    if (size > std::numeric_limits<std::size_t>::max() - block.alignment) {
        return block;
    }
    size = (size + block.alignment - 1) / block.alignment * block.alignment;
    block.data = std::aligned_alloc(block.alignment, size);
    if (block.data == nullptr) {
        return block;
    }
    block.size = size;
#if defined(MADV_HUGEPAGE) && defined(MADV_NOHUGEPAGE)
    // Advice only: the kernel may still give 4 KiB pages (huge pages off, or none free).
    if (block.alignment == kHugePage) {
        block.huge_advice = madvise(block.data, size, MADV_HUGEPAGE) == 0;
    } else if (pages == Pages::small) {
        (void)madvise(block.data, size, MADV_NOHUGEPAGE);
    }
#endif
    return block;
}

inline void release(void* data) noexcept {
    std::free(data);
}

// Freed huge-page blocks kept for reuse: at most `limit` bytes in all, the oldest freed first
// when a new one does not fit. A block serves a request of `bytes` when it is at least that large
// and at most twice it (the smallest such block), so a small array never pins a large block.
class Spares {
  public:
    static constexpr std::size_t kDefaultLimit = std::size_t{64} << 20;

    explicit Spares(std::size_t limit) : limit_(limit) {}
    Spares(const Spares&) = delete;
    Spares& operator=(const Spares&) = delete;
    ~Spares() { clear(); }

    // The process-wide spares of the Python package, limited by PPJ_SPARE_BYTES (0 turns reuse off).
    static Spares& process() {
        static Spares spares(
            static_cast<std::size_t>(env_number("PPJ_SPARE_BYTES", 0, std::uint64_t{1} << 40).value_or(kDefaultLimit)));
        return spares;
    }

    // A kept block of [bytes, 2 * bytes], taken out of the spares, or an empty Block.
    Block take(std::size_t bytes) {
        const std::lock_guard<std::mutex> lock(mutex_);
        auto best = blocks_.end();
        for (auto it = blocks_.begin(); it != blocks_.end(); ++it) {
            if (it->size >= bytes && it->size / 2 <= bytes && (best == blocks_.end() || it->size < best->size)) {
                best = it;
            }
        }
        if (best == blocks_.end()) {
            return {};
        }
        const Block block = *best;
        blocks_.erase(best);
        bytes_ -= block.size;
        return block;
    }

    // Keeps a huge-page block for reuse, or frees it when it is larger than the limit.
    void keep(const Block& block) {
        if (block.size > limit_ || block.alignment != kHugePage) {
            release(block.data);
            return;
        }
        std::vector<void*> evicted;
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            // Room first, so that nothing below can throw with a block out of the list.
            blocks_.reserve(blocks_.size() + 1);
            evicted.reserve(blocks_.size());
            while (bytes_ + block.size > limit_) {
                evicted.push_back(blocks_.front().data);
                bytes_ -= blocks_.front().size;
                blocks_.erase(blocks_.begin());
            }
            blocks_.push_back(block);
            bytes_ += block.size;
        }
        for (void* data : evicted) {
            release(data);
        }
    }

    void clear() {
        std::vector<Block> all;
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            all.swap(blocks_);
            bytes_ = 0;
        }
        for (const Block& block : all) {
            release(block.data);
        }
    }

    std::size_t limit() const noexcept { return limit_; }
    std::size_t bytes() const {
        const std::lock_guard<std::mutex> lock(mutex_);
        return bytes_;
    }
    std::size_t count() const {
        const std::lock_guard<std::mutex> lock(mutex_);
        return blocks_.size();
    }

  private:
    const std::size_t limit_;
    mutable std::mutex mutex_;
    std::vector<Block> blocks_;  // oldest first
    std::size_t bytes_ = 0;
};

// allocate(bytes), from the spares when one fits (its pages are already there).
inline Block reuse_or_allocate(std::size_t bytes, Spares& spares = Spares::process()) noexcept {
    if (bytes >= 2 * kHugePage && spares.limit() != 0) {
        try {
            const Block block = spares.take(bytes);
            if (block.data != nullptr) {
                return block;
            }
        } catch (...) {  // a lock that cannot be taken: allocate afresh
        }
    }
    return allocate(bytes);
}

// The end of a block from reuse_or_allocate: kept as a spare when it is a huge-page block, else freed.
inline void recycle(const Block& block, Spares& spares = Spares::process()) noexcept {
    try {
        spares.keep(block);
    } catch (...) {  // no memory to remember it: free it
        release(block.data);
    }
}

// The transparent huge page mode of the kernel: "always", "madvise", "never", or "" where
// the kernel has none (or it cannot be read).
inline std::string thp_mode() {
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(in, line);
    const auto open = line.find('[');
    const auto close = line.find(']', open);
    return open == std::string::npos || close == std::string::npos ? "" : line.substr(open + 1, close - open - 1);
}

// A /proc/vmstat counter (thp_fault_alloc, thp_fault_fallback, ...), or -1 when absent.
inline long long vmstat(const std::string& name) {
    std::ifstream in("/proc/vmstat");
    std::string key;
    long long value = 0;
    while (in >> key >> value) {
        if (key == name) {
            return value;
        }
    }
    return -1;
}

// How many bytes of [data, data + bytes) the kernel backs with huge pages now, from the
// AnonHugePages lines of /proc/self/smaps (the advised range is a mapping of its own); -1
// where smaps cannot be read.
inline long long huge_bytes(const void* data, std::size_t bytes) {
    std::ifstream in("/proc/self/smaps");
    if (!in) {
        return -1;
    }
    const auto lo = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t hi = lo + bytes;
    long long total = 0;
    bool inside = false;
    std::string line;
    while (std::getline(in, line)) {
        const auto dash = line.find('-');
        const auto space = line.find(' ');
        if (dash != std::string::npos && space != std::string::npos && dash < space &&
            line.find_first_not_of("0123456789abcdef") == dash) {
            const std::uintptr_t start = std::stoull(line.substr(0, dash), nullptr, 16);
            const std::uintptr_t end = std::stoull(line.substr(dash + 1, space - dash - 1), nullptr, 16);
            inside = start < hi && lo < end;
            continue;
        }
        if (inside && line.rfind("AnonHugePages:", 0) == 0) {
            std::istringstream fields(line.substr(14));
            long long kib = 0;
            fields >> kib;
            total += kib * 1024;
        }
    }
    return total;
}

}  // namespace ppj::memory
