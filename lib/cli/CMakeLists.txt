# The light front: the dispatcher, help, version and `stemcut params`. The
# stemcut executable links only this (start-up in milliseconds); everything
# else is in stemcut_cli, linked by the command runner and the tests.
stemcut_add_library(
  NAME cli_front
  SOURCES src/cli.cc src/common.cc src/params_command.cc
  PUBLIC_DEPS stemcut::core
  PRIVATE_DEPS stemcut::paramio stemcut::device CLI11::CLI11 fmt::fmt)
target_include_directories(stemcut_cli_front PRIVATE $<BUILD_INTERFACE:${STEMCUT_GENERATED_INCLUDE_DIR}>)
# Shipped data files (ShippedFile): installed under share/stemcut, found from
# the command runner in libexec/stemcut; else the source tree built from.
file(RELATIVE_PATH data_from_runner "${CMAKE_INSTALL_FULL_LIBEXECDIR}/stemcut"
     "${CMAKE_INSTALL_FULL_DATADIR}/stemcut")
target_compile_definitions(stemcut_cli_front PRIVATE STEMCUT_DATA_FROM_RUNNER="${data_from_runner}"
                                                     STEMCUT_BUILT_FROM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

stemcut_add_library(
  NAME cli
  SOURCES src/run_in_process.cc src/table_commands.cc
          src/synth_command.cc src/fit_command.cc src/tune_command.cc src/time_command.cc src/run_command.cc src/sim_command.cc src/device_commands.cc
          src/localize_command.cc
  PUBLIC_DEPS stemcut::cli_front stemcut::analysis stemcut::optimum stemcut::tune stemcut::synth stemcut::video stemcut::study stemcut::sim stemcut::device stemcut::localize
  PRIVATE_DEPS CLI11::CLI11 fmt::fmt)
target_include_directories(stemcut_cli PRIVATE $<BUILD_INTERFACE:${STEMCUT_GENERATED_INCLUDE_DIR}>)
