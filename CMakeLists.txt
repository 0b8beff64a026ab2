cmake_minimum_required(VERSION 3.22)
project(penrelief VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PENRELIEF_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(PENRELIEF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PENRELIEF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PENRELIEF_BUILD_BENCH "Build the speed-against-error benchmarks" ON)
option(PENRELIEF_FUZZ "Build the libFuzzer targets (clang; see tests/fuzz/run)" OFF)

# Warnings live in one INTERFACE target that every project target links.
# -Wno-restrict: GCC 12 reports std::string concatenation falsely at -O3 (GCC PR 105329).
add_library(penrelief_warnings INTERFACE)
target_compile_options(penrelief_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wnon-virtual-dtor -Wpedantic -Wfloat-conversion
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  $<$<BOOL:${PENRELIEF_WERROR}>:-Werror>)

# Sanitizers are applied per target through this INTERFACE target.
add_library(penrelief_sanitizers INTERFACE)
if(PENRELIEF_SANITIZE)
  target_compile_options(penrelief_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(penrelief_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

find_package(GDAL CONFIG REQUIRED)
find_package(CGAL CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

include(cmake/PenreliefLibrary.cmake)
include(cmake/PenreliefBuildSpeed.cmake)

add_subdirectory(core)
add_subdirectory(firmware_host)
add_subdirectory(machine)
add_subdirectory(render)
add_subdirectory(gl)
add_subdirectory(render/gl)
add_subdirectory(simulator)
add_subdirectory(toolpath)
add_subdirectory(drivers)
add_subdirectory(viewer)
add_subdirectory(app)
include(cmake/PenreliefInstall.cmake)

if(PENRELIEF_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(PENRELIEF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PENRELIEF_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
penrelief_build_speed(${PROJECT_SOURCE_DIR})
