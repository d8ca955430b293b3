// context.cpp - opening the Vulkan instance and choosing and creating the device (context.hpp).
#include "context.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "validation.hpp"

namespace ppj::vk {

namespace {

using Clock = std::chrono::steady_clock;

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data, void* /*user*/) {
    if ((severity &
         (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) != 0) {
        note_validation_message(data != nullptr ? data->pMessage : nullptr);
    }
    return VK_FALSE;
}

bool env_flag(const char* name) {
    const char* value = std::getenv(name);
    return value != nullptr && std::strcmp(value, "1") == 0;
}

std::string lower(std::string text) {
    for (char& c : text) {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return text;
}

// Throws unless the validation layer is installed.
void require_validation_layer() {
    std::uint32_t n = 0;
    check(vkEnumerateInstanceLayerProperties(&n, nullptr), "vkEnumerateInstanceLayerProperties");
    std::vector<VkLayerProperties> found(n);
    check(vkEnumerateInstanceLayerProperties(&n, found.data()), "vkEnumerateInstanceLayerProperties");
    const bool present = std::any_of(found.begin(), found.end(), [](const VkLayerProperties& p) {
        return std::strcmp(p.layerName, "VK_LAYER_KHRONOS_validation") == 0;
    });
    if (!present) {
        throw BackendUnavailable(
            "vulkan: PPJ_VULKAN_VALIDATION=1 asks for the layer VK_LAYER_KHRONOS_validation, which is not "
            "installed (Debian package vulkan-validationlayers)");
    }
}

VkDebugUtilsMessengerCreateInfoEXT messenger_info() {
    VkDebugUtilsMessengerCreateInfoEXT messenger{};
    messenger.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
    messenger.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger.pfnUserCallback = on_validation_message;
    return messenger;
}

// A physical device as the choice sees it.
struct Candidate {
    VkPhysicalDevice device;
    VkPhysicalDeviceProperties properties;
    std::uint32_t queue_family;
    std::string unusable;  // why it cannot run the backend; empty when it can
};

Candidate inspect(VkPhysicalDevice d) {
    Candidate c{d, {}, 0, {}};
    vkGetPhysicalDeviceProperties(d, &c.properties);
    VkPhysicalDeviceFeatures features{};
    vkGetPhysicalDeviceFeatures(d, &features);
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, nullptr);
    std::vector<VkQueueFamilyProperties> family(families);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, family.data());
    bool compute = false;
    for (std::uint32_t f = 0; f < families; ++f) {
        if ((family[f].queueFlags & VK_QUEUE_COMPUTE_BIT) != 0 && family[f].queueCount > 0) {
            c.queue_family = f;
            compute = true;
            break;
        }
    }
    if (c.properties.apiVersion < VK_API_VERSION_1_1) {
        c.unusable = "supports only Vulkan 1.0";
    } else if (!compute) {
        c.unusable = "has no compute queue";
    } else if (features.shaderStorageBufferArrayDynamicIndexing != VK_TRUE) {
        c.unusable = "lacks shaderStorageBufferArrayDynamicIndexing";
    } else if (c.properties.limits.maxPerStageDescriptorStorageBuffers < 2 ||
               c.properties.limits.maxStorageBufferRange < 2 * kWorkgroup * 8) {
        c.unusable = "has too few storage buffer descriptors or too small a maxStorageBufferRange";
    }
    return c;
}

std::vector<Candidate> candidates(VkInstance instance) {
    std::uint32_t n = 0;
    const VkResult result = vkEnumeratePhysicalDevices(instance, &n, nullptr);
    if (result != VK_SUCCESS || n == 0) {
        throw BackendUnavailable(std::string("vulkan: no Vulkan device found (vkEnumeratePhysicalDevices: ") +
                                 result_name(result) + ", " + std::to_string(n) + " devices)");
    }
    std::vector<VkPhysicalDevice> devices(n);
    check(vkEnumeratePhysicalDevices(instance, &n, devices.data()), "vkEnumeratePhysicalDevices");
    devices.resize(n);
    std::vector<Candidate> found;
    for (VkPhysicalDevice d : devices) {
        found.push_back(inspect(d));
    }
    return found;
}

// "0: 'name' (type), 1: ...", for messages.
std::string describe(const std::vector<Candidate>& found) {
    std::string text;
    for (std::size_t i = 0; i < found.size(); ++i) {
        text += (i == 0 ? "" : ", ") + std::to_string(i) + ": '" + found[i].properties.deviceName + "' (" +
                device_type_name(found[i].properties.deviceType) + ")";
    }
    return text;
}

// The device PPJ_VULKAN_DEVICE names: an index into the list, or a part of a name (any case).
const Candidate& named(const std::vector<Candidate>& found, const std::string& text) {
    const bool numeric = std::all_of(text.begin(), text.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    for (std::size_t i = 0; i < found.size(); ++i) {
        const bool match = numeric ? (text.size() < 10 && std::stoul(text) == i)
                                   : lower(found[i].properties.deviceName).find(lower(text)) != std::string::npos;
        if (!match) {
            continue;
        }
        if (!found[i].unusable.empty()) {
            throw BackendUnavailable("vulkan: the device chosen by PPJ_VULKAN_DEVICE, '" +
                                     std::string(found[i].properties.deviceName) + "', " + found[i].unusable);
        }
        return found[i];
    }
    throw BackendUnavailable("vulkan: PPJ_VULKAN_DEVICE='" + text +
                             "' matches no device (an index or a part of a name); devices found: " + describe(found));
}

// The best-ranked usable device (the first of equals).
const Candidate& best(const std::vector<Candidate>& found) {
    const Candidate* chosen = nullptr;
    for (const Candidate& c : found) {
        if (c.unusable.empty() &&
            (chosen == nullptr || device_rank(c.properties.deviceType) > device_rank(chosen->properties.deviceType))) {
            chosen = &c;
        }
    }
    if (chosen == nullptr) {
        std::string why;
        for (const Candidate& c : found) {
            why += std::string(why.empty() ? "" : "; ") + c.properties.deviceName + " " + c.unusable;
        }
        throw BackendUnavailable("vulkan: no usable Vulkan device: " + why);
    }
    return *chosen;
}

}  // namespace

int device_rank(VkPhysicalDeviceType type) noexcept {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
            return 4;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
            return 3;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
            return 2;
        case VK_PHYSICAL_DEVICE_TYPE_CPU:
            return 1;
        default:
            return 0;
    }
}

