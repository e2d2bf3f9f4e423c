cmake_minimum_required(VERSION 3.22)
project(svr VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the algorithms are benchmarked from this build.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(SVR_CCACHE ccache)
if(SVR_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SVR_CCACHE})
endif()

option(SVR_BUILD_TESTS "Build unit and integration tests" ON)
option(SVR_BUILD_BENCHMARKS "Build benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SvrIdl)

find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)
# libtorch (Debian libtorch-dev) for the CIL network, common/cil.
find_package(Torch REQUIRED)

# Project code is warnings-clean; generated code is compiled without our warning flags.
set(SVR_WARNING_FLAGS -Wall -Wextra -Wpedantic)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
# The in-process loop harness (physical world, twin, colocation, synthesis, policy without DDS)
# uses the service cores through their public headers; benchmarks and tests build on it.
if(TARGET svr_policy_core)
  add_subdirectory(eval)
endif()
add_subdirectory(tools)

if(SVR_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(SVR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(SvrInstall)
