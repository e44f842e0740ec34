
stemcut_add_library(
  NAME plot
  SOURCES src/figure.cc src/jpeg.cc src/png.cc
  PRIVATE_DEPS stemcut::core PkgConfig::PLPLOT PNG::PNG JPEG::JPEG)
