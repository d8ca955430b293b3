# A program outside the ppj build that uses an installed ppj:
#   cmake --install build --prefix P            (in the ppj source tree)
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=P && cmake --build build-example
#   build-example/ppj_example --count 4 --seed 7
cmake_minimum_required(VERSION 3.20)
project(ppj_example_cpp LANGUAGES CXX)

find_package(ppj CONFIG REQUIRED)

add_executable(ppj_example main.cpp)
target_compile_features(ppj_example PRIVATE cxx_std_17)
target_link_libraries(ppj_example PRIVATE ppj::ppj)
