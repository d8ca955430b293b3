# Embedding ppj in a user's program, as a user does it: `cmake --install` into a prefix in the
# build tree, then examples/cpp (find_package and pkg-config) and examples/glsl built as projects
# of their own against that prefix and compared with ppj_embedding_expected on the windows of
# cases.cmake. ctest names "embedding."; the install runs first (fixture ppj_installed).
add_executable(ppj_embedding_expected expected.cpp)
target_link_libraries(ppj_embedding_expected PRIVATE ppj::ppj)
target_compile_options(ppj_embedding_expected PRIVATE -Wall -Wextra -Wpedantic)

set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(_common -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPREFIX=${_prefix} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
            -DVERSION=${PROJECT_VERSION} -DEXPECTED=$<TARGET_FILE:ppj_embedding_expected>)

add_test(NAME embedding.install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} ${_common}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install.cmake)
set_tests_properties(embedding.install PROPERTIES FIXTURES_SETUP ppj_installed TIMEOUT 120)

add_test(NAME embedding.cpp_example_find_package
         COMMAND ${CMAKE_COMMAND} -DEXAMPLE=cpp ${_common} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/example-cpp
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
find_program(PPJ_PKG_CONFIG NAMES pkg-config pkgconf REQUIRED)
add_test(NAME embedding.cpp_example_pkg_config
         COMMAND ${CMAKE_COMMAND} ${_common} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/example-pc
                 -DCXX=${CMAKE_CXX_COMPILER} -DPKG_CONFIG=${PPJ_PKG_CONFIG}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/pkg_config.cmake)
set_tests_properties(embedding.cpp_example_find_package embedding.cpp_example_pkg_config PROPERTIES
  FIXTURES_REQUIRED ppj_installed ENVIRONMENT "XDG_RUNTIME_DIR=/tmp" TIMEOUT 600)

if(PPJ_VULKAN)
  find_program(PPJ_SPIRV_VAL NAMES spirv-val)
  add_test(NAME embedding.shader_includes_compile_alone
           COMMAND ${CMAKE_COMMAND} -DPREFIX=${_prefix} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/shader-includes
                   -DGLSLANG=${PPJ_GLSLANG_VALIDATOR} $<$<BOOL:${PPJ_SPIRV_VAL}>:-DSPIRV_VAL=${PPJ_SPIRV_VAL}>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/shader_includes.cmake)
  # The shader runs on the Vulkan driver here (lavapipe without a GPU), validation layer on.
  add_test(NAME embedding.glsl_example_on_vulkan
           COMMAND ${CMAKE_COMMAND} -DEXAMPLE=glsl ${_common} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/example-glsl
                   -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(embedding.shader_includes_compile_alone embedding.glsl_example_on_vulkan PROPERTIES
    FIXTURES_REQUIRED ppj_installed ENVIRONMENT "PPJ_EXAMPLE_VALIDATION=1;XDG_RUNTIME_DIR=/tmp" TIMEOUT 600)
endif()
