# Grist: a C++20 discrete element method engine for granular materials,
# coupled to Bullet for moving equipment. One CMake library per layer, with
# dependencies pointing one way: geometry -> engine -> coupling -> scenes.
cmake_minimum_required(VERSION 3.20)
project(grist VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(GRIST_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(GRIST_NATIVE "Tune for the build machine (-march=native)" OFF)
option(GRIST_BUILD_TESTS "Build the GoogleTest suite" ON)

add_library(grist_warnings INTERFACE)
target_compile_options(grist_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast)
# sqrt() without the errno branch: Grist never reads errno.
# No fused multiply-add contraction anywhere: the AVX-512 kernels must give
# the scalar kernels' bits, and a -march=native build the generic build's.
target_compile_options(grist_warnings INTERFACE -fno-math-errno -ffp-contract=off)
if(GRIST_WERROR)
  target_compile_options(grist_warnings INTERFACE -Werror)
endif()
if(GRIST_NATIVE)
  target_compile_options(grist_warnings INTERFACE -march=native)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(ccd 2.0 REQUIRED)
find_package(assimp 5.2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
# Double-precision Bullet through pkg-config: the CMake module offers only the
# float build and Debian's config references a missing library
# (see docs/dependency-notes in shared/ and docs/architecture.md).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

add_subdirectory(geometry)
add_subdirectory(engine)
add_subdirectory(coupling)
add_subdirectory(scenes)

if(GRIST_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
