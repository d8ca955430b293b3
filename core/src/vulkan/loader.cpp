// loader.cpp - dlopen of the Vulkan loader and the function table (loader.hpp).
#include "loader.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <string>

#include "ppj/ppj.hpp"

namespace ppj::vk {

#define PPJ_VK_DEFINE(name) PFN_##name name = nullptr;
PPJ_VK_DEFINE(vkGetInstanceProcAddr)
PPJ_VK_GLOBAL_FUNCTIONS(PPJ_VK_DEFINE)
PPJ_VK_INSTANCE_FUNCTIONS(PPJ_VK_DEFINE)
#undef PPJ_VK_DEFINE

namespace {

// The outcome of a one-time step: empty when it succeeded, else the reason.
struct Outcome {
    std::once_flag once;
    std::string failure;
};

template <typename Function>
void resolve(Function& slot, VkInstance instance, const char* name, std::string& failure) {
    if (!failure.empty()) {
        return;
    }
    slot = reinterpret_cast<Function>(vkGetInstanceProcAddr(instance, name));
    if (slot == nullptr) {
        failure = std::string("vulkan: the Vulkan loader ") + loader_name() + " does not give " + name +
                  " (vkGetInstanceProcAddr returned NULL); a Vulkan 1.1 loader is needed";
    }
}

std::string open_loader() {
    const char* name = loader_name();
    // RTLD_LOCAL: the loader's symbols stay out of the process's global namespace; the handle is
    // kept for the life of the process (the table points into it).
    void* library = dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) {
        const char* why = dlerror();
        return std::string("vulkan: ") + name + " not found (dlopen: " + (why != nullptr ? why : "no reason given") +
               "); install the Vulkan loader (Debian's libvulkan1) and a driver (e.g. mesa-vulkan-drivers)";
    }
    void* entry = dlsym(library, "vkGetInstanceProcAddr");
    if (entry == nullptr) {
        return std::string("vulkan: ") + name + " has no vkGetInstanceProcAddr: it is not a Vulkan loader";
    }
    vkGetInstanceProcAddr = reinterpret_cast<PFN_vkGetInstanceProcAddr>(entry);
    std::string failure;
    const VkInstance instance = VK_NULL_HANDLE;
#define PPJ_VK_RESOLVE(name) resolve(name, instance, #name, failure);
    PPJ_VK_GLOBAL_FUNCTIONS(PPJ_VK_RESOLVE)
    return failure;
}

}  // namespace

const char* loader_name() noexcept {
    const char* name = std::getenv("PPJ_VULKAN_LOADER");
    return name != nullptr && *name != '\0' ? name : "libvulkan.so.1";
}

void load_loader() {
    static Outcome outcome;
    std::call_once(outcome.once, [] { outcome.failure = open_loader(); });
    if (!outcome.failure.empty()) {
        throw BackendUnavailable(outcome.failure);
    }
}

void load_instance_functions(VkInstance instance) {
    static Outcome outcome;
    std::call_once(outcome.once, [instance] {
        std::string& failure = outcome.failure;
        PPJ_VK_INSTANCE_FUNCTIONS(PPJ_VK_RESOLVE)
    });
#undef PPJ_VK_RESOLVE
    if (!outcome.failure.empty()) {
        throw BackendUnavailable(outcome.failure);
    }
}

}  // namespace ppj::vk
