# install.cmake - `cmake --install BUILD_DIR --prefix PREFIX` into an empty PREFIX, then checks that
# the package is whole and self-contained: every file in place, no path of the source or build
# tree in what was installed (a package that points back into the tree works only here).
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DPREFIX=... -DLIBDIR=lib -P install.cmake
foreach(_var BUILD_DIR SOURCE_DIR PREFIX LIBDIR)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "install.cmake needs -D${_var}=...")
  endif()
endforeach()

file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${_rc}):\n${_out}")
endif()

set(_expected
  include/ppj/ppj.hpp include/ppj/sample.hpp include/ppj/glsl.hpp include/ppj/frame.hpp
  include/ppj/pj1.glsl include/ppj/owen.glsl include/ppj/pmj02.glsl include/ppj/padding.glsl include/ppj/sobol.glsl
  include/ppj/frame.glsl
  include/ppj/float.glsl
  ${LIBDIR}/libppj.a ${LIBDIR}/cmake/ppj/ppjConfig.cmake ${LIBDIR}/cmake/ppj/ppjConfigVersion.cmake
  ${LIBDIR}/cmake/ppj/ppjTargets.cmake ${LIBDIR}/pkgconfig/ppj.pc)
foreach(_file IN LISTS _expected)
  if(NOT EXISTS ${PREFIX}/${_file})
    message(FATAL_ERROR "not installed: ${_file}")
  endif()
endforeach()

file(GLOB_RECURSE _text ${PREFIX}/include/* ${PREFIX}/${LIBDIR}/cmake/* ${PREFIX}/${LIBDIR}/pkgconfig/*)
foreach(_file IN LISTS _text)
  file(READ ${_file} _content)
  foreach(_tree ${SOURCE_DIR} ${BUILD_DIR})
    string(FIND "${_content}" "${_tree}" _at)
    if(NOT _at EQUAL -1)
      message(FATAL_ERROR "${_file} names the tree it was built in (${_tree})")
    endif()
  endforeach()
endforeach()
# The installed shader definitions are the sources themselves.
foreach(_name pj1 owen pmj02 padding sobol frame float)
  file(SHA256 ${SOURCE_DIR}/core/shaders/${_name}.glsl _a)
  file(SHA256 ${PREFIX}/include/ppj/${_name}.glsl _b)
  if(NOT _a STREQUAL _b)
    message(FATAL_ERROR "include/ppj/${_name}.glsl differs from core/shaders/${_name}.glsl")
  endif()
endforeach()
list(LENGTH _text _n)
message(STATUS "installed into ${PREFIX}: ${_n} headers and package files, none naming the build or source tree")
