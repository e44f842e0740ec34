stemcut_add_library(
  NAME synth
  SOURCES src/study.cc src/trial_video.cc src/rgbd_scene.cc
  PUBLIC_DEPS stemcut::trials stemcut::models stemcut::video stemcut::localize
  PRIVATE_DEPS fmt::fmt)
