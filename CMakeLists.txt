cmake_minimum_required(VERSION 3.25)
project(memsnav VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "MEMS accelerometer/gyroscope test bed, characterization and personnel-location toolkit")

if(PROJECT_SOURCE_DIR STREQUAL PROJECT_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are not allowed; use cmake -S . -B build")
endif()

set(MEMSNAV_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(MEMSNAV_TOP_LEVEL ON)
endif()

option(MEMSNAV_BUILD_TESTS "Build the GoogleTest suite" ${MEMSNAV_TOP_LEVEL})
option(MEMSNAV_BUILD_BENCH "Build the Google Benchmark target" ${MEMSNAV_TOP_LEVEL})
option(MEMSNAV_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(MEMSNAV_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address;undefined")
option(MEMSNAV_UNITY_BUILD "Compile the libraries and the CLI in batches of sources (cmake/memsnav_options.cmake)" ON)
option(MEMSNAV_FUZZ "Build the libFuzzer targets of fuzz/ (clang only; scripts/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(memsnav_options)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(LibLZMA REQUIRED)
find_package(Boost REQUIRED)
find_package(Threads REQUIRED)
find_package(FastFloat REQUIRED)  # header-only number parser of the text readers (Debian libfast-float-dev)
find_package(SQLite3 REQUIRED)    # the run store (src/io/run_store*.cpp; Debian libsqlite3-dev)

# Tests and benchmarks read the source tree's data directly; the tool itself finds its data relative
# to its executable (cmake/memsnav_install.cmake, include/memsnav/io/data_dir.hpp).
set(MEMSNAV_SOURCE_DIR ${PROJECT_SOURCE_DIR})
set(MEMSNAV_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data CACHE PATH "Folder of shared real IMU data")

include(memsnav_layout)
add_subdirectory(src)
add_subdirectory(apps/memsnav)
add_subdirectory(tools)  # bin/memsnav-mcu-sim (serial source tests)
if(MEMSNAV_FUZZ)
  add_subdirectory(fuzz)
endif()
include(memsnav_install)

if(MEMSNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(MEMSNAV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
