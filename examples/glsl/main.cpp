// main.cpp - a minimal Vulkan host for ppj_samples.comp: one dispatch, then the samples the
// shader wrote, printed as examples/cpp prints them (index, x, y as uint32, x, y as float32).
//
//   ppj_glsl_example [--algorithm pj-1|pmj02-1|sobol-1] [--seed S] [--offset K] [--count N] [--pair D]
//
// Runs on the first Vulkan device with a compute queue (Mesa lavapipe where there is no GPU).
// PPJ_EXAMPLE_VALIDATION=1 turns the Khronos validation layer on; any message it reports then
// fails the run (exit 3). The program uses no part of ppj on the host: the bits come from the
// shader alone.
#include <vulkan/vulkan.h>

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef PPJ_EXAMPLE_SPV
#error "PPJ_EXAMPLE_SPV: the path of the compiled ppj_samples.comp (see CMakeLists.txt)"
#endif

namespace {

struct Params {
    std::uint32_t seed_lo, seed_hi, offset, count, algorithm, pair;
};

void check(VkResult result, const char* call) {
    if (result != VK_SUCCESS) {
        throw std::runtime_error(std::string(call) + " failed with VkResult " + std::to_string(result));
    }
}

std::uint64_t parse_number(const std::string& name, const std::string& text, std::uint64_t max) {
    std::size_t used = 0;
    unsigned long long value = 0;
    try {
        value = std::stoull(text, &used, 0);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != text.size() || text.empty() || text[0] == '-' || value > max) {
        throw std::invalid_argument(name + " must be an integer in 0.." + std::to_string(max) + "; got '" + text + "'");
    }
    return value;
}

Params parse(int argc, char** argv) {
    std::uint64_t seed = 0;
    std::uint64_t offset = 0;
    std::uint64_t count = 8;
    Params p{};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (i + 1 >= argc) {
            throw std::invalid_argument(a + " needs a value");
        }
        const std::string v = argv[++i];
        if (a == "--algorithm") {
            if (v != "pj-1" && v != "pmj02-1" && v != "sobol-1") {
                throw std::invalid_argument("--algorithm must be pj-1, pmj02-1 or sobol-1; got '" + v + "'");
            }
            p.algorithm = (v == "pmj02-1") ? 1u : (v == "sobol-1") ? 2u : 0u;
        } else if (a == "--seed") {
            seed = parse_number(a, v, ~std::uint64_t{0});
        } else if (a == "--offset") {
            offset = parse_number(a, v, 0xFFFFFFFFu);
        } else if (a == "--count") {
            count = parse_number(a, v, std::uint64_t{1} << 20);
        } else if (a == "--pair") {
            p.pair = static_cast<std::uint32_t>(parse_number(a, v, 63));
        } else {
            throw std::invalid_argument("unknown argument '" + a + "' (see the top of examples/glsl/main.cpp)");
        }
    }
    if (offset + count > (std::uint64_t{1} << 32)) {
        throw std::invalid_argument("--offset + --count must be at most 2^32 (the index space)");
    }
    p.seed_lo = static_cast<std::uint32_t>(seed);
    p.seed_hi = static_cast<std::uint32_t>(seed >> 32);
    p.offset = static_cast<std::uint32_t>(offset);
    p.count = static_cast<std::uint32_t>(count);
    return p;
}

std::vector<std::uint32_t> read_spirv(const char* path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw std::runtime_error(std::string("cannot open the SPIR-V file ") + path);
    }
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.empty() || bytes.size() % 4 != 0) {
        throw std::runtime_error(std::string("cannot read the SPIR-V file ") + path);
    }
    std::vector<std::uint32_t> words(bytes.size() / 4);
    std::memcpy(words.data(), bytes.data(), bytes.size());
    return words;
}

unsigned g_validation_messages = 0;

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
    std::fprintf(stderr, "validation: %s\n", data->pMessage);
    ++g_validation_messages;
    return VK_FALSE;
}

// Everything the one dispatch needs, destroyed in reverse order of creation.
struct Vulkan {
    VkInstance instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkBuffer buffers[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};
    VkDeviceMemory memory[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};
    VkShaderModule shader = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
    VkPipelineLayout pipeline_layout = VK_NULL_HANDLE;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VkCommandPool command_pool = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;

    ~Vulkan() {
        if (device != VK_NULL_HANDLE) {
            vkDeviceWaitIdle(device);
            vkDestroyFence(device, fence, nullptr);
            vkDestroyCommandPool(device, command_pool, nullptr);
            vkDestroyDescriptorPool(device, pool, nullptr);
            vkDestroyPipeline(device, pipeline, nullptr);
            vkDestroyPipelineLayout(device, pipeline_layout, nullptr);
            vkDestroyDescriptorSetLayout(device, set_layout, nullptr);
            vkDestroyShaderModule(device, shader, nullptr);
            for (int b = 0; b < 2; ++b) {
                vkDestroyBuffer(device, buffers[b], nullptr);
                vkFreeMemory(device, memory[b], nullptr);
            }
            vkDestroyDevice(device, nullptr);
        }
        if (messenger != VK_NULL_HANDLE) {
            auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
                vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
            destroy(instance, messenger, nullptr);
        }
        if (instance != VK_NULL_HANDLE) {
            vkDestroyInstance(instance, nullptr);
        }
    }
};

