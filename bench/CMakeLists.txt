# ppj_core_bench: the core benchmark, one job per file in bench/core/ (main.cpp is the run loop);
# see bench/README.md. The core's internals come through core/src/internal.hpp alone.
add_executable(
  ppj_core_bench
  core/main.cpp
  core/options.cpp
  core/json.cpp
  core/machine.cpp
  core/methods.cpp
  core/timing.cpp
  core/time_mode.cpp
  core/time_report.cpp
  core/one_time.cpp
  core/exactness_mode.cpp
  core/points_mode.cpp)
target_link_libraries(ppj_core_bench PRIVATE ppj_core_internal)
target_compile_options(ppj_core_bench PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# The one-time costs of the backend's own context (instance and device, core/src/vulkan/context.cpp)
# and its setup timers, when the core is built with Vulkan: internal.hpp's Vulkan part. Like the
# core, the benchmark does not link the Vulkan loader (the context opens it at run time); the
# headers come with ppj_core_internal.
if(PPJ_VULKAN)
  target_compile_definitions(ppj_core_bench PRIVATE PPJ_INTERNAL_VULKAN=1)
endif()

# A wheel carries the binary inside the ppj package (ppj/bin/ppj_core_bench), where `ppj bench`
# looks for it first.
if(SKBUILD)
  install(TARGETS ppj_core_bench RUNTIME DESTINATION ppj/bin)
endif()

# Smoke runs of the benchmark program under ctest (with the C++ tests): every pj-1 method must
# equal cpu-reference bit for bit, and every pj-1 prefix 4^k must be exactly stratified (exit 3
# otherwise). No timing is checked.
if(PPJ_TESTS)
  add_test(NAME bench.core_bench_agrees COMMAND ppj_core_bench --max-level 5 --runs 1 --no-one-time --no-e2e)
  add_test(NAME bench.exactness COMMAND ppj_core_bench --exactness --max-level 9 --seeds 1)
  set_tests_properties(bench.core_bench_agrees bench.exactness PROPERTIES ENVIRONMENT "XDG_RUNTIME_DIR=/tmp" TIMEOUT 300)
endif()
