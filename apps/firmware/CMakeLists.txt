# The harvester firmware for the TI LM3S6965 (Cortex-M3; QEMU's
# lm3s6965evb), built with arm-none-eabi-g++ from the same freestanding
# sources as the host tools (lib/params, lib/controller, and lib/plant for
# the emulation builds). A separate project with the cross toolchain, built
# from the main project (apps/CMakeLists.txt) as an external project.
#
#   stemcut-fw-harvest.elf  emulation: plant linked in, harvests the scene, exits
#   stemcut-fw-serve.elf    emulation: plant linked in, serves the serial link
#   stemcut-fw.elf          the board build: controller and board HAL, no plant
#                           (the footprint in BENCHMARKS.md)
#   stemcut-fw-nofeed.elf   the board build with the watchdog feed left out (a test)
cmake_minimum_required(VERSION 3.20)
project(stemcut_firmware LANGUAGES C CXX)

set(STEMCUT_SOURCE_DIR "" CACHE PATH "The stemcut source tree")
set(STEMCUT_SCENE_HEADER_DIR "" CACHE PATH "Directory of the generated stemcut_scene.h")
if(NOT STEMCUT_SOURCE_DIR OR NOT STEMCUT_SCENE_HEADER_DIR)
  message(FATAL_ERROR "set STEMCUT_SOURCE_DIR and STEMCUT_SCENE_HEADER_DIR")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

add_library(fw_options INTERFACE)
target_compile_options(fw_options INTERFACE
  -mcpu=cortex-m3 -mthumb -Os -g -ffunction-sections -fdata-sections
  -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -fno-unwind-tables
  -Wall -Wextra -Werror -Wdouble-promotion -Wshadow)
target_link_options(fw_options INTERFACE
  -mcpu=cortex-m3 -mthumb -nostartfiles --specs=nano.specs --specs=nosys.specs
  -T${CMAKE_CURRENT_SOURCE_DIR}/lm3s6965.ld -Wl,--gc-sections -Wl,--print-memory-usage)
target_include_directories(fw_options INTERFACE
  ${STEMCUT_SOURCE_DIR}/lib/params/include ${STEMCUT_SOURCE_DIR}/lib/controller/include
  ${STEMCUT_SOURCE_DIR}/lib/plant/include ${CMAKE_CURRENT_SOURCE_DIR})

include(${STEMCUT_SOURCE_DIR}/cmake/StemcutFreestandingSources.cmake)
stemcut_freestanding_sources(params_sources STEMCUT_PARAMS_SOURCES ${STEMCUT_SOURCE_DIR}/lib)
stemcut_freestanding_sources(controller_only_sources STEMCUT_CONTROLLER_SOURCES ${STEMCUT_SOURCE_DIR}/lib)
stemcut_freestanding_sources(plant_sources STEMCUT_PLANT_SOURCES ${STEMCUT_SOURCE_DIR}/lib)
set(controller_sources ${params_sources} ${controller_only_sources})
set(board_sources startup.cc board.cc)

foreach(mode harvest serve)
  add_executable(stemcut-fw-${mode}.elf emu_main.cc ${board_sources} ${controller_sources} ${plant_sources})
  target_link_libraries(stemcut-fw-${mode}.elf PRIVATE fw_options m)
  target_include_directories(stemcut-fw-${mode}.elf PRIVATE ${STEMCUT_SCENE_HEADER_DIR})
  if(mode STREQUAL "serve")
    target_compile_definitions(stemcut-fw-${mode}.elf PRIVATE STEMCUT_FW_SERVE=1)
  else()
    target_compile_definitions(stemcut-fw-${mode}.elf PRIVATE STEMCUT_FW_SERVE=0)
  endif()
endforeach()

# The board image, and a test build of it that never feeds the watchdog (the
# watchdog test runs both under QEMU: the first must keep running, the
# second must be reset).
foreach(variant fw fw-nofeed)
  add_executable(stemcut-${variant}.elf board_main.cc board_hal.cc ${board_sources} ${controller_sources})
  target_link_libraries(stemcut-${variant}.elf PRIVATE fw_options m)
  target_compile_definitions(stemcut-${variant}.elf PRIVATE STEMCUT_FW_BOARD=1)
endforeach()
target_compile_definitions(stemcut-fw-nofeed.elf PRIVATE STEMCUT_FW_NO_WATCHDOG_FEED=1)
