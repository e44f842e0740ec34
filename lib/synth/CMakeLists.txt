stemcut_add_library(
  NAME synth
  SOURCES src/study.cc src/trial_video.cc
  PUBLIC_DEPS stemcut::trials stemcut::models stemcut::video
  PRIVATE_DEPS fmt::fmt)
