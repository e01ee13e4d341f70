cmake_minimum_required(VERSION 3.25)
project(graspdreamer_bench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The Python module (python/) links the modules' static libraries into a
# shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(GD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GD_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(GD_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# libFuzzer targets for the readers of outside bytes (fuzz/, scripts/fuzz.sh):
# a build of its own, with clang, of the readers' modules and the targets only.
option(GD_FUZZ "Build the libFuzzer targets (clang) instead of the project" OFF)
option(GD_BUILD_PYTHON "Build the Python module (pybind11)" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(GD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GD_FUZZ needs clang (CXX=clang++), found ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(GD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# MuJoCo's package config needs Qhull's headers and GL/gl.h, which it does not
# declare; FindOpenGL must run after it (see shared/reference/build.md).
find_package(mujoco 2.2.2 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(assimp 5.2 REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
# HDF5::HDF5 (CMake's FindHDF5, via h5cc): robomimic-style datasets (results/robomimic.h).
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(TBB 2021 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip>=1.7)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

# OpenCV's component packages ship no CMake config or .pc file (see
# shared/reference/build.md): imported targets opencv::<component> of our own.
find_path(GD_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(component core imgproc imgcodecs)
  find_library(GD_OPENCV_${component}_LIBRARY opencv_${component} REQUIRED)
  add_library(opencv::${component} UNKNOWN IMPORTED)
  set_target_properties(opencv::${component} PROPERTIES
    IMPORTED_LOCATION ${GD_OPENCV_${component}_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${GD_OPENCV_INCLUDE_DIR}
    # SYSTEM: OpenCV 4.6's headers warn under C++20.
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES ${GD_OPENCV_INCLUDE_DIR})
endforeach()

include(cmake/GdModule.cmake)

# Headers are included as "module/file.h" from the project root.
set(GD_INCLUDE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(GD_SHARED_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared CACHE PATH
    "The shared folder with reference data (tests skip what needs it when absent)")

# Module order, one way: assets -> (retarget, metrics, render) -> results -> harness.
add_subdirectory(assets)
add_subdirectory(metrics)
add_subdirectory(render)
add_subdirectory(results)
if(GD_FUZZ)
  # The suite reader's part of harness is compiled into its target there.
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(retarget)
add_subdirectory(harness)
add_subdirectory(benchmarks)

if(GD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GD_BUILD_PYTHON)
  add_subdirectory(python)
endif()
