cmake_minimum_required(VERSION 3.22)
# C is needed for the Cyclone DDS code that idlc generates (g++ rejects it).
project(auv_ftc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AUV_BUILD_TESTS "Build the Catch2 test suite" ON)
option(AUV_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(AUV_BUILD_DDS "Build the DDS layer and the processes of the stack" ON)
option(AUV_BUILD_FUZZ "Build the libFuzzer targets (clang only, in its own build dir: fuzz/run.sh)" OFF)
if(AUV_BUILD_FUZZ)
  include(fuzz/sanitizer_flags.cmake)  # before any target: every library is instrumented
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# Warnings are set per target through this interface library, never globally.
add_library(auv_warnings INTERFACE)
target_compile_options(auv_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

if(AUV_BUILD_DDS)
  find_package(CycloneDDS REQUIRED)  # before record/: its run recording reads the IDL's struct layouts
endif()
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(record)
add_subdirectory(report)
add_subdirectory(bridge)
add_subdirectory(live)
if(AUV_BUILD_DDS)
  add_subdirectory(idl)
  add_subdirectory(sim)  # auv-sim writes run.mcap through the IDL's description (no DDS runtime)
  add_subdirectory(common)
  foreach(dir controller plant faults monitor nav)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
endif()

if(AUV_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(AUV_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 REQUIRED)
  include(Catch)
  # Every Catch2 binary is discovered through this: one ctest per TEST_CASE, and a test whose filter
  # matches no test case fails (--warn NoTests) instead of passing with nothing run. CMake splits a
  # name at ';', so 14 test cases whose names held one had run nothing, silently.
  function(auv_catch_discover_tests target)
    catch_discover_tests(${target} EXTRA_ARGS --warn NoTests ${ARGN})
  endfunction()
  add_subdirectory(tests)
endif()
if(AUV_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()
