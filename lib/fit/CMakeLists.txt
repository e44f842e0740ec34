stemcut_add_library(
  NAME fit
  SOURCES src/solver.cc src/report.cc src/profile.cc
  PUBLIC_DEPS stemcut::core Ceres::ceres
  PRIVATE_DEPS stemcut::stats fmt::fmt)
