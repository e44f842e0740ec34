# The freestanding libraries' sources (no heap, no exceptions, no RTTI),
# relative to lib/: one list each, used by the host build (lib/*/CMakeLists.txt)
# and by the firmware build (apps/firmware/CMakeLists.txt), so the two never
# compile different sets of files.
set(STEMCUT_PARAMS_SOURCES params/src/schema.cc)
set(STEMCUT_CONTROLLER_SOURCES
    controller/src/param_store.cc controller/src/controller.cc controller/src/link.cc controller/src/machine.cc
    controller/src/motion.cc controller/src/text_line.cc)
set(STEMCUT_PLANT_SOURCES plant/src/plant.cc plant/src/sim_hal.cc plant/src/harvest.cc plant/src/safety_monitor.cc)

# stemcut_freestanding_sources(<out-var> <list> <lib-dir>): the list with each
# path made absolute under <lib-dir>.
function(stemcut_freestanding_sources out list lib_dir)
  set(paths ${${list}})
  list(TRANSFORM paths PREPEND ${lib_dir}/)
  set(${out} ${paths} PARENT_SCOPE)
endfunction()
