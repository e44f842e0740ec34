stemcut_add_library(NAME models SOURCES src/registry.cc)
