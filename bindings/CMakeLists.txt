# The Python extension module ppj._core (pybind11), built by scikit-build-core through the
# top-level CMakeLists.txt and installed into the package `ppj`.
find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core MODULE src/module.cpp src/frames.cpp)
# ppj_core_internal: the core and its internal headers (memory.hpp: the allocation rule the
# benchmark shares).
target_link_libraries(_core PRIVATE ppj_core_internal)
target_compile_options(_core PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

install(TARGETS _core LIBRARY DESTINATION ppj)
