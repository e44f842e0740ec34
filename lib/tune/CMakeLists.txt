stemcut_add_library(
  NAME tune
  SOURCES src/optics.cc src/placement.cc src/cut_time.cc src/config.cc src/tune.cc
  PUBLIC_DEPS stemcut::params stemcut::paramio stemcut::trials stemcut::models stemcut::stats
  PRIVATE_DEPS fmt::fmt NLopt::nlopt yaml-cpp)
