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

# Determinism: no fused multiply-add contraction, so one build computes the same bits
# at every optimisation level and in the sanitizer configuration.
add_compile_options(-Wall -Wextra -ffp-contract=off)
if(SPARRING_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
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

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Random's ziggurat normal distribution
find_package(Threads REQUIRED)

add_subdirectory(engine)
add_subdirectory(controllers)
add_subdirectory(net)
add_subdirectory(game)

if(SPARRING_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
