cmake_minimum_required(VERSION 3.25)

project(
  stemcut
  VERSION 0.1.0
  DESCRIPTION "Laser stem-cutting trials to harvester settings"
  LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STEMCUT_BUILD_TESTS "Build the stemcut tests" ${PROJECT_IS_TOP_LEVEL})
option(STEMCUT_WARNINGS_AS_ERRORS "Treat compiler warnings as errors on stemcut targets" OFF)
option(STEMCUT_SANITIZE "Build stemcut targets with AddressSanitizer and UBSan" OFF)
# The Cortex-M firmware (apps/firmware) needs arm-none-eabi-g++; its tests need
# qemu-system-arm. AUTO builds it when the cross compiler is found, ON requires it.
set(STEMCUT_FIRMWARE AUTO CACHE STRING "Build the firmware: AUTO, ON or OFF")
set_property(CACHE STEMCUT_FIRMWARE PROPERTY STRINGS AUTO ON OFF)

# Rebuilds of unchanged sources come from ccache when it is installed (a
# developer convenience: a fresh machine without it builds the same).
option(STEMCUT_CCACHE "Compile through ccache when it is found" ON)
if(STEMCUT_CCACHE AND PROJECT_IS_TOP_LEVEL AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(STEMCUT_CCACHE_PROGRAM ccache)
  if(STEMCUT_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${STEMCUT_CCACHE_PROGRAM})
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(StemcutOptions)   # stemcut::warnings, stemcut::sanitizers
include(StemcutVersion)   # generated version header with the git commit
include(StemcutDependencies)
include(StemcutLibrary)   # stemcut_add_library()

add_subdirectory(lib)
add_subdirectory(apps)

# Benchmark programs with dependencies the build does not otherwise need
# (bench/CMakeLists.txt); off by default, and not needed by the tests.
option(STEMCUT_BENCH "Build the benchmark programs under bench/ (needs libpcl-dev, libnanoflann-dev)" OFF)
if(STEMCUT_BENCH)
  add_subdirectory(bench)
endif()

if(STEMCUT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(StemcutInstall)
if(PROJECT_IS_TOP_LEVEL)
  include(StemcutPackage)
endif()
