stemcut_add_library(
  NAME optimum
  SOURCES src/cp_data.cc src/cp_fit.cc src/cp_json.cc src/plan.cc
  PUBLIC_DEPS stemcut::fit stemcut::trials stemcut::models stemcut::stats
  PRIVATE_DEPS fmt::fmt)
