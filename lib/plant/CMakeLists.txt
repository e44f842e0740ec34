# Freestanding plant model of the harvester (no heap, no exceptions, no RTTI):
# the host simulator and the emulation firmware build link the same sources.
include(StemcutFreestandingSources)
stemcut_freestanding_sources(sources STEMCUT_PLANT_SOURCES ${PROJECT_SOURCE_DIR}/lib)
stemcut_add_library(NAME plant SOURCES ${sources} PUBLIC_DEPS stemcut::controller)
# Its HAL and flash classes have their key functions here, so under UBSan's
# vptr check the host callers need their typeinfo: RTTI stays on in
# sanitizer builds (the firmware build, -fno-rtti, still checks the code).
if(STEMCUT_SANITIZE)
  target_compile_options(stemcut_plant PRIVATE -fno-exceptions)
else()
  target_compile_options(stemcut_plant PRIVATE -fno-exceptions -fno-rtti)
endif()