const char* device_type_name(VkPhysicalDeviceType type) noexcept {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
            return "discrete GPU";
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
            return "integrated GPU";
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
            return "virtual GPU";
        case VK_PHYSICAL_DEVICE_TYPE_CPU:
            return "CPU";
        default:
            return "other";
    }
}

Messenger::~Messenger() {
    if (messenger_ != VK_NULL_HANDLE && destroy_ != nullptr) {
        destroy_(instance_, messenger_, nullptr);
    }
}

void Messenger::create(VkInstance instance, const VkDebugUtilsMessengerCreateInfoEXT& info) {
    auto create_fn = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    destroy_ = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (create_fn == nullptr || destroy_ == nullptr) {
        throw BackendUnavailable("vulkan: VK_EXT_debug_utils is enabled but vkCreateDebugUtilsMessengerEXT is missing");
    }
    instance_ = instance;
    check(create_fn(instance, &info, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
}

Context::Context() {
    auto start = Clock::now();
    open_instance();
    note_setup_time(&VulkanSetupTimes::instance_ms, ms_since(start));
    start = Clock::now();
    choose_device();
    read_device_properties();
    find_host_import();
    create_device();
    note_setup_time(&VulkanSetupTimes::device_ms, ms_since(start));
}

Context::~Context() = default;

void Context::open_instance() {
    const bool validation = env_flag("PPJ_VULKAN_VALIDATION");
    load_loader();
    std::uint32_t version = 0;
    check(vkEnumerateInstanceVersion(&version), "vkEnumerateInstanceVersion");
    if (version < VK_API_VERSION_1_1) {
        throw BackendUnavailable("vulkan: the Vulkan loader supports only " +
                                 std::to_string(VK_API_VERSION_MAJOR(version)) + "." +
                                 std::to_string(VK_API_VERSION_MINOR(version)) + "; Vulkan 1.1 is needed");
    }
    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    if (validation) {
        require_validation_layer();
        layers.push_back("VK_LAYER_KHRONOS_validation");
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }

    VkApplicationInfo app{};
    app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
    app.pApplicationName = "ppj";
    app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
    app.pEngineName = "ppj";
    app.engineVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
    app.apiVersion = VK_API_VERSION_1_1;
    const VkDebugUtilsMessengerCreateInfoEXT messenger = messenger_info();
    VkInstanceCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
    info.pNext = validation ? &messenger : nullptr;  // also catches messages of vkCreateInstance itself
    info.pApplicationInfo = &app;
    info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();

    VkInstance instance = VK_NULL_HANDLE;
    const VkResult result = vkCreateInstance(&info, nullptr, &instance);
    if (result == VK_ERROR_INCOMPATIBLE_DRIVER || result == VK_ERROR_INITIALIZATION_FAILED) {
        throw BackendUnavailable(std::string("vulkan: no Vulkan driver found (vkCreateInstance: ") +
                                 result_name(result) +
                                 "); install a driver, e.g. Debian's mesa-vulkan-drivers for lavapipe");
    }
    if (result != VK_SUCCESS) {
        throw BackendUnavailable(std::string("vulkan: vkCreateInstance: ") + result_name(result));
    }
    try {
        load_instance_functions(instance);
    } catch (const BackendUnavailable&) {
        if (vkDestroyInstance != nullptr) {
            vkDestroyInstance(instance, nullptr);
        }
        throw;
    }
    instance_ = Instance(instance);
    if (validation) {
        messenger_.create(instance, messenger);
        note_validation_enabled();
    }
}

void Context::choose_device() {
    const std::vector<Candidate> found = candidates(instance_.get());
    const char* wanted = std::getenv("PPJ_VULKAN_DEVICE");
    const Candidate& chosen = wanted != nullptr && *wanted != '\0' ? named(found, wanted) : best(found);
    physical_ = chosen.device;
    queue_family_ = chosen.queue_family;
    name_ = chosen.properties.deviceName;
    type_ = chosen.properties.deviceType;
    limits_ = chosen.properties.limits;
}

void Context::read_device_properties() {
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
    VkPhysicalDeviceMaintenance3Properties maintenance3{};
    maintenance3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
    VkPhysicalDeviceProperties2 properties2{};
    properties2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
    properties2.pNext = &maintenance3;
    vkGetPhysicalDeviceProperties2(physical_, &properties2);
    max_allocation_ = maintenance3.maxMemoryAllocationSize;

    shape_.log2_chunk = chunk_log2(limits_.maxStorageBufferRange, max_allocation_);
    shape_.chunk_slots =
        chunk_slots(limits_.maxPerStageDescriptorStorageBuffers, limits_.maxDescriptorSetStorageBuffers);
    for (int axis = 0; axis < 3; ++axis) {
        shape_.max_groups[axis] = limits_.maxComputeWorkGroupCount[axis];
    }
}

// VK_EXT_external_memory_host: the shader can write straight into the caller's `out`.
void Context::find_host_import() {
    std::uint32_t count = 0;
    check(vkEnumerateDeviceExtensionProperties(physical_, nullptr, &count, nullptr),
          "vkEnumerateDeviceExtensionProperties");
    std::vector<VkExtensionProperties> extensions(count);
    check(vkEnumerateDeviceExtensionProperties(physical_, nullptr, &count, extensions.data()),
          "vkEnumerateDeviceExtensionProperties");
    const bool host_import = std::any_of(extensions.begin(), extensions.end(), [](const VkExtensionProperties& e) {
        return std::strcmp(e.extensionName, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME) == 0;
    });
    if (!host_import) {
        return;
    }
    VkPhysicalDeviceExternalMemoryHostPropertiesEXT host{};
    host.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_MEMORY_HOST_PROPERTIES_EXT;
    VkPhysicalDeviceProperties2 p2{};
    p2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
    p2.pNext = &host;
    vkGetPhysicalDeviceProperties2(physical_, &p2);
    VkPhysicalDeviceExternalBufferInfo buffer_info{};
    buffer_info.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_BUFFER_INFO;
    buffer_info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    buffer_info.handleType = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
    VkExternalBufferProperties buffer_properties{};
    buffer_properties.sType = VK_STRUCTURE_TYPE_EXTERNAL_BUFFER_PROPERTIES;
    vkGetPhysicalDeviceExternalBufferProperties(physical_, &buffer_info, &buffer_properties);
    if ((buffer_properties.externalMemoryProperties.externalMemoryFeatures &
         VK_EXTERNAL_MEMORY_FEATURE_IMPORTABLE_BIT) != 0 &&
        host.minImportedHostPointerAlignment > 0) {
        import_alignment_ = host.minImportedHostPointerAlignment;
    }
}

void Context::create_device() {
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue{};
    queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    queue.queueFamilyIndex = queue_family_;
    queue.queueCount = 1;
    queue.pQueuePriorities = &priority;
    VkPhysicalDeviceFeatures enabled{};
    enabled.shaderStorageBufferArrayDynamicIndexing = VK_TRUE;
    VkDeviceCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue;
    info.pEnabledFeatures = &enabled;
    const char* device_extensions[] = {VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME};
    if (import_alignment_ != 0) {
        info.enabledExtensionCount = 1;
        info.ppEnabledExtensionNames = device_extensions;
    }
    VkDevice device = VK_NULL_HANDLE;
    check(vkCreateDevice(physical_, &info, nullptr, &device), "vkCreateDevice");
    device_ = Device(device);
    vkGetDeviceQueue(device, queue_family_, 0, &queue_);
    if (import_alignment_ != 0) {
        host_pointer_properties_ = reinterpret_cast<PFN_vkGetMemoryHostPointerPropertiesEXT>(
            vkGetDeviceProcAddr(device, "vkGetMemoryHostPointerPropertiesEXT"));
        if (host_pointer_properties_ == nullptr) {
            import_alignment_ = 0;
        }
    }
}

}  // namespace ppj::vk
