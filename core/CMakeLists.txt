find_package(Threads REQUIRED)
find_package(glm REQUIRED)

add_library(ppj_core STATIC
  src/registry.cpp
  src/output.cpp
  src/cpu/reference.cpp
  src/cpu/thread_pool.cpp
  src/cpu/cpu.cpp
  src/cpu/cpu_simd.cpp
  src/cpu/pmj02_simd.cpp
  src/cpu/pairs.cpp
)
target_include_directories(ppj_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
target_link_libraries(ppj_core PUBLIC Threads::Threads PRIVATE glm::glm)
target_compile_options(ppj_core PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# The internal headers (sequence.hpp, output.hpp, cpu/..., ...) for the tests and the benchmark.
add_library(ppj_core_internal INTERFACE)
target_include_directories(ppj_core_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
target_link_libraries(ppj_core_internal INTERFACE ppj_core glm::glm)

if(PPJ_VULKAN)
  add_subdirectory(src/vulkan)
else()
  target_sources(ppj_core PRIVATE src/vulkan/disabled.cpp)
endif()
