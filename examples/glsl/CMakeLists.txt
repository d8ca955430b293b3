# A user's shaders with ppj samples inline, against an installed ppj:
#   cmake --install build --prefix P            (in the ppj source tree)
#   cmake -S examples/glsl -B build-glsl -DCMAKE_PREFIX_PATH=P && cmake --build build-glsl
#   build-glsl/ppj_glsl_example --count 4 --seed 7
# The shaders include only "ppj/*.glsl" from ppj_SHADER_INCLUDE_DIR (P/include); the host
# program is plain Vulkan and links nothing of ppj.
cmake_minimum_required(VERSION 3.20)
project(ppj_example_glsl LANGUAGES CXX)

find_package(ppj CONFIG REQUIRED)
find_package(Vulkan REQUIRED)
find_program(GLSLANG_VALIDATOR NAMES glslangValidator HINTS ${Vulkan_GLSLANG_VALIDATOR_EXECUTABLE} REQUIRED)

# ppj_samples.comp is run by the host program; ppj_jitter.frag shows the fragment stage (compiled only).
set(_spv)
foreach(_shader ppj_samples.comp ppj_jitter.frag)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/${_shader}.spv)
  add_custom_command(
    OUTPUT ${_out}
    COMMAND ${GLSLANG_VALIDATOR} --quiet -V --target-env vulkan1.1 -I${ppj_SHADER_INCLUDE_DIR}
            -o ${_out} ${CMAKE_CURRENT_SOURCE_DIR}/${_shader}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_shader}
    COMMENT "glslangValidator: ${_shader} (-I ${ppj_SHADER_INCLUDE_DIR})"
    VERBATIM)
  list(APPEND _spv ${_out})
endforeach()
add_custom_target(ppj_example_shaders ALL DEPENDS ${_spv})

add_executable(ppj_glsl_example main.cpp)
target_compile_features(ppj_glsl_example PRIVATE cxx_std_17)
target_link_libraries(ppj_glsl_example PRIVATE Vulkan::Vulkan)
target_compile_definitions(ppj_glsl_example PRIVATE PPJ_EXAMPLE_SPV="${CMAKE_CURRENT_BINARY_DIR}/ppj_samples.comp.spv")
add_dependencies(ppj_glsl_example ppj_example_shaders)
