# Freestanding controller logic (no heap, no exceptions, no RTTI): the same
# sources build into the host tools, the tests and the firmware.
stemcut_add_library(NAME controller SOURCES src/param_store.cc src/controller.cc src/link.cc src/machine.cc src/motion.cc src/text_line.cc PUBLIC_DEPS stemcut::params)
target_compile_options(stemcut_controller PRIVATE -fno-exceptions -fno-rtti)
