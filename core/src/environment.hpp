// environment.hpp - tuning settings of the core read from the environment.
//
// These are soft settings (PPJ_CPU_THREADS, PPJ_CPU_ISA, PPJ_AUTO_GPU_MIN_SAMPLES): a value that
// cannot be used is reported once on stderr, naming the variable and the allowed values, and the
// default is kept. A library must not stop a process over a tuning knob.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

namespace ppj {

inline void warn_setting(const char* name, const char* value, const std::string& allowed) {
    std::fprintf(stderr, "ppj: ignoring %s=%s (allowed: %s)\n", name, value, allowed.c_str());
}

// A decimal number in [min, max], or nothing when the variable is unset or empty.
inline std::optional<std::uint64_t> env_number(const char* name, std::uint64_t min, std::uint64_t max) {
    const char* text = std::getenv(name);
    if (text == nullptr || *text == '\0') {
        return std::nullopt;
    }
    char* end = nullptr;
    const unsigned long long value = std::strtoull(text, &end, 10);
    if (*text == '-' || end == text || *end != '\0' || value < min || value > max) {
        warn_setting(name, text, "a whole number in " + std::to_string(min) + ".." + std::to_string(max));
        return std::nullopt;
    }
    return static_cast<std::uint64_t>(value);
}

}  // namespace ppj
