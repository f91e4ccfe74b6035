# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.16)
project(poselod VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(POSELOD_WERROR "Treat warnings as errors" OFF)
option(POSELOD_SERIAL "Run offline-layer jobs without TBB tasks (debugging)" OFF)
option(POSELOD_AVX2_DISPATCH "Also build the dsd cost's per-pose loops for AVX2, used when the CPU has it" ON)
option(POSELOD_BUILD_TESTS "Build the Catch2 test suite" ON)
option(POSELOD_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(POSELOD_ASSERTS "Keep POSELOD_ASSERT checks in optimized builds" OFF)
set(POSELOD_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(TBB REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(zstd REQUIRED)  # the .plod stream's chunk codec (runtime/docs/plod_format.md)
# meshoptimizer: EXT_meshopt_compression's codecs for `bake --compress`, and the baseline in bench/.
find_package(meshoptimizer REQUIRED)
# The command-line parser of `poselod` (header-only; Debian: libcli11-dev, in scripts/install-deps).
find_package(CLI11 2.1 CONFIG QUIET)
if(NOT CLI11_FOUND)
  message(FATAL_ERROR "CLI11 (2.1 or newer) was not found: install it (Debian: apt-get install libcli11-dev, or "
                      "scripts/install-deps), or point CLI11_DIR at its CMake package folder")
endif()

# GLM for small-vector and quaternion math (rigs, camera, pose frames); the hot per-vertex loops
# are SoA kernels of our own. Value-initialized by default, so a GLM vector behaves as a struct
# of zeros and a quaternion as the identity.
add_library(poselod_glm INTERFACE)
target_link_libraries(poselod_glm INTERFACE glm::glm)
target_compile_definitions(poselod_glm INTERFACE GLM_FORCE_CTOR_INIT)

# Warnings for project code only; third-party headers are included as system headers.
add_library(poselod_warnings INTERFACE)
target_compile_options(poselod_warnings INTERFACE -Wall -Wextra -Wshadow)
if(POSELOD_WERROR)
  target_compile_options(poselod_warnings INTERFACE -Werror)
endif()
if(POSELOD_ASSERTS)
  add_compile_definitions(POSELOD_ENABLE_ASSERTS=1)
endif()
if(POSELOD_SANITIZE)
  # Every report is fatal, so a sanitizer finding fails the test that triggered it.
  add_compile_options(-fsanitize=${POSELOD_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${POSELOD_SANITIZE})
endif()

message(STATUS "poselod ${PROJECT_VERSION}: build type ${CMAKE_BUILD_TYPE}, serial=${POSELOD_SERIAL}, avx2 dispatch=${POSELOD_AVX2_DISPATCH}, "
               "werror=${POSELOD_WERROR}, asserts=${POSELOD_ASSERTS}, sanitize='${POSELOD_SANITIZE}', tests=${POSELOD_BUILD_TESTS}, "
               "bench=${POSELOD_BUILD_BENCH}")

include(GNUInstallDirs)
add_subdirectory(runtime)
add_subdirectory(tools)
if(POSELOD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POSELOD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
