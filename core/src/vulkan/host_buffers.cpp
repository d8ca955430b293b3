// host_buffers.cpp - the buffer pool and the host-memory import of host_buffers.hpp.
#include "host_buffers.hpp"

#include <algorithm>

#include "plan.hpp"

namespace ppj::vk {

namespace {

constexpr VkDeviceSize kPoolBytes = VkDeviceSize{256} << 20;  // idle memory the pool keeps at most

}  // namespace

std::unique_ptr<HostBuffer> HostBuffers::acquire(VkDeviceSize bytes) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto best = free_.end();
        for (auto it = free_.begin(); it != free_.end(); ++it) {
            if ((*it)->capacity >= bytes && (*it)->capacity <= 2 * bytes + (VkDeviceSize{1} << 20) &&
                (best == free_.end() || (*it)->capacity < (*best)->capacity)) {
                best = it;
            }
        }
        if (best != free_.end()) {
            std::unique_ptr<HostBuffer> found = std::move(*best);
            free_.erase(best);
            return found;
        }
    }
    VkDevice device = context_.device();
    auto buffer = std::make_unique<HostBuffer>();
    VkBufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.size = std::max<VkDeviceSize>(bytes, 256);
    info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer handle = VK_NULL_HANDLE;
    check(vkCreateBuffer(device, &info, nullptr, &handle), "vkCreateBuffer");
    buffer->buffer = Buffer(device, handle);
    buffer->capacity = info.size;

    VkMemoryRequirements requirements{};
    vkGetBufferMemoryRequirements(device, handle, &requirements);
    VkMemoryAllocateInfo allocate{};
    allocate.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    allocate.allocationSize = requirements.size;
    allocate.memoryTypeIndex = host_memory_type(requirements.memoryTypeBits);
    VkDeviceMemory memory = VK_NULL_HANDLE;
    check(vkAllocateMemory(device, &allocate, nullptr, &memory), "vkAllocateMemory");
    buffer->memory = Memory(device, memory);
    check(vkBindBufferMemory(device, handle, memory, 0), "vkBindBufferMemory");
    check(vkMapMemory(device, memory, 0, VK_WHOLE_SIZE, 0, &buffer->mapped), "vkMapMemory");
    return buffer;
}

// Host-visible and coherent (the spec guarantees one such type for every buffer), cached where
// possible (CPU reads of the results); on lavapipe the single type has all flags.
std::uint32_t HostBuffers::host_memory_type(std::uint32_t type_bits) const {
    const VkPhysicalDeviceMemoryProperties& memory = context_.memory();
    const VkMemoryPropertyFlags wanted[] = {
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT | VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT};
    for (VkMemoryPropertyFlags flags : wanted) {
        for (std::uint32_t t = 0; t < memory.memoryTypeCount; ++t) {
            if ((type_bits & (1u << t)) != 0 && (memory.memoryTypes[t].propertyFlags & flags) == flags) {
                return t;
            }
        }
    }
    throw BackendError("vulkan: no host-visible coherent memory type for a storage buffer");
}

// A storage buffer over the caller's memory [pointer, pointer + bytes), both aligned to
// minImportedHostPointerAlignment; null when the driver declines it (the caller then uses a
// pooled buffer).
std::unique_ptr<HostBuffer> HostBuffers::import_host(void* pointer, VkDeviceSize bytes) {
    VkDevice device = context_.device();
    VkMemoryHostPointerPropertiesEXT pointer_properties{};
    pointer_properties.sType = VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT;
    if (context_.host_pointer_properties()(device, VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT, pointer,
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
    check(vkCreateBuffer(device, &info, nullptr, &handle), "vkCreateBuffer");
    buffer->buffer = Buffer(device, handle);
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
    buffer->memory = Memory(device, memory);
    check(vkBindBufferMemory(device, handle, memory, 0), "vkBindBufferMemory");
    buffer->mapped = pointer;
    buffer->capacity = bytes;
    buffer->imported = true;
    return buffer;
}

// Importable: exactly aligned to minImportedHostPointerAlignment, or, on a CPU-type device,
// inside the whole pages around them. A CPU device's shader stores are plain stores of exactly
// the bytes addressed, so the bytes of those pages outside the rows are never written; a GPU
// might write back whole cache lines, so there only exactly aligned rows are imported.
bool HostBuffers::importable(std::uintptr_t address, VkDeviceSize bytes) const {
    const VkDeviceSize a = context_.import_alignment();
    if (a == 0) {
        return false;
    }
    if (address % a == 0 && bytes % a == 0) {
        return true;
    }
    const std::uintptr_t base = address / a * a;
    const VkDeviceSize size = round_up(address + bytes, a) - base;
    return context_.is_cpu() &&
           (address - base) % std::max<VkDeviceSize>(context_.limits().minStorageBufferOffsetAlignment, 1) == 0 &&
           size <= context_.max_allocation();
}

std::unique_ptr<HostBuffer> HostBuffers::import_rows(void* rows, VkDeviceSize bytes) {
    const VkDeviceSize a = context_.import_alignment();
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

void HostBuffers::release(std::vector<std::unique_ptr<HostBuffer>>& buffers) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& b : buffers) {
        if (b && !b->imported) {
            free_.push_back(std::move(b));
        }
    }
    buffers.clear();
    // Drop the oldest while over the budget.
    VkDeviceSize total = 0;
    for (const auto& b : free_) {
        total += b->capacity;
    }
    while (total > kPoolBytes && !free_.empty()) {
        total -= free_.front()->capacity;
        free_.erase(free_.begin());
    }
}

}  // namespace ppj::vk
