# Light on purpose: `stemcut params` and the start-up path link only this,
# params and core, so nothing here may pull in the solvers or video stack.
stemcut_add_library(
  NAME paramio
  SOURCES src/param_files.cc
  PUBLIC_DEPS stemcut::params stemcut::core
  PRIVATE_DEPS fmt::fmt)