void make_instance(Vulkan& vk, bool validation) {
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "ppj_glsl_example";
    app.apiVersion = VK_API_VERSION_1_1;
    const char* layer = "VK_LAYER_KHRONOS_validation";
    const char* extension = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    if (validation) {
        info.enabledLayerCount = 1;
        info.ppEnabledLayerNames = &layer;
        info.enabledExtensionCount = 1;
        info.ppEnabledExtensionNames = &extension;
    }
    check(vkCreateInstance(&info, nullptr, &vk.instance), "vkCreateInstance");
    if (validation) {
        VkDebugUtilsMessengerCreateInfoEXT m{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        m.messageSeverity =
            VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        m.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
        m.pfnUserCallback = on_validation;
        auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(vk.instance, "vkCreateDebugUtilsMessengerEXT"));
        check(create ? create(vk.instance, &m, nullptr, &vk.messenger) : VK_ERROR_EXTENSION_NOT_PRESENT,
              "vkCreateDebugUtilsMessengerEXT");
    }
}

// The first device with a compute queue; its queue family.
VkPhysicalDevice pick_device(VkInstance instance, std::uint32_t& family) {
    std::uint32_t n = 0;
    check(vkEnumeratePhysicalDevices(instance, &n, nullptr), "vkEnumeratePhysicalDevices");
    std::vector<VkPhysicalDevice> devices(n);
    check(vkEnumeratePhysicalDevices(instance, &n, devices.data()), "vkEnumeratePhysicalDevices");
    for (VkPhysicalDevice d : devices) {
        std::uint32_t q = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(d, &q, nullptr);
        std::vector<VkQueueFamilyProperties> families(q);
        vkGetPhysicalDeviceQueueFamilyProperties(d, &q, families.data());
        for (std::uint32_t f = 0; f < q; ++f) {
            if (families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) {
                family = f;
                return d;
            }
        }
    }
    throw std::runtime_error("no Vulkan device with a compute queue");
}

// A host-visible, coherent storage buffer of `bytes`.
void make_buffer(Vulkan& vk, VkPhysicalDevice physical, int b, VkDeviceSize bytes) {
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = bytes;
    info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    check(vkCreateBuffer(vk.device, &info, nullptr, &vk.buffers[b]), "vkCreateBuffer");
    VkMemoryRequirements need;
    vkGetBufferMemoryRequirements(vk.device, vk.buffers[b], &need);
    VkPhysicalDeviceMemoryProperties props;
    vkGetPhysicalDeviceMemoryProperties(physical, &props);
    const VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    std::uint32_t type = props.memoryTypeCount;
    for (std::uint32_t t = 0; t < props.memoryTypeCount; ++t) {
        if ((need.memoryTypeBits & (1u << t)) && (props.memoryTypes[t].propertyFlags & want) == want) {
            type = t;
            break;
        }
    }
    if (type == props.memoryTypeCount) {
        throw std::runtime_error("no host-visible coherent memory type");
    }
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = need.size;
    alloc.memoryTypeIndex = type;
    check(vkAllocateMemory(vk.device, &alloc, nullptr, &vk.memory[b]), "vkAllocateMemory");
    check(vkBindBufferMemory(vk.device, vk.buffers[b], vk.memory[b], 0), "vkBindBufferMemory");
}

