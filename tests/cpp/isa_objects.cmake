# isa_objects.cmake - the test cpu.WideObjectsExportOnlyTheirTables (cmake -P, from tests/CMakeLists.txt).
#
# Every object compiled with an instruction set's flags (core/cpu_isa.cmake) must define no symbol
# of external linkage but its one kernel table (data, no code). A weak or global function there,
# such as an inline function of GLM or of the .glsl definitions emitted out of line, could be the
# copy the linker keeps for every caller, and a baseline caller would then run AVX-512 code on an
# AVX2 machine (SIGILL). Arguments: -DNM=<nm> -DOBJECTS=<object>|<object>|... -DEXPECTED=<count>.
if(NOT NM OR NOT DEFINED OBJECTS OR NOT DEFINED EXPECTED)
  message(FATAL_ERROR "usage: cmake -DNM=nm -DOBJECTS=a.o|b.o -DEXPECTED=N -P isa_objects.cmake")
endif()
string(REPLACE "|" ";" _objects "${OBJECTS}")
list(LENGTH _objects _count)
if(NOT _count EQUAL EXPECTED)
  message(FATAL_ERROR "expected ${EXPECTED} per-instruction-set objects, got ${_count}: ${OBJECTS}")
endif()
set(_bad "")
foreach(_object ${_objects})
  execute_process(COMMAND ${NM} -g --defined-only ${_object} OUTPUT_VARIABLE _out RESULT_VARIABLE _rc
                  ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${_object}: ${_err}")
  endif()
  string(REPLACE "\n" ";" _lines "${_out}")
  set(_tables 0)
  foreach(_line ${_lines})
    if(_line STREQUAL "")
      continue()
    endif()
    # "<address> <type> <name>": a table is initialised data (D or R) named kPj1* or kPmj02*; the
    # personality pointer of exception tables is data as well.
    if(_line MATCHES "^[0-9a-fA-F]+ ([DR]) (.*)$" AND CMAKE_MATCH_2 MATCHES "k(Pj1|Pmj02)[A-Za-z0-9]+")
      math(EXPR _tables "${_tables} + 1")
    elseif(_line MATCHES "^[0-9a-fA-F]+ V DW\\.ref\\.__gxx_personality_v0$")
    else()
      string(APPEND _bad "  ${_object}: ${_line}\n")
    endif()
  endforeach()
  if(NOT _tables EQUAL 1)
    string(APPEND _bad "  ${_object}: ${_tables} kernel tables, expected exactly 1\n")
  endif()
endforeach()
if(NOT _bad STREQUAL "")
  message(FATAL_ERROR "per-instruction-set objects define symbols of external linkage besides their table "
                      "(make them internal: anonymous namespace, or call a baseline function):\n${_bad}")
endif()
message(STATUS "${_count} per-instruction-set objects, each exporting only its kernel table")
