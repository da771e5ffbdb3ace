cmake_minimum_required(VERSION 3.22)
project(balloon_catch VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Release unless told otherwise: an unset build type means no optimisation at all. Single-config
# generators only; an explicit -DCMAKE_BUILD_TYPE (or the CMAKE_BUILD_TYPE environment variable) wins.
get_property(bc_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(NOT bc_multi_config AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Debug, Release, RelWithDebInfo, MinSizeRel)" FORCE)
endif()

# Static libraries by default; -DBUILD_SHARED_LIBS=ON builds every library shared. Position-
# independent code either way, so that a shared object of someone else's (a Python module, a ROS
# plugin) can link the static libraries too.
option(BUILD_SHARED_LIBS "Build the libraries shared instead of static" OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(BC_WERROR "Treat warnings as errors" OFF)
option(BC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BC_BUILD_TESTS "Build the tests" ON)
option(BC_BUILD_APP "Build the balloon command (needs OpenCV, CLI11)" ON)
option(BC_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(BC_BUILD_PYTHON "Build the Python package's extension modules (python/; needs python3-dev, pybind11)" OFF)
option(BC_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang; the fuzz preset)" OFF)
# Unity batches for the libraries and the command (the release preset): a fresh build of the command
# takes half the compile time, with the same bits (docs/benchmarks.md). Not for the tests, the
# benchmarks or the Python modules, whose files share helper names.
option(BC_UNITY_BUILD "Compile the libraries and the command in unity batches" OFF)

# One interface target carries the flags every project target is built with.
add_library(bc_flags INTERFACE)
target_compile_options(bc_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  # Reproducible floating point: no fused multiply-adds chosen differently by the compiler.
  -ffp-contract=off)
if(BC_WERROR)
  target_compile_options(bc_flags INTERFACE -Werror)
endif()
if(BC_SANITIZE)
  target_compile_options(bc_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(bc_flags INTERFACE -fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(box2d CONFIG REQUIRED)
find_package(yaml-cpp CONFIG REQUIRED)
if(NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp ALIAS yaml-cpp)
endif()

# Headers are included by their path from the repository root: "planning/model/wind_field.hpp", but
# each library's include root holds its own folder only, so that the compiler enforces the layers'
# dependency direction (planning/cmake/bc_include_root.cmake).
set(BC_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
include(planning/cmake/bc_include_root.cmake)

set(CMAKE_UNITY_BUILD ${BC_UNITY_BUILD})
add_subdirectory(planning)
add_subdirectory(engine)
# app/ holds bc_sim (the episode loop, no OpenCV) and, with BC_BUILD_APP, the renderer and command.
add_subdirectory(app)
set(CMAKE_UNITY_BUILD OFF)
if(BC_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(BC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(BC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
