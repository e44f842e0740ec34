stemcut_add_library(
  NAME trials
  SOURCES src/trial.cc src/table_reader.cc
  PUBLIC_DEPS stemcut::core)
