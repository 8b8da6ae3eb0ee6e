# rockcreep — brittle creep of rock: bonded-particle DEM (PSC) and deal.II viscoplastic-damage FEM.
cmake_minimum_required(VERSION 3.16)
project(rockcreep VERSION 0.1.0 LANGUAGES C CXX)

option(ROCKCREEP_WITH_FEM "Build the deal.II FEM engine (fem/) and what links it" ON)
option(ROCKCREEP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ROCKCREEP_OPENMP "Parallel DEM force loop with OpenMP" ON)
option(ROCKCREEP_BENCHMARKS "Build the Google Benchmark executables" ON)
option(ROCKCREEP_FUZZ "Build the case-parser fuzz target (clang only; scripts/fuzz.sh)" OFF)
option(ROCKCREEP_NATIVE "Compile the DEM engine for this machine's CPU (-march=native; ~1.6x faster)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(ROCKCREEP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROCKCREEP_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  # Every target is instrumented for coverage and checked by the sanitizers; only the fuzz target links
  # libFuzzer's main.
  string(APPEND CMAKE_CXX_FLAGS " -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined")
  string(APPEND CMAKE_EXE_LINKER_FLAGS " -fsanitize=address,undefined")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RockcreepHelpers)

# One HDF5 per process: deal.II links the OpenMPI build, so everything links that one (DESIGN.md).
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)
if(ROCKCREEP_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
if(ROCKCREEP_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

enable_testing()

add_subdirectory(dem)
if(ROCKCREEP_WITH_FEM)
  add_subdirectory(fem)
endif()
add_subdirectory(coupling)
add_subdirectory(validation)
add_subdirectory(tests)
if(ROCKCREEP_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(ROCKCREEP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
