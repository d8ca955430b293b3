# The vector kernels of backend "cpu": one translation unit per instruction set, each compiled
# with that set's flags and nothing else of the library, so that the library stays baseline and
# runs on any processor of its architecture (the tables are chosen at run time by cpuid). GCC and
# clang take the same flags. The files export only their tables (src/cpu/isa_tables.hpp); the test
# cpu.WideObjectsExportOnlyTheirTables reads their objects to prove it.
#
# In a Debug build the files are still optimised (-O2): unoptimised, the compiler emits every
# inline function they call (GLM's, the .glsl definitions) as a weak copy built with the wide
# flags, and the linker may keep that copy for baseline callers.
set(PPJ_CPU_ISA_SOURCES)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(_ppj_isa_files
    "src/cpu/pj1_avx2.cpp|-mavx2"
    "src/cpu/pj1_avx512.cpp|-mavx512f"
    "src/cpu/pmj02_avx2.cpp|-mavx2"
    "src/cpu/pmj02_avx512.cpp|-mavx512f,-mavx512bw"
    "src/cpu/pmj02_avx512_gfni.cpp|-mavx512f,-mavx512bw,-mgfni")
  foreach(_entry ${_ppj_isa_files})
    string(REPLACE "|" ";" _parts "${_entry}")
    list(GET _parts 0 _file)
    list(GET _parts 1 _flags)
    string(REPLACE "," ";" _flags "${_flags}")
    list(APPEND PPJ_CPU_ISA_SOURCES ${_file})
    set_source_files_properties(${_file} PROPERTIES COMPILE_OPTIONS "${_flags};$<$<CONFIG:Debug>:-O2>")
  endforeach()
  add_library(ppj_cpu_isa OBJECT ${PPJ_CPU_ISA_SOURCES})
  target_include_directories(ppj_cpu_isa PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/shaders
                             ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(ppj_cpu_isa PRIVATE glm::glm)
  target_compile_options(ppj_cpu_isa PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  target_compile_definitions(ppj_cpu_isa PRIVATE PPJ_X86_KERNELS=1)
  target_sources(ppj_core PRIVATE $<TARGET_OBJECTS:ppj_cpu_isa>)
  target_compile_definitions(ppj_core PRIVATE PPJ_X86_KERNELS=1)
endif()
