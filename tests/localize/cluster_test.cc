// Euclidean clustering against the textbook definition, computed by brute
// force: every pair of points tested (‖p − q‖ < t, in double precision from
// the float coordinates), joined by union-find, components kept by size.
#include "stemcut/localize/cluster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "stemcut/core/random.h"

namespace stemcut::localize {
namespace {

using Partition = std::vector<std::vector<uint32_t>>;

// The oracle: O(n²) pairs, union-find, clusters as sorted index lists in
// order of their smallest index.
Partition BruteForce(const std::vector<Point3>& p, double t, size_t min_points, size_t max_points) {
  const size_t n = p.size();
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), size_t{0});
  auto find = [&](size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const double t2 = t * t;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const double dx = static_cast<double>(p[i].x) - static_cast<double>(p[j].x);
      const double dy = static_cast<double>(p[i].y) - static_cast<double>(p[j].y);
      const double dz = static_cast<double>(p[i].z) - static_cast<double>(p[j].z);
      if (dx * dx + dy * dy + dz * dz < t2) parent[find(i)] = find(j);
    }
  }
  std::vector<std::vector<uint32_t>> by_root(n);
  for (size_t i = 0; i < n; ++i) by_root[find(i)].push_back(static_cast<uint32_t>(i));
  Partition out;
  for (auto& c : by_root) {
    if (!c.empty() && c.size() >= min_points && c.size() <= max_points) out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

Partition Grid(const std::vector<Point3>& p, double t, size_t min_points = 1,
               size_t max_points = std::numeric_limits<size_t>::max(), int jobs = 1) {
  ClusterOptions o;
  o.tolerance_m = t, o.min_points = min_points, o.max_points = max_points, o.jobs = jobs;
  Partition got = EuclideanClusters(p, o).clusters;
  for (size_t k = 1; k < got.size(); ++k)
    EXPECT_LT(got[k - 1].front(), got[k].front()) << "clusters out of order";
  for (const auto& c : got) EXPECT_TRUE(std::is_sorted(c.begin(), c.end()));
  std::sort(got.begin(), got.end());
  return got;
}

std::vector<Point3> Uniform(uint64_t seed, size_t n, double side) {
  Random rng(seed);
  std::vector<Point3> p(n);
  for (auto& q : p) {
    q = {static_cast<float>(rng.Uniform(0, side)), static_cast<float>(rng.Uniform(0, side)),
         static_cast<float>(rng.Uniform(0, side))};
  }
  return p;
}

// Gaussian blobs with some uniform clutter: clusters of many sizes, close calls between them.
std::vector<Point3> Blobs(uint64_t seed, int blobs, size_t per_blob, double spread, double side) {
  Random rng(seed);
  std::vector<Point3> p;
  for (int b = 0; b < blobs; ++b) {
    const double cx = rng.Uniform(0, side), cy = rng.Uniform(0, side), cz = rng.Uniform(0, side);
    const size_t count = per_blob / 2 + rng.Below(per_blob);
    for (size_t i = 0; i < count; ++i) {
      p.push_back({static_cast<float>(cx + spread * rng.Normal()),
                   static_cast<float>(cy + spread * rng.Normal()),
                   static_cast<float>(cz + spread * rng.Normal())});
    }
  }
  for (size_t i = 0; i < per_blob; ++i) {
    p.push_back({static_cast<float>(rng.Uniform(0, side)), static_cast<float>(rng.Uniform(0, side)),
                 static_cast<float>(rng.Uniform(0, side))});
  }
  return p;
}

TEST(LocalizeCluster, RandomUniformCloudsMatchTheBruteForcePartition) {
  // Densities from mostly singletons to one giant component, around the percolation threshold.
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    for (double t : {0.02, 0.05, 0.08, 0.11}) {
      const auto p = Uniform(seed, 1500, 1.0);
      EXPECT_EQ(Grid(p, t), BruteForce(p, t, 1, std::numeric_limits<size_t>::max()))
          << "seed " << seed << " t " << t;
    }
  }
}

TEST(LocalizeCluster, BlobsWithClutterMatchTheBruteForcePartition) {
  for (uint64_t seed = 10; seed < 16; ++seed) {
    const auto p = Blobs(seed, 12, 250, 0.01, 0.4);
    for (double t : {0.003, 0.005, 0.01}) {
      EXPECT_EQ(Grid(p, t), BruteForce(p, t, 1, std::numeric_limits<size_t>::max()))
          << "seed " << seed << " t " << t;
      EXPECT_EQ(Grid(p, t, 20, 300), BruteForce(p, t, 20, 300)) << "seed " << seed << " t " << t;
    }
  }
}

