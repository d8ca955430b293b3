// loader.hpp - the Vulkan loader, opened at run time, and the table of the functions the backend calls.
//
// The core does not link the loader: load_loader() opens libvulkan.so.1 with dlopen (the name
// PPJ_VULKAN_LOADER gives, when set) and resolves vkGetInstanceProcAddr from it, then the global
// functions through it; load_instance_functions() resolves every other function of the table
// through vkGetInstanceProcAddr(instance, ...) (the loader's dispatching entry points, valid for
// every instance and device of the process). So a program or a wheel built with Vulkan starts
// where no loader is installed: the backend is unavailable and says why, and the CPU backends work.
//
// The table is namespace-scope function pointers named as the Vulkan commands (ppj::vk::vkX),
// so the backend's code in ppj::vk calls them as it would call the prototypes. The core's Vulkan
// sources are compiled with VK_NO_PROTOTYPES: a command missing from the table is a compile error.
#pragma once

#if !defined(VULKAN_H_) && !defined(VK_NO_PROTOTYPES)
#define VK_NO_PROTOTYPES
#endif
#include <vulkan/vulkan.h>

namespace ppj::vk {

// Resolved with vkGetInstanceProcAddr(NULL, ...), before any instance exists.
#define PPJ_VK_GLOBAL_FUNCTIONS(X)        \
    X(vkEnumerateInstanceVersion)         \
    X(vkEnumerateInstanceLayerProperties) \
    X(vkCreateInstance)

// Resolved with vkGetInstanceProcAddr(instance, ...): instance and device commands alike.
#define PPJ_VK_INSTANCE_FUNCTIONS(X)               \
    X(vkDestroyInstance)                           \
    X(vkEnumeratePhysicalDevices)                  \
    X(vkGetPhysicalDeviceProperties)               \
    X(vkGetPhysicalDeviceProperties2)              \
    X(vkGetPhysicalDeviceFeatures)                 \
    X(vkGetPhysicalDeviceQueueFamilyProperties)    \
    X(vkGetPhysicalDeviceMemoryProperties)         \
    X(vkGetPhysicalDeviceExternalBufferProperties) \
    X(vkEnumerateDeviceExtensionProperties)        \
    X(vkCreateDevice)                              \
    X(vkGetDeviceProcAddr)                         \
    X(vkDestroyDevice)                             \
    X(vkGetDeviceQueue)                            \
    X(vkDeviceWaitIdle)                            \
    X(vkCreateBuffer)                              \
    X(vkDestroyBuffer)                             \
    X(vkGetBufferMemoryRequirements)               \
    X(vkAllocateMemory)                            \
    X(vkFreeMemory)                                \
    X(vkMapMemory)                                 \
    X(vkBindBufferMemory)                          \
    X(vkCreateShaderModule)                        \
    X(vkDestroyShaderModule)                       \
    X(vkCreateDescriptorSetLayout)                 \
    X(vkDestroyDescriptorSetLayout)                \
    X(vkCreatePipelineLayout)                      \
    X(vkDestroyPipelineLayout)                     \
    X(vkCreateComputePipelines)                    \
    X(vkDestroyPipeline)                           \
    X(vkDestroyPipelineCache)                      \
    X(vkCreateDescriptorPool)                      \
    X(vkDestroyDescriptorPool)                     \
    X(vkAllocateDescriptorSets)                    \
    X(vkUpdateDescriptorSets)                      \
    X(vkCreateCommandPool)                         \
    X(vkDestroyCommandPool)                        \
    X(vkAllocateCommandBuffers)                    \
    X(vkBeginCommandBuffer)                        \
    X(vkEndCommandBuffer)                          \
    X(vkCmdBindPipeline)                           \
    X(vkCmdBindDescriptorSets)                     \
    X(vkCmdPushConstants)                          \
    X(vkCmdDispatch)                               \
    X(vkCmdPipelineBarrier)                        \
    X(vkCreateFence)                               \
    X(vkDestroyFence)                              \
    X(vkWaitForFences)                             \
    X(vkQueueSubmit)

#define PPJ_VK_DECLARE(name) extern PFN_##name name;
PPJ_VK_DECLARE(vkGetInstanceProcAddr)
PPJ_VK_GLOBAL_FUNCTIONS(PPJ_VK_DECLARE)
PPJ_VK_INSTANCE_FUNCTIONS(PPJ_VK_DECLARE)
#undef PPJ_VK_DECLARE

// The library load_loader() opens: PPJ_VULKAN_LOADER when set and not empty, else "libvulkan.so.1".
const char* loader_name() noexcept;

// Opens the loader and resolves vkGetInstanceProcAddr and the global functions, once per process
// (later calls repeat the first outcome). Throws BackendUnavailable, e.g. "vulkan: libvulkan.so.1
// not found (...); install the Vulkan loader (Debian's libvulkan1) and a driver".
void load_loader();

// Resolves the instance-level table through vkGetInstanceProcAddr(instance, ...), once per process.
// Throws BackendUnavailable naming the first command the loader does not give.
void load_instance_functions(VkInstance instance);

}  // namespace ppj::vk
