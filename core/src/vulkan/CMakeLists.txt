# The Vulkan compute backend: core/shaders/ppj_generate.comp compiled by glslangValidator at
# build time into SPIR-V headers in the build tree (one per kernel: pj-1's level and index,
# pmj02-1's, the padded pairs of each, and the frames of each), and the host code, one room
# per job: context (instance, device choice), pipelines, host_buffers (pool, host import),
# plan (chunk and pass arithmetic, no Vulkan calls), backend (bind, record, submit, read back).
find_package(Vulkan REQUIRED)
find_program(PPJ_GLSLANG_VALIDATOR NAMES glslangValidator HINTS ${Vulkan_GLSLANG_VALIDATOR_EXECUTABLE} REQUIRED)

set(_ppj_shader_dir ${PROJECT_SOURCE_DIR}/core/shaders)
set(_ppj_spv_headers)
foreach(_kernel level index pmj02 pairs_pj1 pairs_pmj02 frame_pj1 frame_pmj02)
  string(TOUPPER ${_kernel} _define)
  set(_header ${CMAKE_CURRENT_BINARY_DIR}/ppj_${_kernel}_spv.h)
  add_custom_command(
    OUTPUT ${_header}
    COMMAND ${PPJ_GLSLANG_VALIDATOR} --quiet -V --target-env vulkan1.1 -DPPJ_KERNEL_${_define}
            --vn ppj_${_kernel}_spv -o ${_header} ${_ppj_shader_dir}/ppj_generate.comp
    DEPENDS ${_ppj_shader_dir}/ppj_generate.comp ${_ppj_shader_dir}/pj1.glsl ${_ppj_shader_dir}/owen.glsl
            ${_ppj_shader_dir}/pmj02.glsl ${_ppj_shader_dir}/padding.glsl ${_ppj_shader_dir}/frame.glsl
    COMMENT "glslangValidator: ppj_generate.comp (${_kernel} kernel) -> ppj_${_kernel}_spv.h"
    VERBATIM)
  list(APPEND _ppj_spv_headers ${_header})
endforeach()
add_custom_target(ppj_vulkan_shaders DEPENDS ${_ppj_spv_headers})

target_sources(ppj_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/handles.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/validation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plan.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/context.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipelines.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/host_buffers.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backend.cpp)
add_dependencies(ppj_core ppj_vulkan_shaders)
target_include_directories(ppj_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ppj_core PRIVATE Vulkan::Vulkan)
# The tests read the validation counters (validation.hpp), the plan (plan.hpp) and the device
# ranking (context.hpp).
target_include_directories(ppj_core_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
