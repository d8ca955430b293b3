// vulkan_disabled.cpp - make_vulkan_backend() for a core built with PPJ_VULKAN=OFF.
#include "backends.hpp"

namespace ppj {

std::unique_ptr<VulkanBackend> make_vulkan_backend() {
    throw BackendUnavailable("this build of ppj has no Vulkan backend (configured with PPJ_VULKAN=OFF)");
}

}  // namespace ppj
