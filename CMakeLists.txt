cmake_minimum_required(VERSION 3.20)
# C is enabled on purpose: Debian's PCL pulls VTK, whose config needs MPI::MPI_C.
project(torsobench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TORSOBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TORSOBENCH_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(TORSOBENCH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)
if(TORSOBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TORSOBENCH_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  # Everything the fuzz targets link is instrumented for coverage and checked by ASan/UBSan.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -g -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(torsobench_warnings)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(libdeflate REQUIRED IMPORTED_TARGET libdeflate)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CGAL REQUIRED)

add_subdirectory(pipeline)
add_subdirectory(eval)
add_subdirectory(reports)
add_subdirectory(scenarios)
add_subdirectory(ground_truth)
add_subdirectory(apps)

if(TORSOBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(TORSOBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
