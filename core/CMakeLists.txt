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
  src/cpu/self_check.cpp
  src/cpu/frames.cpp
  src/frame.cpp
)
add_library(ppj::ppj ALIAS ppj_core)
include(${CMAKE_CURRENT_SOURCE_DIR}/cpu_isa.cmake)
# Installed as libppj.a, exported as ppj::ppj. The public headers (include/ppj) and the shader
# definitions (shaders, installed beside them as include/ppj/*.glsl) are one include tree:
# ppj/glsl.hpp includes "pj1.glsl" from its own directory once installed.
set_target_properties(ppj_core PROPERTIES OUTPUT_NAME ppj EXPORT_NAME ppj)
target_include_directories(ppj_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/shaders>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# GLM is public: ppj/sample.hpp compiles the shader definitions through it.
target_link_libraries(ppj_core PUBLIC Threads::Threads glm::glm)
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

# The shader definitions a user's shader or C++ includes (not the backend's own kernels).
set(PPJ_SHADER_INCLUDES)
foreach(_file pj1 owen pmj02 padding sobol frame float)
  list(APPEND PPJ_SHADER_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/shaders/${_file}.glsl)
endforeach()
set(PPJ_SHADER_INCLUDES ${PPJ_SHADER_INCLUDES} PARENT_SCOPE)
include(${PROJECT_SOURCE_DIR}/cmake/install.cmake)
