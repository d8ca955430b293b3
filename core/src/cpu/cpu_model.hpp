// cpu_model.hpp - the processor's model name, for backend "cpu"'s device() and the benchmark.
#pragma once

#include <fstream>
#include <string>

namespace ppj {

// The first "model name" of /proc/cpuinfo, or "unknown CPU" where there is none (some ARM
// kernels, other systems).
inline std::string cpu_model() {
    std::ifstream cpuinfo("/proc/cpuinfo");
    std::string line;
    while (std::getline(cpuinfo, line)) {
        if (line.rfind("model name", 0) != 0) {
            continue;
        }
        const auto colon = line.find(':');
        const auto begin = colon == std::string::npos ? colon : line.find_first_not_of(" \t", colon + 1);
        if (begin != std::string::npos) {
            return line.substr(begin, line.find_last_not_of(" \t\r") + 1 - begin);
        }
    }
    return "unknown CPU";
}

}  // namespace ppj
