// timing.hpp - how ppj_core_bench times a method: the clock, the statistics of the runs, the
// buffers (allocated and touched as the Python package allocates its arrays), the calibration of
// calls per run, and one timed run in place or end to end.
#pragma once

#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "methods.hpp"

namespace ppj::bench {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Stats {
    double median = NAN;
    double min = NAN;
    std::vector<double> all;
};

// The median, the minimum and every value of `v` (NaN for none).
Stats stats_of(std::vector<double> v);

// The runs of one method at one count.
struct Point {
    std::string method;
    std::uint64_t count = 0;
    std::uint64_t reps = 1;        // calls per timed run (in place)
    std::uint64_t e2e_reps = 1;    // calls per timed run (end to end)
    std::vector<double> in_place;  // ms per call, one per run
    std::vector<double> e2e;
    std::string error;
};

// A buffer of `bytes` allocated as the Python package allocates its arrays (or of 4 KiB pages),
// every page written; what the kernel gave it is read back after the first touch.
struct Buffer {
    Buffer(std::size_t bytes, ppj::memory::Pages pages_);
    ~Buffer() { ppj::memory::release(data); }
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    const char* page_name() const { return pages == ppj::memory::Pages::small ? "4 KiB" : "2 MiB"; }
    // Why the huge-page buffer is not (all) huge pages, or "" when it is.
    std::string why_not_huge() const;
    std::string json() const;

    unsigned char* data = nullptr;
    std::size_t size = 0;
    ppj::memory::Pages pages;
    std::size_t alignment = 0;
    bool huge_advice = false;
    long long huge_bytes = -1;  // from /proc/self/smaps after the first touch; -1: unknown
    long long fallbacks_while_touched = -1;
};

// Calls per timed run so that one run lasts about target_ms (at least 1).
std::uint64_t calibrate(double one_call_ms, double target_ms);

// Time one run of `reps` calls into the preallocated buffer; ms per call.
double time_in_place(const Method& m, void* out, std::uint64_t count, std::uint64_t seed, std::uint64_t reps);

// Time one run of `reps` calls, each into a fresh buffer allocated as the Python package does
// (memory.hpp); ms per call. The clock covers the allocation and the generation; the free is
// outside it when reps == 1 (large buffers).
double time_e2e(const Method& m, std::size_t bytes, std::uint64_t count, std::uint64_t seed, std::uint64_t reps);

}  // namespace ppj::bench
