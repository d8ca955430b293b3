# cases.cmake - the windows every example run is compared on, "algorithm|seed|offset|count|pair":
# the start and the end of the index space, every algorithm, pair 0 and padded pairs up to 63 (for
# sobol-1 odd pairs too: Sobol' dimensions 2 and 3 of a domain).
set(PPJ_EMBEDDING_CASES
  "pj-1|0|0|1024|0"
  "pj-1|0xffffffffffffffff|4294966272|1024|0"
  "pmj02-1|7|0|1024|0"
  "pmj02-1|0xffffffffffffffff|4294966272|1024|0"
  "pj-1|12345|100000|256|1"
  "pj-1|12345|0|256|63"
  "pmj02-1|3|65536|256|5"
  "pmj02-1|3|0|256|63"
  "sobol-1|7|0|1024|1"
  "sobol-1|0xffffffffffffffff|4294966272|1024|1"
  "sobol-1|3|65536|256|4"
  "sobol-1|3|0|256|63")

# ppj_embedding_compare(NAME OUTPUT EXPECTED): fails naming the first line that differs.
function(ppj_embedding_compare name output expected)
  if(output STREQUAL expected)
    return()
  endif()
  string(REPLACE "\n" ";" _a "${output}")
  string(REPLACE "\n" ";" _b "${expected}")
  list(LENGTH _a _na)
  list(LENGTH _b _nb)
  set(_line 0)
  while(_line LESS _na AND _line LESS _nb)
    list(GET _a ${_line} _la)
    list(GET _b ${_line} _lb)
    if(NOT _la STREQUAL _lb)
      message(FATAL_ERROR "${name}: line ${_line} is '${_la}', expected '${_lb}'")
    endif()
    math(EXPR _line "${_line} + 1")
  endwhile()
  message(FATAL_ERROR "${name}: ${_na} lines, expected ${_nb}")
endfunction()

# ppj_embedding_run(OUT_VAR COMMAND...): runs it, fails on a nonzero status, returns stdout.
function(ppj_embedding_run out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    string(REPLACE ";" " " _cmd "${ARGN}")
    message(FATAL_ERROR "${_cmd}: exit ${_rc}\n${_err}")
  endif()
  set(${out_var} "${_out}" PARENT_SCOPE)
endfunction()

# ppj_embedding_check_cases(NAME PROGRAM EXPECTED_PROGRAM [ARG...]): every case, program (with
# the extra ARGs) == expected.
function(ppj_embedding_check_cases name program expected_program)
  foreach(_case IN LISTS PPJ_EMBEDDING_CASES)
    string(REPLACE "|" ";" _f "${_case}")
    list(GET _f 0 _algorithm)
    list(GET _f 1 _seed)
    list(GET _f 2 _offset)
    list(GET _f 3 _count)
    list(GET _f 4 _pair)
    set(_args --algorithm ${_algorithm} --seed ${_seed} --offset ${_offset} --count ${_count} --pair ${_pair})
    ppj_embedding_run(_got ${program} ${_args} ${ARGN})
    ppj_embedding_run(_want ${expected_program} ${_args})
    ppj_embedding_compare("${name} ${_case}" "${_got}" "${_want}")
  endforeach()
  list(LENGTH PPJ_EMBEDDING_CASES _n)
  message(STATUS "${name}: ${_n} windows equal to the expected samples")
endfunction()
