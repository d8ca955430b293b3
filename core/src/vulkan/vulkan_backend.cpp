// vulkan_backend.cpp - backend "vulkan": pj-1 by Vulkan compute (core/shaders/ppj_generate.comp).
//
// Made once per process (make_vulkan_backend): instance, device, one queue, both pipelines.
// Each generate() call records ONE command buffer and submits it once:
//   level kernel (offset 0): samples 0..3 of every seed (by the index kernel), then one
//     dispatch per level, or per two levels, with a compute->compute barrier between them
//     (the seed paper's PPJ);
//   index kernel (any window): one dispatch, every sample from its ancestors.
// kernel = level with offset > 0 runs the index kernel: the level method would have to make the
// whole prefix [0, offset + count) first (up to 2^32 samples), and both kernels give the same
// bits. kernel = level for a single seed larger than one pass (more chunks than the device
// lets one shader bind) does the same.
//
// Output: the shader writes 8-byte samples (raw uint32 pairs, or float32 pairs converted in
// the shader at the last step) into storage buffers ("chunks") whose layout mirrors the
// caller's rows. Where the driver offers VK_EXT_external_memory_host (lavapipe does) and the
// dtype has 8-byte rows, the chunks ARE the caller's `out`, imported: no copy at all. Otherwise
// they are pooled host-visible (cached where possible) buffers, mapped and touched once, and
// one memcpy (or, for float64, one conversion) per chunk moves them into `out`.
// Measured on lavapipe (2 vCPU, 4^11 samples, process CPU time): float32 converted in the
// shader costs ~1.5 ms over uint32, while the pooled path's extra pass costs ~5 ms; float64
// rows are twice as long, so float64 is converted on the host from the raw words.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "backends.hpp"
#include "environment.hpp"
#include "handles.hpp"
#include "output.hpp"
#include "ppj_index_spv.h"
#include "ppj_level_spv.h"
#include "validation.hpp"

