// handles.cpp - the names of VkResult values, for the messages of check() (handles.hpp).
#include "handles.hpp"

namespace ppj::vk {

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

}  // namespace ppj::vk
