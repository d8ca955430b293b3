// host_buffers.hpp - the host memory the shader writes: pooled mapped buffers, or the caller's own.
//
// Where the driver offers VK_EXT_external_memory_host (lavapipe does), a chunk can be the
// caller's `out` itself, imported: no copy at all. Otherwise chunks are pooled host-visible
// (cached where possible) buffers, mapped for their whole life, and the backend copies out.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "context.hpp"
#include "handles.hpp"

namespace ppj::vk {

// One host-visible storage buffer, mapped for its whole life.
struct HostBuffer {
    Buffer buffer;
    Memory memory;
    void* mapped = nullptr;
    VkDeviceSize capacity = 0;
    bool imported = false;    // the caller's memory (VK_EXT_external_memory_host): not pooled
    VkDeviceSize offset = 0;  // where the rows begin in the buffer (imported page windows)
};

class HostBuffers {
  public:
    explicit HostBuffers(const Context& context) : context_(context) {}
    HostBuffers(const HostBuffers&) = delete;
    HostBuffers& operator=(const HostBuffers&) = delete;

    // A mapped host-visible storage buffer of at least `bytes`, from the pool or new.
    std::unique_ptr<HostBuffer> acquire(VkDeviceSize bytes);

    // Whether the caller's rows [address, address + bytes) can be imported (see host_buffers.cpp).
    bool importable(std::uintptr_t address, VkDeviceSize bytes) const;

    // A buffer over the caller's rows [rows, rows + bytes), which importable() accepted; null
    // when the driver declines it.
    std::unique_ptr<HostBuffer> import_rows(void* rows, VkDeviceSize bytes);

    // Returns the pooled buffers among `buffers` to the pool (imported ones are dropped) and
    // clears `buffers`.
    void release(std::vector<std::unique_ptr<HostBuffer>>& buffers);

  private:
    std::unique_ptr<HostBuffer> import_host(void* pointer, VkDeviceSize bytes);
    std::uint32_t host_memory_type(std::uint32_t type_bits) const;

    const Context& context_;
    std::mutex mutex_;
    std::vector<std::unique_ptr<HostBuffer>> free_;  // idle buffers, mapped; newest last
};

}  // namespace ppj::vk
