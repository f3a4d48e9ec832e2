# A program that uses the installed libsvg360 (tests/install_test.sh builds it against
# `cmake --install` output):  cmake -S examples/consumer -B b -DCMAKE_PREFIX_PATH=/where/installed
cmake_minimum_required(VERSION 3.25)
project(svg360_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(svg360 0.1 REQUIRED)
add_executable(turntable main.cc)
target_link_libraries(turntable PRIVATE svg360::svg360)
