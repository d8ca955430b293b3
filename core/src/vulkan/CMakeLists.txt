# Placeholder until the Vulkan backend lands: the core builds without it.
target_sources(ppj_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../vulkan_disabled.cpp)
