# snakecpp: simultaneous two-point control of a wheeled snake robot.
#
# One CMake project, two ways in:
#   * `pip install .` (scikit-build-core sets SKBUILD): builds the pybind11 module snakecpp._core and the
#     C++ apps, installs the apps next to the Python console scripts.
#   * `cmake -B build && cmake --build build && ctest --test-dir build`: the C++ unit tests.
cmake_minimum_required(VERSION 3.18)
# The version is written in one place, pyproject.toml; scikit-build-core passes it, a plain CMake build reads it.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(_snakecpp_version ${SKBUILD_PROJECT_VERSION})
else()
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml _version_line REGEX "^version = \"[0-9.]+\"")
  string(REGEX REPLACE "^version = \"([0-9.]+)\"" "\\1" _snakecpp_version "${_version_line}")
endif()
project(snakecpp VERSION ${_snakecpp_version} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(DEFINED SKBUILD)
  set(_default_python ON)
  set(_default_tests OFF)
else()
  set(_default_python OFF)
  set(_default_tests ON)
endif()
option(SNAKECPP_BUILD_PYTHON "Build the pybind11 module snakecpp._core" ${_default_python})
option(SNAKECPP_BUILD_TESTS "Build the C++ unit tests (ctest)" ${_default_tests})
option(SNAKECPP_BUILD_APPS "Build snake-controller, snake-calibrate, snake-dxl-emulator" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/third_party/cmake)
include(SnakecppDependencies)

# The header-only core. Everything else links this target.
add_library(snakecpp INTERFACE)
add_library(snakecpp::snakecpp ALIAS snakecpp)
target_include_directories(snakecpp INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>)
target_link_libraries(snakecpp INTERFACE Eigen3::Eigen)
target_compile_features(snakecpp INTERFACE cxx_std_17)

# The parts that need more than Eigen are separate interface targets, so a user of the
# model alone does not pull in toml++ or Ceres.
add_library(snakecpp_config INTERFACE)
target_link_libraries(snakecpp_config INTERFACE snakecpp tomlplusplus::tomlplusplus)
add_library(snakecpp_calib INTERFACE)
target_link_libraries(snakecpp_calib INTERFACE snakecpp Ceres::ceres)

if(SNAKECPP_BUILD_APPS)
  add_subdirectory(cpp/apps)
endif()
if(SNAKECPP_BUILD_PYTHON)
  add_subdirectory(cpp/bindings)
endif()
if(SNAKECPP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(cpp/tests)
endif()
