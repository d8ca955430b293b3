// validation.cpp - the process-wide counters of validation.hpp: validation messages, direct
// writes and the setup times of the last Vulkan backend made.
#include "validation.hpp"

#include <atomic>
#include <mutex>

namespace ppj {

namespace {

std::atomic<std::size_t> g_validation_messages{0};
std::atomic<bool> g_validation_enabled{false};
std::mutex g_validation_mutex;
std::string g_validation_last;
std::mutex g_setup_mutex;
VulkanSetupTimes g_setup_times;
std::atomic<std::size_t> g_direct_writes{0};

}  // namespace

namespace vk {

void note_validation_message(const char* text) {
    std::lock_guard<std::mutex> lock(g_validation_mutex);
    g_validation_last = text != nullptr ? text : "(no text)";
    g_validation_messages.fetch_add(1);
}

void note_validation_enabled() {
    g_validation_enabled = true;
}

void note_direct_write() {
    g_direct_writes.fetch_add(1);
}

void note_setup_time(double VulkanSetupTimes::*field, double ms) {
    std::lock_guard<std::mutex> lock(g_setup_mutex);
    g_setup_times.*field = ms;
}

}  // namespace vk

std::size_t vulkan_validation_messages() {
    return g_validation_messages.load();
}

std::string vulkan_validation_last_message() {
    std::lock_guard<std::mutex> lock(g_validation_mutex);
    return g_validation_last;
}

bool vulkan_validation_enabled() {
    return g_validation_enabled.load();
}

VulkanSetupTimes vulkan_setup_times() {
    std::lock_guard<std::mutex> lock(g_setup_mutex);
    return g_setup_times;
}

std::size_t vulkan_direct_writes() {
    return g_direct_writes.load();
}

}  // namespace ppj
