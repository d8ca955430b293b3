// context.hpp - the Vulkan instance and the chosen device: choice, limits, one compute queue.
//
// Made once per backend: the instance (with VK_LAYER_KHRONOS_validation and a messenger when
// PPJ_VULKAN_VALIDATION=1), the best-ranked usable device or the one PPJ_VULKAN_DEVICE names,
// its limits and whether it can import host memory (VK_EXT_external_memory_host), and the
// logical device with one compute queue. Every failure is BackendUnavailable with the reason.
#pragma once

#include <cstdint>
#include <string>

#include "handles.hpp"
#include "plan.hpp"

namespace ppj::vk {

// Higher is preferred: discrete > integrated > virtual > CPU > other.
int device_rank(VkPhysicalDeviceType type) noexcept;

// "discrete GPU", "integrated GPU", "virtual GPU", "CPU" or "other".
const char* device_type_name(VkPhysicalDeviceType type) noexcept;

// The debug-utils messenger, destroyed through the instance's function pointer.
class Messenger {
  public:
    Messenger() = default;
    Messenger(const Messenger&) = delete;
    Messenger& operator=(const Messenger&) = delete;
    ~Messenger();
    void create(VkInstance instance, const VkDebugUtilsMessengerCreateInfoEXT& info);

  private:
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    PFN_vkDestroyDebugUtilsMessengerEXT destroy_ = nullptr;
};

class Context {
  public:
    Context();  // opens the instance and the device; throws BackendUnavailable
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    ~Context();

    VkDevice device() const noexcept { return device_.get(); }
    VkQueue queue() const noexcept { return queue_; }
    std::uint32_t queue_family() const noexcept { return queue_family_; }
    const std::string& name() const noexcept { return name_; }
    bool is_cpu() const noexcept { return type_ == VK_PHYSICAL_DEVICE_TYPE_CPU; }
    const VkPhysicalDeviceLimits& limits() const noexcept { return limits_; }
    const VkPhysicalDeviceMemoryProperties& memory() const noexcept { return memory_; }
    VkDeviceSize max_allocation() const noexcept { return max_allocation_; }
    // minImportedHostPointerAlignment; 0 when the device cannot import host memory.
    VkDeviceSize import_alignment() const noexcept { return import_alignment_; }
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties() const noexcept {
        return host_pointer_properties_;
    }
    // The limits the plan of a request depends on.
    const Shape& shape() const noexcept { return shape_; }

  private:
    void open_instance();
    void choose_device();
    void read_device_properties();
    void find_host_import();
    void create_device();

    // Declared in destruction order (last destroyed first): the instance outlives all.
    Instance instance_;
    Messenger messenger_;
    Device device_;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    std::uint32_t queue_family_ = 0;
    std::string name_;
    VkPhysicalDeviceType type_ = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    VkPhysicalDeviceLimits limits_{};
    VkPhysicalDeviceMemoryProperties memory_{};
    VkDeviceSize max_allocation_ = 0;
    VkDeviceSize import_alignment_ = 0;
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties_ = nullptr;
    Shape shape_;
};

}  // namespace ppj::vk
