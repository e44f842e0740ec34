
stemcut_add_library(
  NAME video
  SOURCES src/reader.cc src/writer.cc src/features.cc src/timing.cc src/timing_json.cc src/cell_grid.cc src/regions.cc src/events.cc src/accuracy.cc
          src/review.cc src/review_page.cc src/trials.cc src/batch.cc src/timing_config.cc src/checks.cc src/sequence.cc src/corrections.cc
  PUBLIC_DEPS stemcut::core stemcut::plot opencv_core
  PRIVATE_DEPS stemcut::stats opencv_imgproc PkgConfig::LIBAV fmt::fmt)
