// one_time.hpp - the one-time costs of the Vulkan backend, measured in child processes of
// ppj_core_bench: the backend's context alone (instance and device, core/src/vulkan/context.cpp),
// and the whole backend with an empty shader cache (cold) and with a filled one (warm).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace ppj::bench {

struct OneTime {
    std::string json = "null";
    std::vector<std::string> lines;  // for the printed report
};

// `repeats` children of each kind; tick() after each (the progress count).
OneTime measure_one_time(int repeats, const std::function<void()>& tick);

// How many children measure_one_time(3, ...) runs (for the progress total).
int one_time_children(int repeats);

// The child's side (ppj_core_bench --one-time-child KIND): "key value" lines on stdout, an
// "error ..." line when it cannot measure; exit status 0 either way.
int one_time_child(const std::string& kind);

}  // namespace ppj::bench
