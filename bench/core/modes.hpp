// modes.hpp - the modes of ppj_core_bench, each in its own file: timing (time_mode.cpp, its
// tables and JSON in time_report.cpp), exactness (exactness_mode.cpp) and points
// (points_mode.cpp); main.cpp picks one from the options. Each returns the exit status.
#pragma once

#include "options.hpp"

namespace ppj::bench {

int time_mode(const Options& o);
int exactness_mode(const Options& o);
int points_mode(const Options& o);

}  // namespace ppj::bench
