stemcut_add_library(
  NAME stats
  SOURCES src/descriptive.cc src/distributions.cc src/order.cc src/regression.cc src/anova.cc
  PUBLIC_DEPS stemcut::core
  PRIVATE_DEPS Boost::headers)
