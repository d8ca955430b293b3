// main.cpp - ppj_core_bench: the seed paper's Table 1 on this machine, the exactness check, and
// the published loop's raw points (bench/README.md). This file is the run loop: the options,
// then one mode; every job is a file of bench/core/:
//
//   options.*        the command line and its checks          json.*     the JSON writer
//   methods.*        the timed methods                        timing.*   clock, stats, buffers, timed runs
//   time_mode.cpp    the timing mode's runs                   time_report.*  its tables and JSON document
//   one_time.*       the Vulkan one-time costs (child processes)
//   exactness_mode.cpp  stratification and net counts         points_mode.cpp  raw points
//   machine.*        date, machine and backends of a document
//
// The core's internals come through one header, core/src/internal.hpp.
//
//   ppj_core_bench [--quick] [--runs N] [--dtype D] [--methods A,B] [--json FILE] ...   time the methods
//   ppj_core_bench --exactness [--seeds N] [--json FILE]      stratification failures at 4^8..4^12
//   ppj_core_bench --points METHOD --count N [--seed S] [--seeds K]   raw float64 points on stdout
//
// Timing: every (count, run) pass times each method once, in an order that rotates from run to
// run, so slow drifts of a shared machine fall on all methods alike; each timed call follows one
// untimed call of the same method (the steady state of a loop of its calls); median and minimum
// over the runs are reported. Output goes into one buffer allocated and touched before any
// timing, as the Python package allocates its arrays (2 MiB aligned, huge-page advice:
// memory.hpp); memset-4k alone writes into a buffer of 4 KiB pages. A second, end-to-end figure
// allocates a fresh buffer per call the same way (allocation + first-touch page faults
// included, as a caller who asks for a new array pays). Small counts repeat the call inside one
// timed run (the per-call time is reported). One-time costs of the Vulkan backend are measured in
// child processes: instance + device creation by the backend's context, and backend creation with
// an empty shader cache (cold) and with a filled one (warm).
#include <cstdio>
#include <exception>

#include "modes.hpp"
#include "one_time.hpp"
#include "options.hpp"

int main(int argc, char** argv) {
    try {
        const ppj::bench::Options o = ppj::bench::parse(argc, argv);
        if (o.mode == "one-time-child") {
            return ppj::bench::one_time_child(o.mode_arg);
        }
        if (o.mode == "exactness") {
            return ppj::bench::exactness_mode(o);
        }
        if (o.mode == "points") {
            return ppj::bench::points_mode(o);
        }
        return ppj::bench::time_mode(o);
    } catch (const ppj::InvalidArgument& e) {
        std::fprintf(stderr, "ppj_core_bench: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ppj_core_bench: error: %s\n", e.what());
        return 1;
    }
}
