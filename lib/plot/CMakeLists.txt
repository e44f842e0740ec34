
stemcut_add_library(
  NAME plot
  SOURCES src/figure.cc src/png.cc
  PRIVATE_DEPS stemcut::core PkgConfig::PLPLOT PNG::PNG)
