// options.hpp - the command line of ppj_core_bench: its options, their defaults per mode, and
// the parser that checks each one (a bad one is ppj::InvalidArgument naming the allowed range).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ppj/ppj.hpp"

namespace ppj::bench {

struct Options {
    bool quick = false;
    std::uint64_t runs = 0;  // 0: the mode's default
    std::uint64_t min_level = 2;
    std::uint64_t max_level = 0;  // 0: the mode's default
    bool max_level_given = false;
    std::vector<std::uint64_t> counts;
    ppj::DType dtype = ppj::DType::float32;
    std::vector<std::string> methods;
    std::uint64_t seed = 1;
    std::uint64_t seeds = 0;
    std::uint64_t count = 0;
    double target_ms = 1.0;
    bool e2e = true;
    bool one_time = true;
    bool verify = true;
    bool progress = false;
    std::string json_path;
    std::string out_path;
    std::string mode = "time";  // time, exactness, points, one-time-child
    std::string mode_arg;
};

// Every timed method's name, in the order of the tables.
const std::vector<std::string>& all_methods();

// The options of argv, with the mode's defaults filled in; --help prints the help and exits 0.
Options parse(int argc, char** argv);

}  // namespace ppj::bench
