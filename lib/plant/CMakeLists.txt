# Freestanding plant model of the harvester (no heap, no exceptions, no RTTI):
# the host simulator and the emulation firmware build link the same sources.
stemcut_add_library(NAME plant SOURCES src/plant.cc src/sim_hal.cc src/harvest.cc PUBLIC_DEPS stemcut::controller)
target_compile_options(stemcut_plant PRIVATE -fno-exceptions -fno-rtti)
