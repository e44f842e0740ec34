// Euclidean cluster extraction, exact: two points are in one cluster iff a
// chain of points, each closer than the tolerance to the next
// (‖p − q‖ < t, as PCL's radius search counts a neighbour), connects them.
// Clusters with fewer than min_points or more than max_points are dropped,
// as pcl::EuclideanClusterExtraction drops them.
//
// Method: a uniform grid of cubic cells of side t/√3 (less a 1e-9 margin),
// so any two points of one cell are neighbours: a cell is joined whole.
// Two cells can hold neighbours only when they are at most two cells apart
// on every axis and not diagonal corners (±2, ±2, ±2): 116 neighbour cells,
// 58 looked at from each side. Cells are joined by union-find; a pair of
// cells already in one set is skipped, and otherwise the exact distance of
// point pairs is tested (after a test of their points' bounding boxes) until
// one pair is within t. Points are put in cell order by a radix sort of their
// cell keys. Cost: O(n) for the grid, and per pair of neighbouring cells at
// most |A|·|B| distance tests, only for pairs not yet joined.
//
// With jobs > 1 the cells are split into slabs along x, one thread per slab
// joins the pairs inside its slab, and the pairs across slab boundaries are
// joined afterwards: the same partition for any number of jobs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace stemcut::localize {

struct Point3 {
  float x = 0.0f, y = 0.0f, z = 0.0f;
};

struct ClusterOptions {
  double tolerance_m = 0.005;                              // t: neighbours are closer than this, m
  size_t min_points = 1;                                   // smaller clusters are dropped
  size_t max_points = std::numeric_limits<size_t>::max();  // larger clusters are dropped
  int jobs = 1;                                            // threads

  bool Validate(std::string* error) const;
};

struct Clustering {
  // Per cluster the indices of its points, ascending; clusters in the order
  // of their smallest index.
  std::vector<std::vector<uint32_t>> clusters;
  size_t too_small = 0;  // components dropped for size
  size_t too_large = 0;
  size_t cells = 0;  // occupied grid cells
};

// Points must be finite (the localization drops NaN points before).
Clustering EuclideanClusters(const std::vector<Point3>& points, const ClusterOptions& options);

}  // namespace stemcut::localize
