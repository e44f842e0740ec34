stemcut_add_library(
  NAME synth
  SOURCES src/study.cc
  PUBLIC_DEPS stemcut::trials stemcut::models
  PRIVATE_DEPS fmt::fmt)
