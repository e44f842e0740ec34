add_subdirectory(stemcut)

# The firmware: a separate project with the cross toolchain. Its emulation
# builds compile in the shipped scene, written by the host `stemcut sim
# --emit-header`, so the host tool is built first.
set(STEMCUT_FIRMWARE_ENABLED OFF PARENT_SCOPE)
if(NOT STEMCUT_FIRMWARE STREQUAL "OFF")
  find_program(STEMCUT_ARM_CXX arm-none-eabi-g++)
  if(NOT STEMCUT_ARM_CXX)
    if(STEMCUT_FIRMWARE STREQUAL "ON")
      message(FATAL_ERROR "STEMCUT_FIRMWARE=ON but arm-none-eabi-g++ was not found (scripts/setup.sh installs it)")
    endif()
    message(STATUS "arm-none-eabi-g++ not found: the firmware and its QEMU tests are not built")
  else()
    include(ExternalProject)
    set(scene_dir ${PROJECT_BINARY_DIR}/firmware/scene)
    set(scene_yaml ${PROJECT_SOURCE_DIR}/data/sim/scene.yaml)
    add_custom_command(
      OUTPUT ${scene_dir}/stemcut_scene.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${scene_dir}
      COMMAND stemcut sim ${scene_yaml} --emit-header ${scene_dir}/stemcut_scene.h
      DEPENDS stemcut stemcut_commands ${scene_yaml} ${PROJECT_SOURCE_DIR}/data/sim/paper_demo_params.json
      COMMENT "Firmware scene header from data/sim/scene.yaml")
    add_custom_target(firmware_scene DEPENDS ${scene_dir}/stemcut_scene.h)
    ExternalProject_Add(
      firmware
      SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/firmware
      BINARY_DIR ${PROJECT_BINARY_DIR}/firmware/build
      CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/firmware/arm-none-eabi.cmake
                 -DCMAKE_BUILD_TYPE=MinSizeRel -DSTEMCUT_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DSTEMCUT_SCENE_HEADER_DIR=${scene_dir}
      BUILD_ALWAYS ON
      INSTALL_COMMAND ""
      DEPENDS firmware_scene
      USES_TERMINAL_BUILD ON)
    set(STEMCUT_FIRMWARE_DIR ${PROJECT_BINARY_DIR}/firmware/build PARENT_SCOPE)
    set(STEMCUT_FIRMWARE_ENABLED ON PARENT_SCOPE)
  endif()
endif()
