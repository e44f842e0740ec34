stemcut_add_library(
  NAME cli
  SOURCES src/cli.cc src/common.cc src/table_commands.cc
          src/synth_command.cc src/fit_command.cc src/tune_command.cc src/time_command.cc src/run_command.cc src/sim_command.cc src/device_commands.cc
          src/localize_command.cc
  PUBLIC_DEPS stemcut::analysis stemcut::optimum stemcut::tune stemcut::synth stemcut::video stemcut::study stemcut::sim stemcut::device stemcut::localize
  PRIVATE_DEPS CLI11::CLI11 fmt::fmt)
target_include_directories(stemcut_cli PRIVATE $<BUILD_INTERFACE:${STEMCUT_GENERATED_INCLUDE_DIR}>)
