find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(ppj_core_tests
  cpp/test_sequence.cpp
  cpp/test_backends.cpp
  cpp/test_arguments.cpp
  cpp/test_cpu.cpp
  cpp/test_cpu_isa.cpp
  cpp/test_memory.cpp
)
target_link_libraries(ppj_core_tests PRIVATE ppj_core_internal GTest::gtest GTest::gtest_main)
target_compile_options(ppj_core_tests PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(ppj_core_tests PRIVATE PPJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The Vulkan tests run on the real driver with the Khronos validation layer on: the backend
# turns every validation message into a test failure (see core/src/vulkan).
gtest_discover_tests(ppj_core_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp"
  TIMEOUT 900)

# The per-instruction-set objects of backend "cpu" export only their tables (no wide code can be
# the copy the linker keeps for a baseline caller).
if(TARGET ppj_cpu_isa)
  add_test(NAME cpu.WideObjectsExportOnlyTheirTables
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<JOIN:$<TARGET_OBJECTS:ppj_cpu_isa>,|>"
                   -DEXPECTED=5 -P ${CMAKE_CURRENT_SOURCE_DIR}/cpp/isa_objects.cmake)
endif()
# The cpu backend on emulated processors (qemu-user): an x86-64 without AVX (Westmere: the scalar
# tables) and one with AVX2 but no AVX-512 (Haswell: the avx2 tables). Any wider instruction that
# the library reaches there stops the process (SIGILL), so these prove that baseline code and the
# narrower tables never run code of a wider instruction set, on any host (the AVX-512 hosts too).
# CpuKernels.* (every path and dtype) and the self-check of every table the emulated processor has.
find_program(PPJ_QEMU_X86_64 qemu-x86_64)
if(PPJ_QEMU_X86_64 AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  foreach(_cpu Westmere Haswell)
    add_test(NAME cpu.EmulatedProcessorRunsNoWiderCode.${_cpu}
             COMMAND ${PPJ_QEMU_X86_64} -cpu ${_cpu} $<TARGET_FILE:ppj_core_tests>
                     --gtest_filter=CpuKernels.*:CpuIsa.EveryTable*)
    set_tests_properties(cpu.EmulatedProcessorRunsNoWiderCode.${_cpu} PROPERTIES
      ENVIRONMENT "XDG_RUNTIME_DIR=/tmp" TIMEOUT 600)
  endforeach()
endif()

# The first-use self-check in a process of its own: the avx2 table corrupted by the test hook, the
# process falls back to scalar and says so (test_cpu_isa.cpp).
add_test(NAME cpu.SelfCheckFallback COMMAND ppj_core_tests --gtest_filter=CpuIsaCorrupted.*)
set_tests_properties(cpu.SelfCheckFallback PROPERTIES
  ENVIRONMENT "PPJ_CPU_ISA=avx2;PPJ_CPU_SELF_CHECK_CORRUPT=avx2;XDG_RUNTIME_DIR=/tmp" TIMEOUT 120)

# The pmj02-1 definition and the padded dimensions (no backend yet): their own executable, its
# tests named "pmj02." first (ctest -R pmj02).
add_executable(ppj_pmj02_tests cpp/test_pmj02.cpp)
target_link_libraries(ppj_pmj02_tests PRIVATE ppj_core_internal GTest::gtest GTest::gtest_main)
target_compile_options(ppj_pmj02_tests PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wno-sign-conversion)
target_compile_definitions(ppj_pmj02_tests PRIVATE PPJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ppj_pmj02_tests TEST_PREFIX "pmj02." DISCOVERY_TIMEOUT 60 TIMEOUT 600)
if(PPJ_VULKAN)
  # The shader includes compile on their own, as a shader that includes them would use them.
  add_test(NAME pmj02.Shader.IncludesCompileOnTheirOwn
           COMMAND ${PPJ_GLSLANG_VALIDATOR} --quiet -V --target-env vulkan1.1 -I${PROJECT_SOURCE_DIR}/core/shaders
                   -o ${CMAKE_CURRENT_BINARY_DIR}/pmj02_standalone.spv ${CMAKE_CURRENT_SOURCE_DIR}/shaders/pmj02_standalone.comp)
endif()

# pmj02-1 and padded dimensions on every backend: their own executable, its tests named "pairs."
# first (ctest -R pairs), the Vulkan cases on the real driver with the validation layer on.
add_executable(ppj_pairs_tests cpp/test_pairs.cpp cpp/test_pairs_backends.cpp cpp/test_pairs_cpu.cpp)
if(PPJ_VULKAN)
  target_sources(ppj_pairs_tests PRIVATE cpp/test_pairs_vulkan.cpp)
endif()
target_link_libraries(ppj_pairs_tests PRIVATE ppj_core_internal GTest::gtest GTest::gtest_main)
target_compile_options(ppj_pairs_tests PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(ppj_pairs_tests PRIVATE PPJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ppj_pairs_tests TEST_PREFIX "pairs."
  DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp"
  TIMEOUT 900)

# sobol-1: the definition, its nets and t-values (cpu-reference), and every backend bit-identical to
# it: its own executable, tests named "sobol." first (ctest -R sobol), Vulkan with validation on.
add_executable(ppj_sobol_tests cpp/test_sobol.cpp cpp/test_sobol_backends.cpp)
target_link_libraries(ppj_sobol_tests PRIVATE ppj_core_internal GTest::gtest GTest::gtest_main)
target_compile_options(ppj_sobol_tests PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(ppj_sobol_tests PRIVATE PPJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ppj_sobol_tests TEST_PREFIX "sobol."
  DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp"
  TIMEOUT 900)

# Frames (ppj/frame.hpp) on every backend: their own executable, tests named "frames." first
# (ctest -R frames), the Vulkan cases on the real driver with the validation layer on.
add_executable(ppj_frame_tests cpp/test_frames.cpp)
target_link_libraries(ppj_frame_tests PRIVATE ppj_core_internal GTest::gtest GTest::gtest_main)
target_compile_options(ppj_frame_tests PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(ppj_frame_tests PRIVATE PPJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ppj_frame_tests TEST_PREFIX "frames."
  DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp"
  TIMEOUT 900)

# The header-only per-sample API (ppj/sample.hpp) through the public target only, with the
# warnings a strict user would have: its own executable, tests named "sample." first.
add_executable(ppj_sample_tests cpp/test_sample.cpp)
target_link_libraries(ppj_sample_tests PRIVATE ppj::ppj GTest::gtest GTest::gtest_main)
target_compile_options(ppj_sample_tests PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion)
target_compile_definitions(ppj_sample_tests PRIVATE PPJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ppj_sample_tests TEST_PREFIX "sample." DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp" TIMEOUT 600)

if(PPJ_VULKAN)
  # test_vulkan_plan.cpp: the plan arithmetic, no driver needed.
  target_sources(ppj_core_tests PRIVATE cpp/test_vulkan.cpp cpp/test_vulkan_plan.cpp)
  # test_vulkan.cpp also calls the Vulkan API itself (the device list it compares with): it links
  # the loader, which the core does not (the core opens it at run time, core/src/vulkan/loader.hpp).
  find_package(Vulkan REQUIRED)
  target_link_libraries(ppj_core_tests PRIVATE Vulkan::Vulkan)
  # The Vulkan backend in broken environments: its own executable (test_vulkan.cpp built with
  # PPJ_TEST_ENVIRONMENTS), one ctest entry per environment: no driver, no validation layer.
  add_executable(ppj_vulkan_environment_tests cpp/test_vulkan.cpp)
  target_compile_definitions(ppj_vulkan_environment_tests PRIVATE PPJ_TEST_ENVIRONMENTS=1
                             PPJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(ppj_vulkan_environment_tests PRIVATE ppj_core_internal Vulkan::Vulkan GTest::gtest
                        GTest::gtest_main)
  target_compile_options(ppj_vulkan_environment_tests PRIVATE -Wall -Wextra -Wpedantic)
  add_test(NAME VulkanNoDriver.IsUnavailableWithAClearMessage
           COMMAND ppj_vulkan_environment_tests --gtest_filter=VulkanNoDriver.*)
  set_tests_properties(VulkanNoDriver.IsUnavailableWithAClearMessage PROPERTIES
    ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent;PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp" TIMEOUT 120)
  # No loader (the library named is not there), and a library that is no loader.
  add_test(NAME VulkanNoLoader.IsUnavailableAndNamesTheLibrary
           COMMAND ppj_vulkan_environment_tests --gtest_filter=VulkanNoLoader.*)
  set_tests_properties(VulkanNoLoader.IsUnavailableAndNamesTheLibrary PROPERTIES
    ENVIRONMENT "PPJ_VULKAN_LOADER=libppj-absent-loader.so.1;XDG_RUNTIME_DIR=/tmp" TIMEOUT 120)
  add_test(NAME VulkanNotALoader.IsUnavailableWithAClearMessage
           COMMAND ppj_vulkan_environment_tests --gtest_filter=VulkanNotALoader.*)
  set_tests_properties(VulkanNotALoader.IsUnavailableWithAClearMessage PROPERTIES
    ENVIRONMENT "PPJ_VULKAN_LOADER=libm.so.6;XDG_RUNTIME_DIR=/tmp" TIMEOUT 120)
  add_test(NAME VulkanMissingLayer.ValidationAskedForButMissingIsUnavailable
           COMMAND ppj_vulkan_environment_tests --gtest_filter=VulkanMissingLayer.*)
  set_tests_properties(VulkanMissingLayer.ValidationAskedForButMissingIsUnavailable PROPERTIES
    ENVIRONMENT "VK_LAYER_PATH=/nonexistent;PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp" TIMEOUT 120)
endif()

if(PPJ_VULKAN)
  # The level kernel exactly as the seed paper steps it, one dispatch per level (the default
  # pairs levels): every Vulkan case of the suites again, same expectations.
  add_test(NAME VulkanOneLevelPerDispatch.AllVulkanCases
           COMMAND ppj_core_tests --gtest_filter=*vulkan*:Vulkan.*)
  set_tests_properties(VulkanOneLevelPerDispatch.AllVulkanCases PROPERTIES
    ENVIRONMENT "PPJ_VULKAN_LEVELS_PER_DISPATCH=1;PPJ_VULKAN_VALIDATION=1;XDG_RUNTIME_DIR=/tmp" TIMEOUT 900)
endif()

# ppj as an installed package: examples/cpp and examples/glsl built against a real install.
add_subdirectory(embedding)
