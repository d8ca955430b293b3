# The Vulkan compute backend: core/shaders/ppj_generate.comp compiled by glslangValidator at
# build time into SPIR-V headers in the build tree (one per kernel: pj-1's level and index,
# pmj02-1's, the padded pairs of each of pj-1, pmj02-1 and sobol-1, and the frames), and the host code, one room
# per job: context (instance, device choice), pipelines, host_buffers (pool, host import),
# plan (chunk and pass arithmetic, no Vulkan calls), backend (bind, record, submit, read back),
# loader (the Vulkan loader opened with dlopen at run time, and the table of the commands used).
# The core needs the Vulkan headers only: it does not link the loader, so a program (or a wheel)
# built with this backend runs where no loader is installed, the backend then unavailable.
find_path(PPJ_VULKAN_INCLUDE_DIR vulkan/vulkan.h HINTS ${Vulkan_INCLUDE_DIR} REQUIRED)
find_program(PPJ_GLSLANG_VALIDATOR NAMES glslangValidator HINTS ${Vulkan_GLSLANG_VALIDATOR_EXECUTABLE} REQUIRED)

set(_ppj_shader_dir ${PROJECT_SOURCE_DIR}/core/shaders)
set(_ppj_spv_headers)
foreach(_kernel level index pmj02 pairs_pj1 pairs_pmj02 pairs_sobol frame_pj1 frame_pmj02 frame_sobol)
  string(TOUPPER ${_kernel} _define)
  set(_header ${CMAKE_CURRENT_BINARY_DIR}/ppj_${_kernel}_spv.h)
  add_custom_command(
    OUTPUT ${_header}
    COMMAND ${PPJ_GLSLANG_VALIDATOR} --quiet -V --target-env vulkan1.1 -DPPJ_KERNEL_${_define}
            --vn ppj_${_kernel}_spv -o ${_header} ${_ppj_shader_dir}/ppj_generate.comp
    DEPENDS ${_ppj_shader_dir}/ppj_generate.comp ${_ppj_shader_dir}/pj1.glsl ${_ppj_shader_dir}/owen.glsl
            ${_ppj_shader_dir}/pmj02.glsl ${_ppj_shader_dir}/padding.glsl ${_ppj_shader_dir}/sobol.glsl
            ${_ppj_shader_dir}/frame.glsl
    COMMENT "glslangValidator: ppj_generate.comp (${_kernel} kernel) -> ppj_${_kernel}_spv.h"
    VERBATIM)
  list(APPEND _ppj_spv_headers ${_header})
endforeach()
add_custom_target(ppj_vulkan_shaders DEPENDS ${_ppj_spv_headers})

set(_ppj_vulkan_sources
  ${CMAKE_CURRENT_SOURCE_DIR}/loader.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/handles.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/validation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/plan.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/context.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipelines.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/host_buffers.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/backend.cpp)
target_sources(ppj_core PRIVATE ${_ppj_vulkan_sources})
# No prototypes: every command is called through the table of loader.hpp.
set_source_files_properties(${_ppj_vulkan_sources} TARGET_DIRECTORY ppj_core PROPERTIES COMPILE_DEFINITIONS VK_NO_PROTOTYPES)
add_dependencies(ppj_core ppj_vulkan_shaders)
target_include_directories(ppj_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(ppj_core SYSTEM PRIVATE ${PPJ_VULKAN_INCLUDE_DIR})
# dlopen and dlsym (part of libc from glibc 2.34; libdl before).
target_link_libraries(ppj_core PRIVATE ${CMAKE_DL_LIBS})
# The tests read the validation counters (validation.hpp), the plan (plan.hpp) and the device
# ranking (context.hpp).
target_include_directories(ppj_core_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(ppj_core_internal SYSTEM INTERFACE ${PPJ_VULKAN_INCLUDE_DIR})
