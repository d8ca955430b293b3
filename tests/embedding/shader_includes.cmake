# shader_includes.cmake - each installed shader definition compiles on its own: a compute shader
# that includes only "ppj/NAME.glsl" (nothing defined before it) and calls its functions, with
# glslangValidator -I PREFIX/include, checked by spirv-val when present. float64 needs the
# shader's own float64 support, so only its own shader uses it.
#   cmake -DPREFIX=... -DWORK=... -DGLSLANG=... [-DSPIRV_VAL=...] -P shader_includes.cmake
foreach(_var PREFIX WORK GLSLANG)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "shader_includes.cmake needs -D${_var}=...")
  endif()
endforeach()
include(${CMAKE_CURRENT_LIST_DIR}/cases.cmake)

set(_call_pj1 "pj1_sample(pj1_key(p.x, p.y), p.z)")
set(_call_owen "uvec2(ppj_owen_hash(p.z, p.x), ppj_owen_scramble(p.z, p.y))")
set(_call_pmj02 "pmj02_sample(pmj02_key(p.x, p.y), p.z) ^ uvec2(pmj02_sobol1_reversed(p.z))")
set(_call_padding "uvec2(ppj_padding_index(ppj_padding_pair(p.x, p.y, 3u), p.z))")
set(_call_frame "uvec2(ppj_frame_index(ppj_frame_key(p.x, p.y), ppj_frame_levels(1920u, 1080u), ppj_frame_block_log2(p.w), p.z & 2047u, p.z >> 21u, 0u))")
set(_call_sobol "sobol1_pair_sample(p.x, p.y, p.w, p.z) ^ sobol1_dims23_reversed(p.z)")
set(_call_float "floatBitsToUint(ppj_float32(p.xy)) ^ uvec2(floatBitsToUint(ppj_float32(p.z)))")
set(_call_float64 "uvec2(ppj_float64(p.xy) * 4294967296.0lf) ^ uvec2(ppj_float64(p.z) * 4294967296.0lf)")

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
foreach(_name pj1 owen pmj02 padding sobol frame float float64)
  set(_header ${_name})
  if(_name STREQUAL "float64")
    set(_header float)
  endif()
  file(WRITE ${WORK}/${_name}.comp "#version 450
#extension GL_GOOGLE_include_directive : require
#include \"ppj/${_header}.glsl\"
layout(local_size_x = 1) in;
layout(std430, binding = 0) buffer Io { uvec4 p; uvec2 out_xy; };
void main() { out_xy = ${_call_${_name}}; }
")
  ppj_embedding_run(_out ${GLSLANG} --quiet -V --target-env vulkan1.1 -I${PREFIX}/include
                    -o ${WORK}/${_name}.spv ${WORK}/${_name}.comp)
  if(SPIRV_VAL)
    ppj_embedding_run(_out ${SPIRV_VAL} --target-env vulkan1.1 ${WORK}/${_name}.spv)
  endif()
endforeach()
message(STATUS "every ppj/*.glsl compiles on its own against ${PREFIX}/include")
