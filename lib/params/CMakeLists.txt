# Freestanding: the firmware compiles these same sources (no heap, no
# exceptions, no RTTI), so the host build checks that they stay that way.
stemcut_add_library(NAME params SOURCES src/schema.cc)
target_compile_options(stemcut_params PRIVATE -fno-exceptions -fno-rtti)
