// validation.hpp - what the Khronos validation layer said to the Vulkan backend, for the tests.
//
// With PPJ_VULKAN_VALIDATION=1 the backend enables VK_LAYER_KHRONOS_validation and a
// VK_EXT_debug_utils messenger that records every warning and error message here.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace ppj {

// Validation warnings and errors seen since the process started (0 when validation is off).
std::size_t vulkan_validation_messages();

// The text of the last such message ("" when there was none).
std::string vulkan_validation_last_message();

// Whether the running Vulkan backend was made with the validation layer on.
bool vulkan_validation_enabled();

// generate() calls whose shader wrote straight into the caller's memory, imported with
// VK_EXT_external_memory_host (uint32/float32 output whose chunks are aligned as the driver asks).
std::size_t vulkan_direct_writes();

// One-time costs of the Vulkan backend, in milliseconds, measured in make_vulkan_backend().
struct VulkanSetupTimes {
    double instance_ms = 0;        // vkCreateInstance (+ messenger)
    double device_ms = 0;          // device choice and vkCreateDevice
    double pipelines_ms = 0;       // shader modules and both compute pipelines
    double first_dispatch_ms = 0;  // one small request per kernel (llvmpipe JIT-compiles here)
};
VulkanSetupTimes vulkan_setup_times();

// The backend's side of the counters above (validation.cpp).
namespace vk {

void note_validation_message(const char* text);
void note_validation_enabled();
void note_direct_write();
void note_setup_time(double VulkanSetupTimes::*field, double ms);

// Milliseconds since `start`, for the setup times.
inline double ms_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace vk

}  // namespace ppj
