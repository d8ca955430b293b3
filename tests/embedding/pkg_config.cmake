# pkg_config.cmake - examples/cpp/main.cpp compiled by hand with `pkg-config --cflags --libs ppj`
# from the installed PREFIX (no CMake on the user's side), run on the windows of cases.cmake;
# and ppj/sample.hpp alone with `pkg-config --cflags ppj` and no library at all (header-only).
#   cmake -DSOURCE_DIR=... -DPREFIX=... -DLIBDIR=lib -DWORK=... -DEXPECTED=... -DVERSION=X.Y.Z
#         -DCXX=... -DPKG_CONFIG=... -P pkg_config.cmake
foreach(_var SOURCE_DIR PREFIX LIBDIR WORK EXPECTED VERSION CXX PKG_CONFIG)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "pkg_config.cmake needs -D${_var}=...")
  endif()
endforeach()
include(${CMAKE_CURRENT_LIST_DIR}/cases.cmake)

set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
ppj_embedding_run(_version ${PKG_CONFIG} --modversion ppj)
if(NOT _version STREQUAL "${VERSION}\n")
  message(FATAL_ERROR "pkg-config --modversion ppj: '${_version}', the package is ${VERSION}")
endif()
ppj_embedding_run(_flags ${PKG_CONFIG} --cflags --libs ppj)
string(STRIP "${_flags}" _flags)
separate_arguments(_flags UNIX_COMMAND "${_flags}")
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
ppj_embedding_run(_compile ${CXX} -std=c++17 -O2 ${SOURCE_DIR}/examples/cpp/main.cpp ${_flags} -o ${WORK}/ppj_example)
ppj_embedding_check_cases("pkg-config build of examples/cpp" ${WORK}/ppj_example ${EXPECTED})

# Header-only: the compile flags, no -lppj, no Vulkan, no threads.
ppj_embedding_run(_cflags ${PKG_CONFIG} --cflags ppj)
string(STRIP "${_cflags}" _cflags)
separate_arguments(_cflags UNIX_COMMAND "${_cflags}")
file(WRITE ${WORK}/header_only.cpp [=[
#include <cinttypes>
#include <cstdio>
#include <ppj/sample.hpp>
int main() {
    const ppj::pmj02::Sequence pmj02(7, 5);
    for (std::uint32_t i = 65536; i < 65536 + 256; ++i) {
        const ppj::Sample s = pmj02(i);
        const std::array<float, 2> f = ppj::to_float32(s);
        std::printf("%" PRIu32 " %" PRIu32 " %" PRIu32 " %.9g %.9g\n", i, s[0], s[1], double(f[0]), double(f[1]));
    }
}
]=])
ppj_embedding_run(_compile ${CXX} -std=c++17 -O2 ${WORK}/header_only.cpp ${_cflags} -o ${WORK}/header_only)
ppj_embedding_run(_got ${WORK}/header_only)
ppj_embedding_run(_want ${EXPECTED} --algorithm pmj02-1 --seed 7 --offset 65536 --count 256 --pair 5)
ppj_embedding_compare("header-only program" "${_got}" "${_want}")
message(STATUS "header-only program (no library linked): equal to the expected samples")
