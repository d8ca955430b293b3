# run_example.cmake - builds an example (examples/cpp or examples/glsl) as a separate CMake
# project against the installed PREFIX (find_package(ppj), nothing of the source tree), runs it
# on every window of cases.cmake and compares its lines with ppj_embedding_expected's.
#   cmake -DEXAMPLE=cpp|glsl -DSOURCE_DIR=... -DPREFIX=... -DLIBDIR=lib -DWORK=... -DEXPECTED=...
#         -DVERSION=X.Y.Z -DGENERATOR=... -DCXX=... -P run_example.cmake
foreach(_var EXAMPLE SOURCE_DIR PREFIX LIBDIR WORK EXPECTED VERSION GENERATOR CXX)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "run_example.cmake needs -D${_var}=...")
  endif()
endforeach()
include(${CMAKE_CURRENT_LIST_DIR}/cases.cmake)

file(REMOVE_RECURSE ${WORK})
ppj_embedding_run(_configure ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/${EXAMPLE} -B ${WORK} -G ${GENERATOR}
                  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${PREFIX}
                  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
ppj_embedding_run(_build ${CMAKE_COMMAND} --build ${WORK})
# The package found is the installed one.
file(STRINGS ${WORK}/CMakeCache.txt _dir REGEX "^ppj_DIR:")
if(NOT _dir STREQUAL "ppj_DIR:PATH=${PREFIX}/${LIBDIR}/cmake/ppj")
  message(FATAL_ERROR "examples/${EXAMPLE} found ppj at '${_dir}', not in ${PREFIX}")
endif()

if(EXAMPLE STREQUAL "cpp")
  set(_program ${WORK}/ppj_example)
  ppj_embedding_run(_version ${_program} --version)
  if(NOT _version STREQUAL "${VERSION}\n")
    message(FATAL_ERROR "ppj_example --version printed '${_version}', the package is ${VERSION}")
  endif()
  # The library's backends through the installed libppj.a.
  ppj_embedding_check_cases("examples/cpp --library" ${_program} ${EXPECTED} --library)
else()
  set(_program ${WORK}/ppj_glsl_example)
  foreach(_spv ppj_samples.comp.spv ppj_jitter.frag.spv)
    if(NOT EXISTS ${WORK}/${_spv})
      message(FATAL_ERROR "examples/glsl did not compile ${_spv}")
    endif()
  endforeach()
endif()
ppj_embedding_check_cases("examples/${EXAMPLE}" ${_program} ${EXPECTED})
