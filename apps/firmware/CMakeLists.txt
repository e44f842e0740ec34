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

set(controller_sources
  ${STEMCUT_SOURCE_DIR}/lib/params/src/schema.cc
  ${STEMCUT_SOURCE_DIR}/lib/controller/src/controller.cc
  ${STEMCUT_SOURCE_DIR}/lib/controller/src/param_store.cc
  ${STEMCUT_SOURCE_DIR}/lib/controller/src/link.cc
  ${STEMCUT_SOURCE_DIR}/lib/controller/src/machine.cc
  ${STEMCUT_SOURCE_DIR}/lib/controller/src/motion.cc
  ${STEMCUT_SOURCE_DIR}/lib/controller/src/text_line.cc)
set(plant_sources
  ${STEMCUT_SOURCE_DIR}/lib/plant/src/plant.cc
  ${STEMCUT_SOURCE_DIR}/lib/plant/src/sim_hal.cc
  ${STEMCUT_SOURCE_DIR}/lib/plant/src/harvest.cc)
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

add_executable(stemcut-fw.elf board_main.cc board_hal.cc ${board_sources} ${controller_sources})
target_link_libraries(stemcut-fw.elf PRIVATE fw_options m)
target_compile_definitions(stemcut-fw.elf PRIVATE STEMCUT_FW_BOARD=1)