namespace ppj {

namespace vk {

const char* result_name(VkResult result) noexcept {
    switch (result) {
#define PPJ_RESULT(name) \
    case name:           \
        return #name;
        PPJ_RESULT(VK_SUCCESS)
        PPJ_RESULT(VK_NOT_READY)
        PPJ_RESULT(VK_TIMEOUT)
        PPJ_RESULT(VK_EVENT_SET)
        PPJ_RESULT(VK_EVENT_RESET)
        PPJ_RESULT(VK_INCOMPLETE)
        PPJ_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
        PPJ_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        PPJ_RESULT(VK_ERROR_INITIALIZATION_FAILED)
        PPJ_RESULT(VK_ERROR_DEVICE_LOST)
        PPJ_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
        PPJ_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
        PPJ_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
        PPJ_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
        PPJ_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
        PPJ_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
        PPJ_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
        PPJ_RESULT(VK_ERROR_FRAGMENTED_POOL)
        PPJ_RESULT(VK_ERROR_UNKNOWN)
        PPJ_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
        PPJ_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        PPJ_RESULT(VK_ERROR_FRAGMENTATION)
        PPJ_RESULT(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
        PPJ_RESULT(VK_PIPELINE_COMPILE_REQUIRED)
#undef PPJ_RESULT
        default:
            return "VkResult (unknown value)";
    }
}

}  // namespace vk

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// ---- validation messages -------------------------------------------------------------------

std::atomic<std::size_t> g_validation_messages{0};
std::atomic<bool> g_validation_enabled{false};
std::mutex g_validation_mutex;
std::string g_validation_last;
VulkanSetupTimes g_setup_times;
std::atomic<std::size_t> g_direct_writes{0};

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* /*user*/) {
    if ((severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) !=
        0) {
        std::lock_guard<std::mutex> lock(g_validation_mutex);
        g_validation_last = data != nullptr && data->pMessage != nullptr ? data->pMessage : "(no text)";
        g_validation_messages.fetch_add(1);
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

VkDeviceSize round_up(VkDeviceSize value, VkDeviceSize alignment) {
    return (value + alignment - 1) / alignment * alignment;
}

std::uint64_t ceil_div(std::uint64_t a, std::uint64_t b) { return (a + b - 1) / b; }

// The debug-utils messenger, destroyed through the instance's function pointer.
class Messenger {
  public:
    Messenger() = default;
    Messenger(const Messenger&) = delete;
    Messenger& operator=(const Messenger&) = delete;
    ~Messenger() {
        if (messenger_ != VK_NULL_HANDLE && destroy_ != nullptr) {
            destroy_(instance_, messenger_, nullptr);
        }
    }
    void create(VkInstance instance, const VkDebugUtilsMessengerCreateInfoEXT& info) {
        auto create_fn = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
        destroy_ = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
        if (create_fn == nullptr || destroy_ == nullptr) {
            throw BackendUnavailable("vulkan: VK_EXT_debug_utils is enabled but vkCreateDebugUtilsMessengerEXT is missing");
        }
        instance_ = instance;
        vk::check(create_fn(instance, &info, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
    }

  private:
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    PFN_vkDestroyDebugUtilsMessengerEXT destroy_ = nullptr;
};

// One host-visible storage buffer, mapped for its whole life.
struct HostBuffer {
    vk::Buffer buffer;
    vk::Memory memory;
    void* mapped = nullptr;
    VkDeviceSize capacity = 0;
    bool imported = false;  // the caller's memory (VK_EXT_external_memory_host): not pooled
    VkDeviceSize offset = 0;  // where the rows begin in the buffer (imported page windows)
};

const char* device_type_name(VkPhysicalDeviceType type) {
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

// Higher is preferred: discrete > integrated > virtual > CPU > other.
int device_rank(VkPhysicalDeviceType type) {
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

constexpr std::uint32_t kWorkgroup = 64;  // local_size_x of ppj_generate.comp (specialization constant 1)

// Push constants of ppj_generate.comp (struct Step), in order.
struct Step {
    std::uint32_t level = 0;
    std::uint32_t width = 0;  // invocations per seed
    std::uint32_t count = 0;
    std::uint32_t first_index = 0;
    std::uint32_t seeds = 0;
    std::uint32_t seeds_per_chunk = 1;
    std::uint32_t chunks_per_seed = 1;
    std::uint32_t log2_chunk = 0;
    std::uint32_t float32_out = 0;
    std::uint32_t two_levels = 0;
};

// A piece of the output: `rows` samples (8 bytes each on the device) that go to rows
// [out_row, out_row + rows) of the caller's output.
struct ChunkPlan {
    std::uint64_t out_row = 0;
    std::uint64_t rows = 0;
};

// Seeds [seed_begin, seed_begin + seeds), samples [sample_begin, sample_begin + samples) of
// each, spread over `chunks` as the shader's slot() expects.
struct Pass {
    std::uint64_t seed_begin = 0;
    std::uint32_t seeds = 0;
    std::uint64_t sample_begin = 0;
    std::uint32_t samples = 0;
    std::uint32_t seeds_per_chunk = 1;
    std::uint32_t chunks_per_seed = 1;
    std::vector<ChunkPlan> chunks;
    VkDeviceSize keys_offset = 0;  // in the keys buffer
};

class Vulkan final : public VulkanBackend {
  public:
    Vulkan() {
        open_instance();
        open_device();
        make_pipelines();
        warm_up();
    }

    ~Vulkan() override {
        if (device_.get() != VK_NULL_HANDLE) {
            vkDeviceWaitIdle(device_.get());
        }
        free_buffers_.clear();
    }

    const char* name() const noexcept override { return "vulkan"; }
    std::string device() const override { return device_name_; }
    bool is_cpu_device() const noexcept override { return device_type_ == VK_PHYSICAL_DEVICE_TYPE_CPU; }

    void generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) override;

  private:
    void open_instance();
    void open_device();
    void make_pipelines();
    void warm_up();
    std::unique_ptr<HostBuffer> acquire(VkDeviceSize bytes);
    std::unique_ptr<HostBuffer> import_host(void* pointer, VkDeviceSize bytes);
    std::unique_ptr<HostBuffer> import_rows(void* rows, VkDeviceSize bytes);
    bool importable(std::uintptr_t address, VkDeviceSize bytes) const;
    void release(std::vector<std::unique_ptr<HostBuffer>>& buffers);
    std::vector<Pass> plan(std::size_t seed_count, const Request& request) const;
    void dispatch(VkCommandBuffer cmd, const Step& step, std::uint64_t invocations) const;

    // Declared in destruction order (last destroyed first): the instance outlives all.
    vk::Instance instance_;
    Messenger messenger_;
    vk::Device device_;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    std::uint32_t queue_family_ = 0;
    std::string device_name_;
    VkPhysicalDeviceType device_type_ = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    VkPhysicalDeviceLimits limits_{};
    VkPhysicalDeviceMemoryProperties memory_properties_{};
    VkDeviceSize max_allocation_ = 0;
    std::uint32_t log2_chunk_ = 0;   // a chunk holds 2^log2_chunk_ samples
    std::uint32_t chunk_slots_ = 0;  // chunk descriptors per pass (the shader's PPJ_CHUNKS)
    VkDeviceSize import_alignment_ = 0;  // minImportedHostPointerAlignment; 0: no host import
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties_ = nullptr;

    vk::DescriptorSetLayout set_layout_;
    vk::PipelineLayout pipeline_layout_;
    vk::Pipeline level_pipeline_;
    vk::Pipeline index_pipeline_;

    // Level steps of one or two levels per dispatch (PPJ_VULKAN_LEVELS_PER_DISPATCH, default 2):
    // 1 is the seed paper's step exactly, one dispatch per level; 2 keeps a parent pair's
    // children in registers as the parents of the next level, so the samples in between are
    // stored once and never loaded back. Same bits either way (the tests run both).
    const bool fuse_levels_ = env_number("PPJ_VULKAN_LEVELS_PER_DISPATCH", 1, 2).value_or(2) == 2;

    std::mutex queue_mutex_;  // vkQueueSubmit needs the queue externally synchronised
    std::mutex pool_mutex_;
    std::vector<std::unique_ptr<HostBuffer>> free_buffers_;  // idle chunk buffers, mapped
};

void Vulkan::open_instance() {
    const auto start = Clock::now();
    const bool validation = env_flag("PPJ_VULKAN_VALIDATION");

    std::uint32_t version = 0;
    vk::check(vkEnumerateInstanceVersion(&version), "vkEnumerateInstanceVersion");
    if (version < VK_API_VERSION_1_1) {
        throw BackendUnavailable("vulkan: the Vulkan loader supports only " + std::to_string(VK_API_VERSION_MAJOR(version)) +
                                 "." + std::to_string(VK_API_VERSION_MINOR(version)) + "; Vulkan 1.1 is needed");
    }

    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    if (validation) {
        std::uint32_t n = 0;
        vk::check(vkEnumerateInstanceLayerProperties(&n, nullptr), "vkEnumerateInstanceLayerProperties");
        std::vector<VkLayerProperties> found(n);
        vk::check(vkEnumerateInstanceLayerProperties(&n, found.data()), "vkEnumerateInstanceLayerProperties");
        const bool present = std::any_of(found.begin(), found.end(), [](const VkLayerProperties& p) {
            return std::strcmp(p.layerName, "VK_LAYER_KHRONOS_validation") == 0;
        });
        if (!present) {
            throw BackendUnavailable(
                "vulkan: PPJ_VULKAN_VALIDATION=1 asks for the layer VK_LAYER_KHRONOS_validation, which is not "
                "installed (Debian package vulkan-validationlayers)");
        }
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

    VkDebugUtilsMessengerCreateInfoEXT messenger{};
    messenger.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
    messenger.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                            VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger.pfnUserCallback = on_validation_message;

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
                                 vk::result_name(result) +
                                 "); install a driver, e.g. Debian's mesa-vulkan-drivers for lavapipe");
    }
    if (result != VK_SUCCESS) {
        throw BackendUnavailable(std::string("vulkan: vkCreateInstance: ") + vk::result_name(result));
    }
    instance_ = vk::Instance(instance);
    if (validation) {
        messenger_.create(instance, messenger);
        g_validation_enabled = true;
    }
    g_setup_times.instance_ms = ms_since(start);
}

void Vulkan::open_device() {
    const auto start = Clock::now();
    std::uint32_t n = 0;
    VkResult result = vkEnumeratePhysicalDevices(instance_.get(), &n, nullptr);
    if (result != VK_SUCCESS || n == 0) {
        throw BackendUnavailable(std::string("vulkan: no Vulkan device found (vkEnumeratePhysicalDevices: ") +
                                 vk::result_name(result) + ", " + std::to_string(n) + " devices)");
    }
    std::vector<VkPhysicalDevice> devices(n);
    vk::check(vkEnumeratePhysicalDevices(instance_.get(), &n, devices.data()), "vkEnumeratePhysicalDevices");
    devices.resize(n);

    struct Candidate {
        VkPhysicalDevice device;
        VkPhysicalDeviceProperties properties;
        std::uint32_t queue_family;
        std::string unusable;  // why it cannot run the backend; empty when it can
    };
    std::vector<Candidate> candidates;
    for (VkPhysicalDevice d : devices) {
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
        candidates.push_back(std::move(c));
    }

    auto list = [&] {
        std::string text;
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            text += (i == 0 ? "" : ", ") + std::to_string(i) + ": '" + candidates[i].properties.deviceName + "' (" +
                    device_type_name(candidates[i].properties.deviceType) + ")";
        }
        return text;
    };

    const Candidate* chosen = nullptr;
    const char* wanted = std::getenv("PPJ_VULKAN_DEVICE");
    if (wanted != nullptr && *wanted != '\0') {
        const std::string text = wanted;
        const bool numeric = std::all_of(text.begin(), text.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
        for (std::size_t i = 0; i < candidates.size() && chosen == nullptr; ++i) {
            const bool match = numeric ? (text.size() < 10 && std::stoul(text) == i)
                                       : lower(candidates[i].properties.deviceName).find(lower(text)) != std::string::npos;
            if (match) {
                chosen = &candidates[i];
            }
        }
        if (chosen == nullptr) {
            throw BackendUnavailable("vulkan: PPJ_VULKAN_DEVICE='" + text +
                                     "' matches no device (an index or a part of a name); devices found: " + list());
        }
        if (!chosen->unusable.empty()) {
            throw BackendUnavailable("vulkan: the device chosen by PPJ_VULKAN_DEVICE, '" +
                                     std::string(chosen->properties.deviceName) + "', " + chosen->unusable);
        }
    } else {
        for (const Candidate& c : candidates) {
            if (c.unusable.empty() &&
                (chosen == nullptr || device_rank(c.properties.deviceType) > device_rank(chosen->properties.deviceType))) {
                chosen = &c;
            }
        }
        if (chosen == nullptr) {
            std::string why;
            for (const Candidate& c : candidates) {
                why += std::string(why.empty() ? "" : "; ") + c.properties.deviceName + " " + c.unusable;
            }
            throw BackendUnavailable("vulkan: no usable Vulkan device: " + why);
        }
    }

    physical_ = chosen->device;
    queue_family_ = chosen->queue_family;
    device_name_ = chosen->properties.deviceName;
    device_type_ = chosen->properties.deviceType;
    limits_ = chosen->properties.limits;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_properties_);

    VkPhysicalDeviceMaintenance3Properties maintenance3{};
    maintenance3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
    VkPhysicalDeviceProperties2 properties2{};
    properties2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
    properties2.pNext = &maintenance3;
    vkGetPhysicalDeviceProperties2(physical_, &properties2);
    max_allocation_ = maintenance3.maxMemoryAllocationSize;

    // VK_EXT_external_memory_host: the shader can write straight into the caller's `out`.
    std::uint32_t extension_count = 0;
    vk::check(vkEnumerateDeviceExtensionProperties(physical_, nullptr, &extension_count, nullptr),
              "vkEnumerateDeviceExtensionProperties");
    std::vector<VkExtensionProperties> extensions(extension_count);
    vk::check(vkEnumerateDeviceExtensionProperties(physical_, nullptr, &extension_count, extensions.data()),
              "vkEnumerateDeviceExtensionProperties");
    const bool host_import = std::any_of(extensions.begin(), extensions.end(), [](const VkExtensionProperties& e) {
        return std::strcmp(e.extensionName, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME) == 0;
    });
    if (host_import) {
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

    // A chunk: the largest power-of-two sample count that one descriptor can see and one
    // allocation can hold, at most 2^28 (so the shader's 32-bit slot arithmetic cannot wrap).
    const VkDeviceSize chunk_bytes_limit = std::min<VkDeviceSize>(limits_.maxStorageBufferRange, max_allocation_);
    log2_chunk_ = 7;  // 2 * kWorkgroup samples (a workgroup of parent pairs): checked above
    while (log2_chunk_ < 28 && (VkDeviceSize{8} << (log2_chunk_ + 1)) <= chunk_bytes_limit) {
        ++log2_chunk_;
    }
    chunk_slots_ = std::min<std::uint32_t>({limits_.maxPerStageDescriptorStorageBuffers - 1,
                                            limits_.maxDescriptorSetStorageBuffers - 1, 64});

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
    vk::check(vkCreateDevice(physical_, &info, nullptr, &device), "vkCreateDevice");
    device_ = vk::Device(device);
    vkGetDeviceQueue(device, queue_family_, 0, &queue_);
    if (import_alignment_ != 0) {
        host_pointer_properties_ = reinterpret_cast<PFN_vkGetMemoryHostPointerPropertiesEXT>(
            vkGetDeviceProcAddr(device, "vkGetMemoryHostPointerPropertiesEXT"));
        if (host_pointer_properties_ == nullptr) {
            import_alignment_ = 0;
        }
    }
    g_setup_times.device_ms = ms_since(start);
}

void Vulkan::make_pipelines() {
    const auto start = Clock::now();
    VkDevice device = device_.get();

    VkDescriptorSetLayoutBinding bindings[2]{};
    bindings[0].binding = 0;
    bindings[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[0].descriptorCount = 1;
    bindings[0].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    bindings[1].binding = 1;
    bindings[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[1].descriptorCount = chunk_slots_;
    bindings[1].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    VkDescriptorSetLayoutCreateInfo set_info{};
    set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    set_info.bindingCount = 2;
    set_info.pBindings = bindings;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    vk::check(vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout), "vkCreateDescriptorSetLayout");
    set_layout_ = vk::DescriptorSetLayout(device, set_layout);

    VkPushConstantRange range{};
    range.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    range.offset = 0;
    range.size = sizeof(Step);
    VkPipelineLayoutCreateInfo layout_info{};
    layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &set_layout;
    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &range;
    VkPipelineLayout pipeline_layout = VK_NULL_HANDLE;
    vk::check(vkCreatePipelineLayout(device, &layout_info, nullptr, &pipeline_layout), "vkCreatePipelineLayout");
    pipeline_layout_ = vk::PipelineLayout(device, pipeline_layout);

    auto make = [&](const std::uint32_t* code, std::size_t bytes) {
        VkShaderModuleCreateInfo module_info{};
        module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
        module_info.codeSize = bytes;
        module_info.pCode = code;
        VkShaderModule module = VK_NULL_HANDLE;
        vk::check(vkCreateShaderModule(device, &module_info, nullptr, &module), "vkCreateShaderModule");
        const vk::ShaderModule owned(device, module);

        const VkSpecializationMapEntry entries[2] = {{0, 0, sizeof(std::uint32_t)}, {1, 4, sizeof(std::uint32_t)}};
        const std::uint32_t constants[2] = {chunk_slots_, kWorkgroup};
        VkSpecializationInfo specialization{};
        specialization.mapEntryCount = 2;
        specialization.pMapEntries = entries;
        specialization.dataSize = sizeof(constants);
        specialization.pData = constants;

        VkComputePipelineCreateInfo info{};
        info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
        info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
        info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
        info.stage.module = module;
        info.stage.pName = "main";
        info.stage.pSpecializationInfo = &specialization;
        info.layout = pipeline_layout;
        VkPipeline pipeline = VK_NULL_HANDLE;
        vk::check(vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline),
                  "vkCreateComputePipelines");
        return vk::Pipeline(device, pipeline);
    };
    level_pipeline_ = make(ppj_level_spv, sizeof(ppj_level_spv));
    index_pipeline_ = make(ppj_index_spv, sizeof(ppj_index_spv));
    g_setup_times.pipelines_ms = ms_since(start);
}

// llvmpipe compiles a pipeline's machine code at its first dispatch (~80-250 ms here), so one
// small request per kernel runs now: the cost belongs to making the backend, not to the
// caller's first request.
void Vulkan::warm_up() {
    const auto start = Clock::now();
    std::vector<std::uint32_t> xy(2 * 64);
    const std::uint64_t seed = 0;
    Request request;
    request.count = 64;
    request.dtype = DType::uint32;
    for (Kernel kernel : {Kernel::level, Kernel::index}) {
        request.kernel = kernel;
        generate(&seed, 1, request, xy.data());
    }
    g_setup_times.first_dispatch_ms = ms_since(start);
}

// A mapped host-visible storage buffer of at least `bytes`, from the pool or new.
std::unique_ptr<HostBuffer> Vulkan::acquire(VkDeviceSize bytes) {
    {
        std::lock_guard<std::mutex> lock(pool_mutex_);
        auto best = free_buffers_.end();
        for (auto it = free_buffers_.begin(); it != free_buffers_.end(); ++it) {
            if ((*it)->capacity >= bytes && (*it)->capacity <= 2 * bytes + (VkDeviceSize{1} << 20) &&
                (best == free_buffers_.end() || (*it)->capacity < (*best)->capacity)) {
                best = it;
            }
        }
        if (best != free_buffers_.end()) {
            std::unique_ptr<HostBuffer> found = std::move(*best);
            free_buffers_.erase(best);
            return found;
        }
    }
    VkDevice device = device_.get();
    auto buffer = std::make_unique<HostBuffer>();
    VkBufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.size = std::max<VkDeviceSize>(bytes, 256);
    info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer handle = VK_NULL_HANDLE;
    vk::check(vkCreateBuffer(device, &info, nullptr, &handle), "vkCreateBuffer");
    buffer->buffer = vk::Buffer(device, handle);
    buffer->capacity = info.size;

    VkMemoryRequirements requirements{};
    vkGetBufferMemoryRequirements(device, handle, &requirements);
    // Host-visible and coherent (the spec guarantees one such type for every buffer), cached
    // where possible (CPU reads of the results); on lavapipe the single type has all flags.
    const VkMemoryPropertyFlags wanted[] = {
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT};
    std::uint32_t type = UINT32_MAX;
    for (VkMemoryPropertyFlags flags : wanted) {
        for (std::uint32_t t = 0; t < memory_properties_.memoryTypeCount && type == UINT32_MAX; ++t) {
            if ((requirements.memoryTypeBits & (1u << t)) != 0 &&
                (memory_properties_.memoryTypes[t].propertyFlags & flags) == flags) {
                type = t;
            }
        }
    }
    if (type == UINT32_MAX) {
        throw BackendError("vulkan: no host-visible coherent memory type for a storage buffer");
    }
    VkMemoryAllocateInfo allocate{};
    allocate.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    allocate.allocationSize = requirements.size;
    allocate.memoryTypeIndex = type;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    vk::check(vkAllocateMemory(device, &allocate, nullptr, &memory), "vkAllocateMemory");
    buffer->memory = vk::Memory(device, memory);
    vk::check(vkBindBufferMemory(device, handle, memory, 0), "vkBindBufferMemory");
    vk::check(vkMapMemory(device, memory, 0, VK_WHOLE_SIZE, 0, &buffer->mapped), "vkMapMemory");
    return buffer;
}

// A storage buffer over the caller's memory [pointer, pointer + bytes), both aligned to
// minImportedHostPointerAlignment; null when the driver declines it (the caller then uses a
// pooled buffer).
std::unique_ptr<HostBuffer> Vulkan::import_host(void* pointer, VkDeviceSize bytes) {
    VkDevice device = device_.get();
    VkMemoryHostPointerPropertiesEXT pointer_properties{};
    pointer_properties.sType = VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT;
    if (host_pointer_properties_(device, VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT, pointer,
                                 &pointer_properties) != VK_SUCCESS) {
        return nullptr;
    }
    auto buffer = std::make_unique<HostBuffer>();
    VkExternalMemoryBufferCreateInfo external{};
    external.sType = VK_STRUCTURE_TYPE_EXTERNAL_MEMORY_BUFFER_CREATE_INFO;
    external.handleTypes = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
    VkBufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.pNext = &external;
    info.size = bytes;
    info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer handle = VK_NULL_HANDLE;
    vk::check(vkCreateBuffer(device, &info, nullptr, &handle), "vkCreateBuffer");
    buffer->buffer = vk::Buffer(device, handle);
    VkMemoryRequirements requirements{};
    vkGetBufferMemoryRequirements(device, handle, &requirements);
    const std::uint32_t types = requirements.memoryTypeBits & pointer_properties.memoryTypeBits;
    if (types == 0 || requirements.size > bytes) {
        return nullptr;
    }
    std::uint32_t type = 0;
    while ((types & (1u << type)) == 0) {
        ++type;
    }
    VkImportMemoryHostPointerInfoEXT import{};
    import.sType = VK_STRUCTURE_TYPE_IMPORT_MEMORY_HOST_POINTER_INFO_EXT;
    import.handleType = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
    import.pHostPointer = pointer;
    VkMemoryAllocateInfo allocate{};
    allocate.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    allocate.pNext = &import;
    allocate.allocationSize = bytes;
    allocate.memoryTypeIndex = type;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    if (vkAllocateMemory(device, &allocate, nullptr, &memory) != VK_SUCCESS) {
        return nullptr;
    }
    buffer->memory = vk::Memory(device, memory);
    vk::check(vkBindBufferMemory(device, handle, memory, 0), "vkBindBufferMemory");
    buffer->mapped = pointer;
    buffer->capacity = bytes;
    buffer->imported = true;
    return buffer;
}

// Whether the rows [address, address + bytes) of the caller can be imported: exactly aligned
// to minImportedHostPointerAlignment, or, on a CPU-type device, inside the whole pages around
// them. A CPU device's shader stores are plain stores of exactly the bytes addressed, so the
// bytes of those pages outside the rows are never written; a GPU might write back whole cache
// lines, so there only exactly aligned rows are imported.
bool Vulkan::importable(std::uintptr_t address, VkDeviceSize bytes) const {
    const VkDeviceSize a = import_alignment_;
    if (a == 0) {
        return false;
    }
    if (address % a == 0 && bytes % a == 0) {
        return true;
    }
    const std::uintptr_t base = address / a * a;
    const VkDeviceSize size = round_up(address + bytes, a) - base;
    return is_cpu_device() && (address - base) % std::max<VkDeviceSize>(limits_.minStorageBufferOffsetAlignment, 1) == 0 &&
           size <= max_allocation_;
}

// A buffer over the caller's rows [rows, rows + bytes), which importable() accepted; null when
// the driver declines it.
std::unique_ptr<HostBuffer> Vulkan::import_rows(void* rows, VkDeviceSize bytes) {
    const VkDeviceSize a = import_alignment_;
    const auto address = reinterpret_cast<std::uintptr_t>(rows);
    const std::uintptr_t base = address / a * a;
    const VkDeviceSize size = round_up(address + bytes, a) - base;
    std::unique_ptr<HostBuffer> buffer = import_host(reinterpret_cast<void*>(base), size);
    if (buffer) {
        buffer->offset = address - base;
        buffer->mapped = rows;
    }
    return buffer;
}

// Returns buffers to the pool, keeping at most kPoolBytes of idle memory.
void Vulkan::release(std::vector<std::unique_ptr<HostBuffer>>& buffers) {
    constexpr VkDeviceSize kPoolBytes = VkDeviceSize{256} << 20;
    std::lock_guard<std::mutex> lock(pool_mutex_);
    for (auto& b : buffers) {
        if (b && !b->imported) {
            free_buffers_.push_back(std::move(b));
        }
    }
    buffers.clear();
    // Newest last; drop the oldest while over the budget.
    VkDeviceSize total = 0;
    for (const auto& b : free_buffers_) {
        total += b->capacity;
    }
    while (total > kPoolBytes && !free_buffers_.empty()) {
        total -= free_buffers_.front()->capacity;
        free_buffers_.erase(free_buffers_.begin());
    }
}

// How the request is split into passes (one descriptor set each) and chunks.
std::vector<Pass> Vulkan::plan(std::size_t seed_count, const Request& request) const {
    const std::uint64_t chunk = std::uint64_t{1} << log2_chunk_;
    const std::uint64_t count = request.count;
    const std::uint64_t max_seeds = limits_.maxComputeWorkGroupCount[1];
    std::vector<Pass> passes;
    if (count <= chunk) {
        // Whole seeds share a chunk.
        const std::uint64_t per_chunk = std::min<std::uint64_t>(chunk / count, max_seeds);
        const std::uint64_t per_pass = std::min<std::uint64_t>(per_chunk * chunk_slots_, max_seeds);
        for (std::uint64_t j0 = 0; j0 < seed_count; j0 += per_pass) {
            Pass p;
            p.seed_begin = j0;
            p.seeds = static_cast<std::uint32_t>(std::min<std::uint64_t>(per_pass, seed_count - j0));
            p.sample_begin = 0;
            p.samples = static_cast<std::uint32_t>(count);
            p.seeds_per_chunk = static_cast<std::uint32_t>(per_chunk);
            p.chunks_per_seed = 1;
            for (std::uint64_t c = 0; c * per_chunk < p.seeds; ++c) {
                const std::uint64_t seeds_here = std::min<std::uint64_t>(per_chunk, p.seeds - c * per_chunk);
                p.chunks.push_back({(j0 + c * per_chunk) * count, seeds_here * count});
            }
            passes.push_back(std::move(p));
        }
        return passes;
    }
    // One seed spans several chunks; a pass holds whole seeds when they fit in its chunk slots
    // (always, for the level kernel: the caller checked), else a seed is cut into sample ranges
    // (index kernel only).
    const std::uint64_t per_seed = ceil_div(count, chunk);
    const std::uint64_t span = per_seed <= chunk_slots_ ? count : chunk * chunk_slots_;
    const std::uint64_t seeds_per_pass = per_seed <= chunk_slots_ ? std::min<std::uint64_t>(chunk_slots_ / per_seed, max_seeds) : 1;
    for (std::uint64_t j0 = 0; j0 < seed_count; j0 += seeds_per_pass) {
        const std::uint64_t seeds_here = std::min<std::uint64_t>(seeds_per_pass, seed_count - j0);
        for (std::uint64_t i0 = 0; i0 < count; i0 += span) {
            Pass p;
            p.seed_begin = j0;
            p.seeds = static_cast<std::uint32_t>(seeds_here);
            p.sample_begin = i0;
            p.samples = static_cast<std::uint32_t>(std::min<std::uint64_t>(span, count - i0));
            p.seeds_per_chunk = 1;
            p.chunks_per_seed = static_cast<std::uint32_t>(ceil_div(p.samples, chunk));
            for (std::uint64_t j = 0; j < seeds_here; ++j) {
                for (std::uint64_t q = 0; q < p.chunks_per_seed; ++q) {
                    const std::uint64_t rows = std::min<std::uint64_t>(chunk, p.samples - q * chunk);
                    p.chunks.push_back({(j0 + j) * count + i0 + q * chunk, rows});
                }
            }
            passes.push_back(std::move(p));
        }
    }
    return passes;
}

// Records one dispatch of `invocations` samples or parents per seed (x, folded into z past
// the workgroup-count limit) for step.seeds seeds (y).
void Vulkan::dispatch(VkCommandBuffer cmd, const Step& step, std::uint64_t invocations) const {
    vkCmdPushConstants(cmd, pipeline_layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Step), &step);
    const std::uint64_t groups = ceil_div(invocations, kWorkgroup);
    const std::uint64_t x = std::min<std::uint64_t>(groups, limits_.maxComputeWorkGroupCount[0]);
    const std::uint64_t z = ceil_div(groups, x);
    if (z > limits_.maxComputeWorkGroupCount[2]) {
        throw BackendError("vulkan: " + std::to_string(groups) + " workgroups exceed the device's grid");
    }
    vkCmdDispatch(cmd, static_cast<std::uint32_t>(x), step.seeds, static_cast<std::uint32_t>(z));
}

void Vulkan::generate(const std::uint64_t* seeds, std::size_t seed_count, const Request& request, void* out) {
    if (request.count == 0 || seed_count == 0) {
        return;
    }
    VkDevice device = device_.get();
    const std::uint64_t chunk = std::uint64_t{1} << log2_chunk_;
    // The level kernel for prefixes that one pass can hold; the index kernel otherwise.
    const bool level = request.kernel != Kernel::index && request.offset == 0 &&
                       ceil_div(request.count, chunk) <= chunk_slots_;
    const bool float32_in_shader = request.dtype == DType::float32;
    std::vector<Pass> passes = plan(seed_count, request);

    // Buffers: one per chunk, and the keys of every pass (each pass's keys at an aligned offset).
    std::vector<std::unique_ptr<HostBuffer>> buffers;
    struct Release {
        Vulkan& self;
        std::vector<std::unique_ptr<HostBuffer>>& buffers;
        ~Release() { self.release(buffers); }
    } release_on_exit{*this, buffers};

    const VkDeviceSize alignment = std::max<VkDeviceSize>(limits_.minStorageBufferOffsetAlignment, 8);
    VkDeviceSize keys_bytes = 0;
    for (Pass& p : passes) {
        p.keys_offset = keys_bytes;
        keys_bytes = round_up(keys_bytes + VkDeviceSize{8} * p.seeds, alignment);
    }
    buffers.push_back(acquire(keys_bytes));
    {
        auto* keys = static_cast<std::uint32_t*>(buffers[0]->mapped);
        for (const Pass& p : passes) {
            std::uint32_t* k = keys + p.keys_offset / 4;
            for (std::uint32_t j = 0; j < p.seeds; ++j) {
                const std::uint64_t seed = seeds[p.seed_begin + j];
                k[2 * j] = static_cast<std::uint32_t>(seed);
                k[2 * j + 1] = static_cast<std::uint32_t>(seed >> 32);
            }
        }
    }
    // Chunks: the caller's own memory where the driver can import it (8-byte rows, i.e. uint32
    // and float32; see importable()), else pooled mapped buffers.
    bool direct = import_alignment_ != 0 && request.dtype != DType::float64;
    for (const Pass& p : passes) {
        for (const ChunkPlan& c : p.chunks) {
            direct = direct && importable(reinterpret_cast<std::uintptr_t>(out) + c.out_row * 8, c.rows * 8);
        }
    }
    std::vector<std::vector<HostBuffer*>> pass_chunks(passes.size());
    if (direct) {
        for (std::size_t pi = 0; pi < passes.size() && direct; ++pi) {
            for (const ChunkPlan& c : passes[pi].chunks) {
                buffers.push_back(import_rows(static_cast<unsigned char*>(out) + c.out_row * 8, c.rows * 8));
                if (!buffers.back()) {
                    direct = false;
                    break;
                }
                pass_chunks[pi].push_back(buffers.back().get());
            }
        }
        if (!direct) {  // declined: drop what was imported, use pooled buffers for all
            buffers.resize(1);
            pass_chunks.assign(passes.size(), {});
        }
    }
    if (!direct) {
        for (std::size_t pi = 0; pi < passes.size(); ++pi) {
            for (const ChunkPlan& c : passes[pi].chunks) {
                buffers.push_back(acquire(c.rows * 8));
                pass_chunks[pi].push_back(buffers.back().get());
            }
        }
    }

    // Descriptor sets: one per pass.
    VkDescriptorPoolSize pool_size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                   static_cast<std::uint32_t>(passes.size() * (chunk_slots_ + 1))};
    VkDescriptorPoolCreateInfo pool_info{};
    pool_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    pool_info.maxSets = static_cast<std::uint32_t>(passes.size());
    pool_info.poolSizeCount = 1;
    pool_info.pPoolSizes = &pool_size;
    VkDescriptorPool pool_handle = VK_NULL_HANDLE;
    vk::check(vkCreateDescriptorPool(device, &pool_info, nullptr, &pool_handle), "vkCreateDescriptorPool");
    const vk::DescriptorPool descriptor_pool(device, pool_handle);
    std::vector<VkDescriptorSetLayout> layouts(passes.size(), set_layout_.get());
    std::vector<VkDescriptorSet> sets(passes.size());
    VkDescriptorSetAllocateInfo set_info{};
    set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    set_info.descriptorPool = pool_handle;
    set_info.descriptorSetCount = static_cast<std::uint32_t>(sets.size());
    set_info.pSetLayouts = layouts.data();
    vk::check(vkAllocateDescriptorSets(device, &set_info, sets.data()), "vkAllocateDescriptorSets");
    for (std::size_t pi = 0; pi < passes.size(); ++pi) {
        const Pass& p = passes[pi];
        VkDescriptorBufferInfo keys{buffers[0]->buffer.get(), p.keys_offset, VkDeviceSize{8} * p.seeds};
        std::vector<VkDescriptorBufferInfo> chunk_infos(chunk_slots_);
        for (std::uint32_t c = 0; c < chunk_slots_; ++c) {
            // Slots past the pass's chunks repeat its first one; the shader never indexes them.
            const std::size_t used = c < p.chunks.size() ? c : 0;
            chunk_infos[c] = {pass_chunks[pi][used]->buffer.get(), pass_chunks[pi][used]->offset,
                              p.chunks[used].rows * 8};
        }
        VkWriteDescriptorSet writes[2]{};
        writes[0].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        writes[0].dstSet = sets[pi];
        writes[0].dstBinding = 0;
        writes[0].descriptorCount = 1;
        writes[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[0].pBufferInfo = &keys;
        writes[1] = writes[0];
        writes[1].dstBinding = 1;
        writes[1].descriptorCount = chunk_slots_;
        writes[1].pBufferInfo = chunk_infos.data();
        vkUpdateDescriptorSets(device, 2, writes, 0, nullptr);
    }

    // One command buffer for the whole request.
    VkCommandPoolCreateInfo command_pool_info{};
    command_pool_info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    command_pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    command_pool_info.queueFamilyIndex = queue_family_;
    VkCommandPool command_pool_handle = VK_NULL_HANDLE;
    vk::check(vkCreateCommandPool(device, &command_pool_info, nullptr, &command_pool_handle), "vkCreateCommandPool");
    const vk::CommandPool command_pool(device, command_pool_handle);
    VkCommandBufferAllocateInfo command_info{};
    command_info.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    command_info.commandPool = command_pool_handle;
    command_info.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    command_info.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    vk::check(vkAllocateCommandBuffers(device, &command_info, &cmd), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo begin{};
    begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vk::check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");

    auto barrier = [&](VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
        VkMemoryBarrier b{};
        b.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
        b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        b.dstAccessMask = dst_access;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
    };
    auto step_of = [&](const Pass& p) {
        Step s;
        s.count = p.samples;
        s.seeds = p.seeds;
        s.seeds_per_chunk = p.seeds_per_chunk;
        s.chunks_per_seed = p.chunks_per_seed;
        s.log2_chunk = log2_chunk_;
        return s;
    };
    auto bind = [&](std::size_t pi) {
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout_.get(), 0, 1, &sets[pi], 0, nullptr);
    };

    // The index kernel for the samples [offset, offset + min(limit, samples)) of every pass.
    auto index_step = [&](std::uint64_t offset, std::uint64_t limit, bool to_float32) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, index_pipeline_.get());
        for (std::size_t pi = 0; pi < passes.size(); ++pi) {
            bind(pi);
            Step s = step_of(passes[pi]);
            s.width = static_cast<std::uint32_t>(std::min<std::uint64_t>(limit, passes[pi].samples));
            s.first_index = static_cast<std::uint32_t>(offset + passes[pi].sample_begin);
            s.float32_out = to_float32 ? 1u : 0u;
            dispatch(cmd, s, s.width);
        }
    };

    if (level) {
        const std::uint64_t count = request.count;
        // Samples 0..3 (level 0) by the index kernel: the level kernel starts at level 1, where
        // every invocation has a parent pair, so its shader has no other path (llvmpipe runs
        // both sides of every branch, masked).
        index_step(0, std::min<std::uint64_t>(count, 4), float32_in_shader && count <= 4);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, level_pipeline_.get());
        // One step per level N -> 4N, or per two levels (N -> 16N, see two_levels below), every
        // pass in it, a barrier before the next step.
        std::uint32_t levels = 0;  // levels with children below count: N = 4^0 .. 4^(levels - 1)
        for (std::uint64_t n = 1; n < count; n *= 4) {
            ++levels;
        }
        std::uint64_t n = 4;
        for (std::uint32_t lv = 1; lv < levels;) {
            barrier(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
            // Levels from 1 on go two at a time (the last two together), one dispatch each:
            // the children of a parent pair stay in registers as parents of the next level
            // (4^11 float32 on lavapipe, 2 vCPU: min 17.8 -> 13.8 ms). Three levels per
            // dispatch (64 samples per invocation held at once) measured slower on llvmpipe.
            const bool two = fuse_levels_ && (levels - lv) % 2 == 0;
            const std::uint32_t step_levels = two ? 2 : 1;
            const bool last = lv + step_levels == levels;
            for (std::size_t pi = 0; pi < passes.size(); ++pi) {
                bind(pi);
                Step s = step_of(passes[pi]);
                s.level = lv;
                s.two_levels = two ? 1u : 0u;
                // At the last level every parent is visited when float32 is asked (each converts
                // itself); otherwise only parents whose first child is inside the request. A
                // two-level step visits every parent of its first level (all its children are
                // below count: the next level has children).
                const bool convert = float32_in_shader && last;
                const std::uint64_t parents = (convert || two) ? n : std::min(n, count - n);
                // One invocation per parent pair (s, s + 1).
                s.width = static_cast<std::uint32_t>(ceil_div(parents, 2));
                s.float32_out = convert ? 1u : 0u;
                dispatch(cmd, s, s.width);
            }
            lv += step_levels;
            n *= two ? 16 : 4;
        }
    } else {
        index_step(request.offset, UINT64_MAX, float32_in_shader);
    }
    barrier(VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
    vk::check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

    VkFenceCreateInfo fence_info{};
    fence_info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    VkFence fence_handle = VK_NULL_HANDLE;
    vk::check(vkCreateFence(device, &fence_info, nullptr, &fence_handle), "vkCreateFence");
    const vk::Fence fence(device, fence_handle);
    VkSubmitInfo submit{};
    submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        vk::check(vkQueueSubmit(queue_, 1, &submit, fence_handle), "vkQueueSubmit");
    }
    vk::check(vkWaitForFences(device, 1, &fence_handle, VK_TRUE, UINT64_MAX), "vkWaitForFences");

    // Into the caller's rows: nothing to do for imported memory; else a copy per chunk (uint32,
    // float32) or the float64 conversion.
    if (direct) {
        g_direct_writes.fetch_add(1);
        return;
    }
    for (std::size_t pi = 0; pi < passes.size(); ++pi) {
        for (std::size_t c = 0; c < passes[pi].chunks.size(); ++c) {
            const ChunkPlan& plan_c = passes[pi].chunks[c];
            const auto* src = static_cast<const std::uint32_t*>(pass_chunks[pi][c]->mapped);
            const std::size_t values = static_cast<std::size_t>(plan_c.rows) * 2;
            if (request.dtype == DType::float64) {
                convert(src, values, DType::float64, static_cast<double*>(out) + plan_c.out_row * 2);
            } else {
                std::memcpy(static_cast<std::uint32_t*>(out) + plan_c.out_row * 2, src, values * 4);
            }
        }
    }
}

}  // namespace

std::size_t vulkan_validation_messages() { return g_validation_messages.load(); }

std::string vulkan_validation_last_message() {
    std::lock_guard<std::mutex> lock(g_validation_mutex);
    return g_validation_last;
}

bool vulkan_validation_enabled() { return g_validation_enabled.load(); }

VulkanSetupTimes vulkan_setup_times() { return g_setup_times; }

std::size_t vulkan_direct_writes() { return g_direct_writes.load(); }

std::unique_ptr<VulkanBackend> make_vulkan_backend() { return std::make_unique<Vulkan>(); }

}  // namespace ppj
