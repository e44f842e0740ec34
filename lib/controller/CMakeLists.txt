# Freestanding controller logic (no heap, no exceptions, no RTTI): the same
# sources build into the host tools, the tests and the firmware.
include(StemcutFreestandingSources)
stemcut_freestanding_sources(sources STEMCUT_CONTROLLER_SOURCES ${PROJECT_SOURCE_DIR}/lib)
stemcut_add_library(NAME controller SOURCES ${sources} PUBLIC_DEPS stemcut::params)
target_compile_options(stemcut_controller PRIVATE -fno-exceptions -fno-rtti)
