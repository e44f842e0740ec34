stemcut_add_library(
  NAME study
  SOURCES src/manifest.cc src/run.cc src/report.cc src/staging.cc src/localize_figures.cc
  PUBLIC_DEPS stemcut::analysis stemcut::optimum stemcut::tune stemcut::video stemcut::plot stemcut::localize
  PRIVATE_DEPS fmt::fmt)
target_include_directories(stemcut_study PRIVATE $<BUILD_INTERFACE:${STEMCUT_GENERATED_INCLUDE_DIR}>)