TEST(LocalizeCluster, ChainsConnectOnlyBelowTheTolerance) {
  // A diagonal chain: steps of 0.9 t make one cluster across many cells, 1.1 t none.
  for (double step : {0.9, 1.1}) {
    std::vector<Point3> p;
    const double t = 0.005, d = step * t / std::sqrt(3.0);
    for (int i = 0; i < 400; ++i)
      p.push_back(
          {static_cast<float>(i * d), static_cast<float>(i * d), static_cast<float>(i * d)});
    const Partition got = Grid(p, t);
    EXPECT_EQ(got, BruteForce(p, t, 1, std::numeric_limits<size_t>::max()));
    EXPECT_EQ(got.size(), step < 1 ? 1u : 400u);
  }
}

TEST(LocalizeCluster, LatticeAtTheToleranceFollowsTheStrictDefinition) {
  // Points 1 cm apart on a lattice with t = 1 cm: neighbours sit at (about)
  // exactly t, and the definition (closer than t) decides each pair as the
  // oracle does, whatever rounding made of the float coordinates.
  std::vector<Point3> p;
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 12; ++j) {
      for (int k = 0; k < 6; ++k)
        p.push_back({0.01f * static_cast<float>(i), 0.01f * static_cast<float>(j),
                     0.01f * static_cast<float>(k)});
    }
  }
  for (double t : {0.01, 0.0100001, 0.0099999, 0.0141422, 0.0141421}) {
    EXPECT_EQ(Grid(p, t), BruteForce(p, t, 1, std::numeric_limits<size_t>::max())) << "t " << t;
  }
}

TEST(LocalizeCluster, DuplicatesAndSizeFiltersCountWhatTheyDrop) {
  std::vector<Point3> p(50, Point3{0.1f, 0.2f, 0.3f});  // 50 copies of one point
  for (int i = 0; i < 5; ++i)
    p.push_back({1.0f + 0.001f * static_cast<float>(i), 1.0f, 1.0f});  // 5 in a row
  p.push_back({5.0f, 5.0f, 5.0f});                                     // a loner
  ClusterOptions o;
  o.tolerance_m = 0.002, o.min_points = 2, o.max_points = 10;
  const Clustering c = EuclideanClusters(p, o);
  ASSERT_EQ(c.clusters.size(), 1u);
  EXPECT_EQ(c.clusters[0].size(), 5u);
  EXPECT_EQ(c.too_small, 1u);
  EXPECT_EQ(c.too_large, 1u);
}

TEST(LocalizeCluster, ThreadsGiveThePartitionOfOneThread) {
  // Slabs on threads (every size), and a parallel grid build (from 50 000 points).
  const auto p = Blobs(21, 30, 500, 0.01, 0.6);
  const Partition one = Grid(p, 0.006);
  EXPECT_EQ(one, BruteForce(p, 0.006, 1, std::numeric_limits<size_t>::max()));
  for (int jobs : {2, 3, 4, 8})
    EXPECT_EQ(Grid(p, 0.006, 1, std::numeric_limits<size_t>::max(), jobs), one) << jobs;
  const auto big = Blobs(22, 60, 3000, 0.01, 0.6);
  ASSERT_GT(big.size(), 100000u);
  const Partition big_one = Grid(big, 0.004, 5, 4000);
  for (int jobs : {2, 3, 7}) EXPECT_EQ(Grid(big, 0.004, 5, 4000, jobs), big_one) << jobs;
}

TEST(LocalizeCluster, SparseCloudsTakeTheSortedGridAndStillMatch) {
  // Two blobs 50 m apart with t = 2 mm: the grid's box has ~10^15 cells, too
  // many to index densely, so cells are found by search.
  auto p = Blobs(31, 4, 200, 0.003, 0.05);
  const auto far = Blobs(32, 4, 200, 0.003, 0.05);
  for (auto q : far) p.push_back({q.x + 50.0f, q.y - 40.0f, q.z + 30.0f});
  EXPECT_EQ(Grid(p, 0.002), BruteForce(p, 0.002, 1, std::numeric_limits<size_t>::max()));
  EXPECT_EQ(Grid(p, 0.002, 1, std::numeric_limits<size_t>::max(), 3), Grid(p, 0.002));
}

TEST(LocalizeCluster, EmptyBadAndNonFiniteInput) {
  ClusterOptions o;
  EXPECT_TRUE(EuclideanClusters({}, o).clusters.empty());
  std::string error;
  o.tolerance_m = 0.0;
  EXPECT_FALSE(o.Validate(&error));
  EXPECT_THROW(EuclideanClusters({{0, 0, 0}}, o), std::invalid_argument);
  o.tolerance_m = 0.01;
  o.min_points = 5, o.max_points = 4;
  EXPECT_THROW(EuclideanClusters({{0, 0, 0}}, o), std::invalid_argument);
  o.min_points = 1, o.max_points = 10;
  EXPECT_THROW(EuclideanClusters({{0, 0, 0}, {NAN, 0, 0}}, o), std::invalid_argument);
}

}  // namespace
}  // namespace stemcut::localize
