// handles.hpp - small RAII owners for Vulkan handles and the VkResult check of the Vulkan backend.
//
// Every VkResult goes through check(), which turns a failure into ppj::BackendError naming the
// call and the result (e.g. "vkAllocateMemory: VK_ERROR_OUT_OF_DEVICE_MEMORY"); the library
// never exits the process.
#pragma once

#include <string>
#include <utility>

#include "loader.hpp"
#include "ppj/ppj.hpp"

namespace ppj::vk {

const char* result_name(VkResult result) noexcept;

// Throws BackendError("<call>: <VkResult name>") unless result is VK_SUCCESS.
inline void check(VkResult result, const char* call) {
    if (result != VK_SUCCESS) {
        throw BackendError(std::string(call) + ": " + result_name(result));
    }
}

// Owns one handle of type H whose destroy function takes (parent, handle, allocator); a null
// parent type (void) stands for handles destroyed without a parent (VkInstance, VkDevice).
// Destroy is the address of the table's entry (loader.hpp), read when the handle is destroyed.
template <typename Parent, typename H, void (**Destroy)(Parent, H, const VkAllocationCallbacks*)>
class Owned {
  public:
    Owned() = default;
    Owned(Parent parent, H handle) noexcept : parent_(parent), handle_(handle) {}
    ~Owned() { reset(); }
    Owned(Owned&& other) noexcept
        : parent_(other.parent_), handle_(std::exchange(other.handle_, static_cast<H>(VK_NULL_HANDLE))) {}
    Owned& operator=(Owned&& other) noexcept {
        if (this != &other) {
            reset();
            parent_ = other.parent_;
            handle_ = std::exchange(other.handle_, static_cast<H>(VK_NULL_HANDLE));
        }
        return *this;
    }
    Owned(const Owned&) = delete;
    Owned& operator=(const Owned&) = delete;

    H get() const noexcept { return handle_; }
    explicit operator bool() const noexcept { return handle_ != static_cast<H>(VK_NULL_HANDLE); }
    void reset() noexcept {
        if (handle_ != static_cast<H>(VK_NULL_HANDLE)) {
            (*Destroy)(parent_, handle_, nullptr);
            handle_ = static_cast<H>(VK_NULL_HANDLE);
        }
    }

  private:
    Parent parent_{};
    H handle_ = static_cast<H>(VK_NULL_HANDLE);
};

// Handles without a parent.
template <typename H, void (**Destroy)(H, const VkAllocationCallbacks*)>
class Root {
  public:
    Root() = default;
    explicit Root(H handle) noexcept : handle_(handle) {}
    ~Root() { reset(); }
    Root(Root&& other) noexcept : handle_(std::exchange(other.handle_, static_cast<H>(VK_NULL_HANDLE))) {}
    Root& operator=(Root&& other) noexcept {
        if (this != &other) {
            reset();
            handle_ = std::exchange(other.handle_, static_cast<H>(VK_NULL_HANDLE));
        }
        return *this;
    }
    Root(const Root&) = delete;
    Root& operator=(const Root&) = delete;

    H get() const noexcept { return handle_; }
    void reset() noexcept {
        if (handle_ != static_cast<H>(VK_NULL_HANDLE)) {
            (*Destroy)(handle_, nullptr);
            handle_ = static_cast<H>(VK_NULL_HANDLE);
        }
    }

  private:
    H handle_ = static_cast<H>(VK_NULL_HANDLE);
};

using Instance = Root<VkInstance, &vkDestroyInstance>;
using Device = Root<VkDevice, &vkDestroyDevice>;
using Buffer = Owned<VkDevice, VkBuffer, &vkDestroyBuffer>;
using Memory = Owned<VkDevice, VkDeviceMemory, &vkFreeMemory>;
using ShaderModule = Owned<VkDevice, VkShaderModule, &vkDestroyShaderModule>;
using DescriptorSetLayout = Owned<VkDevice, VkDescriptorSetLayout, &vkDestroyDescriptorSetLayout>;
using PipelineLayout = Owned<VkDevice, VkPipelineLayout, &vkDestroyPipelineLayout>;
using Pipeline = Owned<VkDevice, VkPipeline, &vkDestroyPipeline>;
using PipelineCache = Owned<VkDevice, VkPipelineCache, &vkDestroyPipelineCache>;
using DescriptorPool = Owned<VkDevice, VkDescriptorPool, &vkDestroyDescriptorPool>;
using CommandPool = Owned<VkDevice, VkCommandPool, &vkDestroyCommandPool>;
using Fence = Owned<VkDevice, VkFence, &vkDestroyFence>;

}  // namespace ppj::vk
