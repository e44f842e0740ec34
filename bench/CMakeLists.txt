# Benchmark programs, built only with -DSTEMCUT_BENCH=ON (bench/localize_vs_pcl.sh
# configures a separate build for them). Not part of the default build or CI.
#
# localize_bench: stemcut's localization and clustering against PCL's
# EuclideanClusterExtraction and an exact nanoflann k-d tree clustering, on the
# same clouds. Needs Debian's libpcl-dev and libnanoflann-dev (only here).
#
# PCL's own CMake config is not used: on Debian 12 it pulls in VTK, whose
# config then fails on a missing MPI::MPI_C target. The bench needs none of
# VTK, so it links the four PCL libraries it uses and FLANN directly.
find_path(PCL_INCLUDE_DIR pcl/segmentation/extract_clusters.h PATH_SUFFIXES pcl-1.13 REQUIRED)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
set(pcl_libraries)
foreach(lib pcl_segmentation pcl_search pcl_kdtree pcl_octree pcl_common flann_cpp lz4)
  find_library(STEMCUT_BENCH_${lib} ${lib} REQUIRED)
  list(APPEND pcl_libraries ${STEMCUT_BENCH_${lib}})
endforeach()
add_executable(localize_bench localize_bench.cc)
target_include_directories(localize_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIR} ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(localize_bench PRIVATE stemcut::synth stemcut::localize ${pcl_libraries})
