// backends.hpp - the concrete backends behind the registry (core/src/registry.cpp).
#pragma once

#include <memory>

#include "ppj/ppj.hpp"

namespace ppj {

// The published sequential loop; the specification the others must equal.
std::unique_ptr<Backend> make_reference_backend();

// The fast CPU path: all cores, vectorised.
std::unique_ptr<Backend> make_cpu_backend();

// A Vulkan compute backend, told apart from the CPU ones by what runs it.
class VulkanBackend : public Backend {
  public:
    // True when the device is a CPU implementation (Mesa lavapipe), which is no faster than
    // the cpu backend, so `auto` does not pick it.
    virtual bool is_cpu_device() const noexcept = 0;
};

// Opens the instance and the preferred device (PPJ_VULKAN_DEVICE overrides the choice) and
// builds the pipelines. Throws BackendUnavailable when there is no usable Vulkan driver or
// device, or when the core was built without Vulkan.
std::unique_ptr<VulkanBackend> make_vulkan_backend();

}  // namespace ppj
