stemcut_add_library(
  NAME analysis
  SOURCES src/tabulate.cc src/lateral.cc src/render.cc
  PUBLIC_DEPS stemcut::trials stemcut::stats
  PRIVATE_DEPS fmt::fmt)
