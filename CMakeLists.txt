cmake_minimum_required(VERSION 3.22)
project(exohil VERSION 0.1.0 LANGUAGES CXX)

# exohil: hardware-in-the-loop simulator for lower-limb exoskeleton push recovery.
# One target per library and app; ctest runs every test. See ../shared/DESIGN.md.

option(EXO_BUILD_TESTS "Build unit tests" ON)
option(EXO_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(EXO_WERROR "Treat compiler warnings as errors" OFF)
option(EXO_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang; the preset fuzz)" OFF)
set(EXO_SANITIZER "" CACHE STRING "Sanitizers to build with: '', address,undefined (presets debug, asan), thread (tsan)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(EXO_CCACHE ccache)
if(EXO_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${EXO_CCACHE})
endif()

# Project-wide warning flags, applied through an interface target so that
# third-party code is not affected.
add_library(exo_warnings INTERFACE)
target_compile_options(exo_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                              -Wno-sign-conversion)
if(EXO_WERROR)
  target_compile_options(exo_warnings INTERFACE -Werror)
endif()
if(EXO_SANITIZER)
  target_compile_options(exo_warnings INTERFACE -fsanitize=${EXO_SANITIZER} -fno-omit-frame-pointer)
  target_link_options(exo_warnings INTERFACE -fsanitize=${EXO_SANITIZER})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# Where the shipped models and configuration live, so tools find their defaults
# when run from the build tree.
set(EXO_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")
# Where every program and benchmark is built: build/<preset>/bin
set(EXO_BIN_DIR "${CMAKE_BINARY_DIR}/bin")

# what the programs answer to --version: the project's version and the commit, written at every
# build (only when they change)
set(EXO_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version/exo_version.cpp)
add_custom_target(exo_version_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${EXO_VERSION_CPP} -P ${CMAKE_SOURCE_DIR}/cmake/exo_version.cmake
  BYPRODUCTS ${EXO_VERSION_CPP}
  COMMENT "exohil version ${PROJECT_VERSION} and commit"
  VERBATIM)
add_library(exo_version STATIC ${EXO_VERSION_CPP})
target_include_directories(exo_version PUBLIC ${CMAKE_SOURCE_DIR}/apps)
add_dependencies(exo_version exo_version_info)

if(EXO_BUILD_TESTS OR EXO_FUZZ)
  enable_testing()  # the fuzzers run as ctest tests too
endif()
if(EXO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(common)
add_subdirectory(controller)
add_subdirectory(sim)
add_subdirectory(dds)
add_subdirectory(hil)
add_subdirectory(monitor)
add_subdirectory(apps)
if(EXO_FUZZ)
  add_subdirectory(fuzz)
endif()

# No library includes a layer above it (../shared/DESIGN.md): checked at every build, and the
# check itself by a test with a planted violation
add_custom_target(exo_layers ALL
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "checking the layers' includes"
  VERBATIM)
if(EXO_BUILD_TESTS)
  add_test(NAME exo_layers_check COMMAND ${CMAKE_SOURCE_DIR}/tests/layers_test.sh
                                         ${CMAKE_SOURCE_DIR} ${CMAKE_COMMAND})
endif()

if(EXO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