void make_pipeline(Vulkan& vk) {
    const std::vector<std::uint32_t> code = read_spirv(PPJ_EXAMPLE_SPV);
    VkShaderModuleCreateInfo module{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    module.codeSize = code.size() * 4;
    module.pCode = code.data();
    check(vkCreateShaderModule(vk.device, &module, nullptr, &vk.shader), "vkCreateShaderModule");
    VkDescriptorSetLayoutBinding bindings[2] = {};
    for (std::uint32_t b = 0; b < 2; ++b) {
        bindings[b].binding = b;
        bindings[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        bindings[b].descriptorCount = 1;
        bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo set{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    set.bindingCount = 2;
    set.pBindings = bindings;
    check(vkCreateDescriptorSetLayout(vk.device, &set, nullptr, &vk.set_layout), "vkCreateDescriptorSetLayout");
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Params)};
    VkPipelineLayoutCreateInfo layout{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layout.setLayoutCount = 1;
    layout.pSetLayouts = &vk.set_layout;
    layout.pushConstantRangeCount = 1;
    layout.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(vk.device, &layout, nullptr, &vk.pipeline_layout), "vkCreatePipelineLayout");
    VkComputePipelineCreateInfo pipeline{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    pipeline.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    pipeline.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipeline.stage.module = vk.shader;
    pipeline.stage.pName = "main";
    pipeline.layout = vk.pipeline_layout;
    check(vkCreateComputePipelines(vk.device, VK_NULL_HANDLE, 1, &pipeline, nullptr, &vk.pipeline),
          "vkCreateComputePipelines");
}

// One dispatch of ceil(count / 64) workgroups; waits for it; leaves the results in the buffers.
void run(Vulkan& vk, std::uint32_t family, const Params& params) {
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.maxSets = 1;
    pool.poolSizeCount = 1;
    pool.pPoolSizes = &size;
    check(vkCreateDescriptorPool(vk.device, &pool, nullptr, &vk.pool), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = vk.pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &vk.set_layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    check(vkAllocateDescriptorSets(vk.device, &alloc, &set), "vkAllocateDescriptorSets");
    VkDescriptorBufferInfo infos[2] = {{vk.buffers[0], 0, VK_WHOLE_SIZE}, {vk.buffers[1], 0, VK_WHOLE_SIZE}};
    VkWriteDescriptorSet writes[2] = {};
    for (std::uint32_t b = 0; b < 2; ++b) {
        writes[b].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        writes[b].dstSet = set;
        writes[b].dstBinding = b;
        writes[b].descriptorCount = 1;
        writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[b].pBufferInfo = &infos[b];
    }
    vkUpdateDescriptorSets(vk.device, 2, writes, 0, nullptr);

    VkCommandPoolCreateInfo cp{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    cp.queueFamilyIndex = family;
    check(vkCreateCommandPool(vk.device, &cp, nullptr, &vk.command_pool), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo cb{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cb.commandPool = vk.command_pool;
    cb.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cb.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    check(vkAllocateCommandBuffers(vk.device, &cb, &cmd), "vkAllocateCommandBuffers");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, vk.pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, vk.pipeline_layout, 0, 1, &set, 0, nullptr);
    vkCmdPushConstants(cmd, vk.pipeline_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Params), &params);
    vkCmdDispatch(cmd, (params.count + 63) / 64, 1, 1);
    // Shader writes -> host reads.
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
    check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

    VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    check(vkCreateFence(vk.device, &fence, nullptr, &vk.fence), "vkCreateFence");
    VkQueue queue = VK_NULL_HANDLE;
    vkGetDeviceQueue(vk.device, family, 0, &queue);
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    check(vkQueueSubmit(queue, 1, &submit, vk.fence), "vkQueueSubmit");
    check(vkWaitForFences(vk.device, 1, &vk.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Params params = parse(argc, argv);
        const char* env = std::getenv("PPJ_EXAMPLE_VALIDATION");
        const bool validation = env != nullptr && std::string(env) == "1";
        if (params.count == 0) {
            return 0;
        }
        Vulkan vk;
        make_instance(vk, validation);
        std::uint32_t family = 0;
        const VkPhysicalDevice physical = pick_device(vk.instance, family);
        const float priority = 1.0f;
        VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        queue.queueFamilyIndex = family;
        queue.queueCount = 1;
        queue.pQueuePriorities = &priority;
        VkDeviceCreateInfo device{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
        device.queueCreateInfoCount = 1;
        device.pQueueCreateInfos = &queue;
        check(vkCreateDevice(physical, &device, nullptr, &vk.device), "vkCreateDevice");
        const VkDeviceSize bytes = VkDeviceSize{params.count} * 8;
        make_buffer(vk, physical, 0, bytes);
        make_buffer(vk, physical, 1, bytes);
        make_pipeline(vk);
        run(vk, family, params);

        void* raw = nullptr;
        void* f32 = nullptr;
        check(vkMapMemory(vk.device, vk.memory[0], 0, bytes, 0, &raw), "vkMapMemory");
        check(vkMapMemory(vk.device, vk.memory[1], 0, bytes, 0, &f32), "vkMapMemory");
        const auto* xy = static_cast<const std::uint32_t*>(raw);
        const auto* f = static_cast<const float*>(f32);
        for (std::uint32_t i = 0; i < params.count; ++i) {
            std::printf("%" PRIu64 " %" PRIu32 " %" PRIu32 " %.9g %.9g\n", std::uint64_t{params.offset} + i, xy[2 * i],
                        xy[2 * i + 1], static_cast<double>(f[2 * i]), static_cast<double>(f[2 * i + 1]));
        }
        vkUnmapMemory(vk.device, vk.memory[0]);
        vkUnmapMemory(vk.device, vk.memory[1]);
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "ppj_glsl_example: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ppj_glsl_example: %s\n", e.what());
        return 1;
    }
    if (g_validation_messages != 0) {
        std::fprintf(stderr, "ppj_glsl_example: %u validation messages\n", g_validation_messages);
        return 3;
    }
    return 0;
}
