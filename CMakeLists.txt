cmake_minimum_required(VERSION 3.25)
project(sparring VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SPARRING_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPARRING_TESTS "Build the Catch2 test suite" ON)
option(SPARRING_PYTHON "Build the Python module sparring._sparring (needs pybind11 and the Python headers)" ON)
if(SPARRING_PYTHON AND SPARRING_SANITIZE)
  # A sanitized extension needs the sanitizer runtime preloaded into Python: not worth it.
  message(STATUS "sparring: no Python module in the sanitizer build")
  set(SPARRING_PYTHON OFF)
endif()
if(SPARRING_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
  if(NOT pybind11_FOUND OR NOT Python3_Development.Module_FOUND)
    message(WARNING "sparring: pybind11 or the Python headers are missing (apt-get install pybind11-dev python3-dev): no Python module")
    set(SPARRING_PYTHON OFF)
  endif()
endif()
option(SPARRING_MPI "Data-parallel training across processes with MPI (needs libopenmpi-dev); without it the lab runs as one process" ON)
if(SPARRING_MPI AND SPARRING_SANITIZE)
  # Open MPI's own allocations would fail LeakSanitizer at every exit; the trainer's
  # sharing is sanitized through the in-process ranks of data_parallel_test.cpp.
  message(STATUS "sparring: no MPI in the sanitizer build")
  set(SPARRING_MPI OFF)
endif()
if(SPARRING_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only, called from C++
  find_package(MPI COMPONENTS CXX QUIET)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "sparring: no MPI found (apt-get install libopenmpi-dev openmpi-bin): the lab trains in one process")
    set(SPARRING_MPI OFF)
  endif()
endif()

# Determinism: no fused multiply-add contraction, so one build computes the same bits
# at every optimisation level and in the sanitizer configuration.
add_compile_options(-Wall -Wextra -ffp-contract=off)
if(SPARRING_SANITIZE)
  # -O1 -g1 (line tables, all a sanitizer report needs) halve this build's compile time
  # against -O2 -g (a test file: 71 s against 136 s); the bits stay the same (no FMA).
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzzing (clang only): every library gets coverage instrumentation for libFuzzer.
option(SPARRING_FUZZ "Build the packet decoder's libFuzzer target (needs clang)" OFF)
if(SPARRING_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPARRING_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()

# Precompiled headers: Eigen, nlohmann/json, CLI11 and Catch2 are header-only, and
# parsing them again in every file was most of the build's time (a 180-line file took
# 14 s before its first line of code). Each target parses them once.
option(SPARRING_PCH "Precompile the standard and third-party headers" ON)
set(SPARRING_PCH_COMMON
    <algorithm> <chrono> <cmath> <filesystem> <fstream> <functional> <map> <memory>
    <mutex> <random> <sstream> <string> <thread> <vector> <Eigen/Core> <Eigen/Geometry>)
# sparring_precompile(target [header...]): the common set plus what this target uses.
function(sparring_precompile target)
  if(SPARRING_PCH)
    target_precompile_headers(${target} PRIVATE ${SPARRING_PCH_COMMON} ${ARGN})
  endif()
endfunction()

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Random's ziggurat normal distribution
find_package(Threads REQUIRED)

# Every binary in build/bin (the client, the server, the bot, the lab, the bench).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_subdirectory(engine)
add_subdirectory(controllers)
add_subdirectory(net)
add_subdirectory(cli)
add_subdirectory(game)
add_subdirectory(lab)
add_subdirectory(bench)

if(SPARRING_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SPARRING_PYTHON)
  add_subdirectory(python)
endif()
