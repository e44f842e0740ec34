# Fruit localization from two RGB-D cameras (the paper's Algorithms 1–2):
# camera files, the rig, windows and the palette colour test, exact
# Euclidean clustering, targets for the controller and a scene for the simulator.
stemcut_add_library(
  NAME localize
  SOURCES src/cloud.cc src/cloud_io.cc src/png_io.cc src/rig.cc src/cluster.cc src/localize.cc src/targets.cc
          src/sim_scene.cc src/accuracy.cc
  PUBLIC_DEPS stemcut::core stemcut::controller Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json yaml-cpp PNG::PNG Threads::Threads)
