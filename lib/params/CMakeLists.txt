# Freestanding: the firmware compiles these same sources (no heap, no
# exceptions, no RTTI), so the host build checks that they stay that way.
include(StemcutFreestandingSources)
stemcut_freestanding_sources(sources STEMCUT_PARAMS_SOURCES ${PROJECT_SOURCE_DIR}/lib)
stemcut_add_library(NAME params SOURCES ${sources})
target_compile_options(stemcut_params PRIVATE -fno-exceptions -fno-rtti)
