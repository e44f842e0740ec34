#include "stemcut/localize/cluster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <thread>

namespace stemcut::localize {

bool ClusterOptions::Validate(std::string* error) const {
  if (!(tolerance_m > 0.0) || !std::isfinite(tolerance_m)) {
    *error = "cluster tolerance must be a positive number of metres";
    return false;
  }
  if (min_points > max_points) {
    *error = "cluster min_points must not exceed max_points";
    return false;
  }
  if (jobs < 1) {
    *error = "jobs must be at least 1";
    return false;
  }
  return true;
}

namespace {

// The occupied cells of the grid, points sorted by cell.
struct Grid {
  std::vector<uint64_t> key;                  // per cell, ascending
  std::vector<uint32_t> start;                // per cell, into order/x/y/z; one more than cells
  std::vector<uint32_t> order;                // sorted position → original index
  std::vector<double> x, y, z;                // coordinates in sorted order
  std::vector<std::array<double, 6>> box;     // per cell: min x, y, z, max x, y, z of its points
  std::vector<std::array<int32_t, 3>> coord;  // per cell: ix, iy, iz
  std::vector<int32_t>
      dense;  // cell index per grid position, −1 when empty (only when the grid is small)
  uint64_t nx = 0, ny = 0, nz = 0;

  size_t cells() const { return key.size(); }
};

// Runs fn(begin, end) over [0, n) in up to `jobs` contiguous chunks, the
// first on this thread and the others on their own.
template <class F>
void ParallelFor(int jobs, size_t n, const F& fn) {
  const size_t parts =
      std::min<size_t>(static_cast<size_t>(std::max(1, jobs)), std::max<size_t>(1, n));
  const size_t chunk = (n + parts - 1) / parts;
  std::vector<std::thread> threads;
  for (size_t k = 1; k < parts; ++k) {
    const size_t b = k * chunk, e = std::min(n, b + chunk);
    if (b < e) threads.emplace_back([&fn, b, e] { fn(b, e); });
  }
  fn(0, std::min(n, chunk));
  for (auto& t : threads) t.join();
}

// LSD radix sort of `index` by `keys[index]`, 11 bits a pass; stable, so
// equal keys keep their original order. With jobs > 1 each pass counts and
// scatters contiguous chunks on their own threads.
void RadixSort(const std::vector<uint64_t>& keys, uint64_t max_key, int jobs,
               std::vector<uint32_t>* index) {
  const size_t n = index->size();
  std::vector<uint32_t> tmp(n);
  constexpr int kBits = 11;
  constexpr size_t kBuckets = size_t{1} << kBits;
  const size_t parts =
      std::min<size_t>(static_cast<size_t>(std::max(1, jobs)), std::max<size_t>(1, n));
  const size_t chunk = (n + parts - 1) / parts;
  std::vector<std::vector<uint32_t>> count(parts, std::vector<uint32_t>(kBuckets));
  for (int shift = 0; shift < 64 && (shift == 0 || (max_key >> shift) != 0); shift += kBits) {
    const std::vector<uint32_t>& in = *index;
    ParallelFor(static_cast<int>(parts), n, [&](size_t b, size_t e) {
      std::vector<uint32_t>& c = count[b / chunk];
      std::fill(c.begin(), c.end(), 0u);
      for (size_t i = b; i < e; ++i) ++c[(keys[in[i]] >> shift) & (kBuckets - 1)];
    });
    uint32_t sum = 0;
    for (size_t bucket = 0; bucket < kBuckets; ++bucket) {
      for (size_t k = 0; k < parts; ++k) {
        const uint32_t c = count[k][bucket];
        count[k][bucket] = sum;
        sum += c;
      }
    }
    ParallelFor(static_cast<int>(parts), n, [&](size_t b, size_t e) {
      std::vector<uint32_t>& c = count[b / chunk];
      for (size_t i = b; i < e; ++i) {
        const uint32_t v = in[i];
        tmp[c[(keys[v] >> shift) & (kBuckets - 1)]++] = v;
      }
    });
    index->swap(tmp);
  }
}

// A coordinate's cell on its axis; rounding can put a point at the far edge
// one cell out, so it is clamped.
inline uint64_t CellIndex(float v, double lo, double inv, uint64_t cells) {
  return std::min(static_cast<uint64_t>((static_cast<double>(v) - lo) * inv), cells - 1);
}

// Below this many points one thread builds the grid faster than several.
constexpr size_t kParallelBuildPoints = 50000;

Grid BuildGrid(const std::vector<Point3>& points, double side, int jobs) {
  Grid g;
  const size_t n = points.size();
  if (n < kParallelBuildPoints) jobs = 1;
  const size_t parts = std::min<size_t>(static_cast<size_t>(jobs), n);
  const size_t chunk = (n + parts - 1) / parts;
  // The cloud's box, per chunk, then combined.
  std::vector<std::array<double, 6>> part_box(
      parts, {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY});
  std::vector<char> part_bad(parts, 0);
  ParallelFor(jobs, n, [&](size_t b, size_t e) {
    std::array<double, 6>& box = part_box[b / chunk];
    for (size_t i = b; i < e; ++i) {
      const double c[3] = {static_cast<double>(points[i].x), static_cast<double>(points[i].y),
                           static_cast<double>(points[i].z)};
      for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(c[a])) part_bad[b / chunk] = 1;
        box[static_cast<size_t>(a)] = std::min(box[static_cast<size_t>(a)], c[a]);
        box[static_cast<size_t>(a) + 3] = std::max(box[static_cast<size_t>(a) + 3], c[a]);
      }
    }
  });
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t k = 0; k < parts; ++k) {
    if (part_bad[k]) throw std::invalid_argument("EuclideanClusters: a point is not finite");
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], part_box[k][static_cast<size_t>(a)]);
      hi[a] = std::max(hi[a], part_box[k][static_cast<size_t>(a) + 3]);
    }
  }
  const double inv = 1.0 / side;
  uint64_t dims[3];
  for (int a = 0; a < 3; ++a) {
    const double cells = std::floor((hi[a] - lo[a]) * inv) + 1.0;
    if (!(cells < 2097152.0)) {
      throw std::invalid_argument(
          "EuclideanClusters: the cloud spans more than 2^21 cells on an axis");
    }
    dims[a] = static_cast<uint64_t>(cells);
  }
  g.nx = dims[0], g.ny = dims[1], g.nz = dims[2];
  std::vector<uint64_t> keys(n);
  std::vector<uint64_t> part_max(parts, 0);
  ParallelFor(jobs, n, [&](size_t b, size_t e) {
    uint64_t m = 0;
    for (size_t i = b; i < e; ++i) {
      const Point3& p = points[i];
      const uint64_t k =
          (CellIndex(p.x, lo[0], inv, g.nx) * g.ny + CellIndex(p.y, lo[1], inv, g.ny)) * g.nz +
          CellIndex(p.z, lo[2], inv, g.nz);
      keys[i] = k;
      m = std::max(m, k);
    }
    part_max[b / chunk] = m;
  });
  const uint64_t max_key = *std::max_element(part_max.begin(), part_max.end());
  g.order.resize(n);
  std::iota(g.order.begin(), g.order.end(), 0u);
  RadixSort(keys, max_key, jobs, &g.order);
  g.x.resize(n), g.y.resize(n), g.z.resize(n);
  ParallelFor(jobs, n, [&](size_t b, size_t e) {
    for (size_t j = b; j < e; ++j) {
      const uint32_t i = g.order[j];
      g.x[j] = static_cast<double>(points[i].x), g.y[j] = static_cast<double>(points[i].y),
      g.z[j] = static_cast<double>(points[i].z);
    }
  });
  std::vector<uint64_t> cell_x, cell_y, cell_z;
  for (size_t j = 0; j < n; ++j) {
    const uint32_t i = g.order[j];
    if (j == 0 || keys[i] != g.key.back()) {
      g.key.push_back(keys[i]);
      g.start.push_back(static_cast<uint32_t>(j));
      cell_x.push_back(CellIndex(points[i].x, lo[0], inv, g.nx));
      cell_y.push_back(CellIndex(points[i].y, lo[1], inv, g.ny));
      cell_z.push_back(CellIndex(points[i].z, lo[2], inv, g.nz));
    }
  }
  g.start.push_back(static_cast<uint32_t>(n));
  g.box.resize(g.cells());
  g.coord.resize(g.cells());
  // A dense index of the cells when it is small (it then stays in cache) or
  // at least one position in eight is occupied: neighbours are then found by
  // address. Otherwise (a large, sparse box: a whole scene's crop) by a
  // forward-moving search of the sorted keys, which reads memory in order.
  const uint64_t positions = g.nx * g.ny * g.nz;
  const bool dense =
      positions <= (uint64_t{1} << 18) || positions <= 8 * static_cast<uint64_t>(g.cells());
  if (dense) g.dense.assign(positions, -1);
  ParallelFor(jobs, g.cells(), [&](size_t cb, size_t ce) {
    for (size_t c = cb; c < ce; ++c) {
      g.coord[c] = {static_cast<int32_t>(cell_x[c]), static_cast<int32_t>(cell_y[c]),
                    static_cast<int32_t>(cell_z[c])};
      if (dense) g.dense[g.key[c]] = static_cast<int32_t>(c);
      std::array<double, 6> b = {INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
      for (uint32_t j = g.start[c]; j < g.start[c + 1]; ++j) {
        b[0] = std::min(b[0], g.x[j]), b[3] = std::max(b[3], g.x[j]);
        b[1] = std::min(b[1], g.y[j]), b[4] = std::max(b[4], g.y[j]);
        b[2] = std::min(b[2], g.z[j]), b[5] = std::max(b[5], g.z[j]);
      }
      g.box[c] = b;
    }
  });
  return g;
}

uint32_t Find(std::vector<uint32_t>& parent, uint32_t c) {
  while (parent[c] != c) {
    parent[c] = parent[parent[c]];  // path halving
    c = parent[c];
  }
  return c;
}

void Union(std::vector<uint32_t>& parent, uint32_t a, uint32_t b) {
  a = Find(parent, a), b = Find(parent, b);
  if (a == b) return;
  // The smaller index becomes the root: deterministic, and inside a slab
  // both are in the slab.
  if (a < b)
    parent[b] = a;
  else
    parent[a] = b;
}

double BoxGap2(const std::array<double, 6>& a, const std::array<double, 6>& b) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double gap = std::max({0.0, b[k] - a[k + 3], a[k] - b[k + 3]});
    d2 += gap * gap;
  }
  return d2;
}

// True when some point of cell a is closer than t to some point of cell b.
bool CellsTouch(const Grid& g, uint32_t a, uint32_t b, double t2) {
  const auto& bb = g.box[b];
  for (uint32_t i = g.start[a]; i < g.start[a + 1]; ++i) {
    const double px = g.x[i], py = g.y[i], pz = g.z[i];
    const double gx = std::max({0.0, bb[0] - px, px - bb[3]});
    const double gy = std::max({0.0, bb[1] - py, py - bb[4]});
    const double gz = std::max({0.0, bb[2] - pz, pz - bb[5]});
    if (gx * gx + gy * gy + gz * gz >= t2) continue;
    for (uint32_t j = g.start[b]; j < g.start[b + 1]; ++j) {
      const double dx = px - g.x[j], dy = py - g.y[j], dz = pz - g.z[j];
      if (dx * dx + dy * dy + dz * dz < t2) return true;
    }
  }
  return false;
}

// A column of neighbour cells: (dx, dy) and the dz range.
struct Column {
  int dx, dy, dz_lo, dz_hi;
};

// The forward half of the 116 neighbour offsets, as 13 columns.
constexpr std::array<Column, 13> kForward = {{
    {0, 0, 1, 2},
    {0, 1, -2, 2},
    {0, 2, -2, 2},
    {1, -2, -2, 2},
    {1, -1, -2, 2},
    {1, 0, -2, 2},
    {1, 1, -2, 2},
    {1, 2, -2, 2},
    {2, -2, -1, 1},
    {2, -1, -2, 2},
    {2, 0, -2, 2},
    {2, 1, -2, 2},
    {2, 2, -1, 1},
}};

// Cell c and its neighbour d (d > c): joined when a pair of their points
// is closer than t; deferred when d lies at or beyond `limit` (another slab).
// *root is c's root, kept up to date.
inline void Consider(const Grid& g, uint32_t c, uint32_t d, uint32_t limit, double t2,
                     std::vector<uint32_t>& parent,
                     std::vector<std::pair<uint32_t, uint32_t>>* deferred, uint32_t* root) {
  if (d >= limit) {
    if (BoxGap2(g.box[c], g.box[d]) < t2) deferred->emplace_back(c, d);
    return;
  }
  const uint32_t rd = Find(parent, d);
  if (*root == rd) return;
  if (BoxGap2(g.box[c], g.box[d]) >= t2) return;
  if (CellsTouch(g, c, d, t2)) {
    parent[std::max(*root, rd)] = std::min(*root, rd);  // as Union: the smaller index is the root
    *root = std::min(*root, rd);
  }
}

// The 58 forward neighbour offsets (the 13 columns, one by one).
struct Offset {
  int dx, dy, dz;
};
constexpr std::array<Offset, 58> ForwardOffsets() {
  std::array<Offset, 58> out{};
  size_t n = 0;
  for (const Column& col : kForward) {
    for (int dz = col.dz_lo; dz <= col.dz_hi; ++dz) out[n++] = {col.dx, col.dy, dz};
  }
  return out;
}
constexpr std::array<Offset, 58> kForwardOffsets = ForwardOffsets();

// Joins the cells [begin, end) with their forward neighbours. Pairs whose
// neighbour lies at or beyond `limit` go to *deferred instead.
void JoinRange(const Grid& g, uint32_t begin, uint32_t end, uint32_t limit, double t2,
               std::vector<uint32_t>& parent,
               std::vector<std::pair<uint32_t, uint32_t>>* deferred) {
  const int64_t nx = static_cast<int64_t>(g.nx), ny = static_cast<int64_t>(g.ny),
                nz = static_cast<int64_t>(g.nz);
  if (!g.dense.empty()) {
    std::array<int64_t, kForwardOffsets.size()> linear;
    for (size_t k = 0; k < linear.size(); ++k) {
      linear[k] = (kForwardOffsets[k].dx * ny + kForwardOffsets[k].dy) * nz + kForwardOffsets[k].dz;
    }
    std::array<int32_t, kForwardOffsets.size()> found;
    for (uint32_t c = begin; c < end; ++c) {
      const auto [ix, iy, iz] = g.coord[c];
      const int64_t key = static_cast<int64_t>(g.key[c]);
      // Gather the occupied neighbours without a branch per offset; cells
      // at the grid's faces check bounds.
      size_t n = 0;
      if (ix + 2 < nx && iy >= 2 && iy + 2 < ny && iz >= 2 && iz + 2 < nz) {
        const int32_t* at = g.dense.data() + key;
        for (size_t k = 0; k < linear.size(); ++k) {
          const int32_t d = at[linear[k]];
          found[n] = d;
          n += d >= 0;
        }
      } else {
        for (size_t k = 0; k < linear.size(); ++k) {
          const Offset& o = kForwardOffsets[k];
          const int64_t jx = ix + o.dx, jy = iy + o.dy, jz = iz + o.dz;
          if (jx >= nx || jy < 0 || jy >= ny || jz < 0 || jz >= nz) continue;
          const int32_t d = g.dense[static_cast<size_t>(key + linear[k])];
          found[n] = d;
          n += d >= 0;
        }
      }
      uint32_t root = Find(parent, c);
      for (size_t k = 0; k < n; ++k)
        Consider(g, c, static_cast<uint32_t>(found[k]), limit, t2, parent, deferred, &root);
    }
    return;
  }
  const uint32_t cells = static_cast<uint32_t>(g.cells());
  std::array<uint32_t, kForward.size()> cursor;
  cursor.fill(begin);
  for (uint32_t c = begin; c < end; ++c) {
    const int64_t ix = g.coord[c][0], iy = g.coord[c][1], iz = g.coord[c][2];
    for (size_t k = 0; k < kForward.size(); ++k) {
      const Column& col = kForward[k];
      const int64_t jx = ix + col.dx, jy = iy + col.dy;
      if (jx >= nx || jy < 0 || jy >= ny) continue;
      const int64_t z_lo = std::max<int64_t>(0, iz + col.dz_lo);
      const int64_t z_hi = std::min<int64_t>(nz - 1, iz + col.dz_hi);
      if (z_lo > z_hi) continue;
      const uint64_t base = (static_cast<uint64_t>(jx) * g.ny + static_cast<uint64_t>(jy)) * g.nz;
      const uint64_t k_lo = base + static_cast<uint64_t>(z_lo),
                     k_hi = base + static_cast<uint64_t>(z_hi);
      uint32_t& p = cursor[k];
      while (p < cells && g.key[p] < k_lo) ++p;
      uint32_t root = Find(parent, c);
      for (uint32_t d = p; d < cells && g.key[d] <= k_hi; ++d)
        Consider(g, c, d, limit, t2, parent, deferred, &root);
    }
  }
}

}  // namespace

Clustering EuclideanClusters(const std::vector<Point3>& points, const ClusterOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw std::invalid_argument("EuclideanClusters: " + error);
  if (points.size() >= std::numeric_limits<uint32_t>::max()) {
    throw std::invalid_argument("EuclideanClusters: too many points");
  }
  Clustering out;
  if (points.empty()) return out;
  const double t = options.tolerance_m;
  const double t2 = t * t;
  // Any two points of a cell of side s are closer than s√3 < t.
  const double side = t / std::sqrt(3.0) * (1.0 - 1e-9);
  const Grid g = BuildGrid(points, side, options.jobs);
  const uint32_t cells = static_cast<uint32_t>(g.cells());
  out.cells = cells;
  std::vector<uint32_t> parent(cells);
  std::iota(parent.begin(), parent.end(), 0u);

  // Slabs: contiguous cell ranges starting at an x layer, about equal in points.
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(cells / 64) + 1));
  std::vector<uint32_t> bounds = {0};
  const uint64_t nyz = g.ny * g.nz;
  for (int k = 1; k < jobs; ++k) {
    const uint32_t target = static_cast<uint32_t>(points.size() * static_cast<uint64_t>(k) / jobs);
    uint32_t c =
        static_cast<uint32_t>(std::upper_bound(g.start.begin(), g.start.end() - 1, target) -
                              g.start.begin()) -
        1;
    // Move to the first cell of its x layer.
    const uint64_t layer = g.key[c] / nyz;
    c = static_cast<uint32_t>(std::lower_bound(g.key.begin(), g.key.end(), layer * nyz) -
                              g.key.begin());
    if (c > bounds.back()) bounds.push_back(c);
  }
  bounds.push_back(cells);
  const size_t slabs = bounds.size() - 1;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> deferred(slabs);
  if (slabs == 1) {
    JoinRange(g, 0, cells, cells, t2, parent, &deferred[0]);
  } else {
    std::vector<std::thread> threads;
    for (size_t s = 0; s < slabs; ++s) {
      threads.emplace_back([&, s] {
        JoinRange(g, bounds[s], bounds[s + 1], bounds[s + 1], t2, parent, &deferred[s]);
      });
    }
    for (auto& th : threads) th.join();
    for (const auto& pairs : deferred) {
      for (const auto& [c, d] : pairs) {
        if (Find(parent, c) == Find(parent, d)) continue;
        if (CellsTouch(g, c, d, t2)) Union(parent, c, d);
      }
    }
  }

  // Components: sizes, then the kept ones as clusters in order of their smallest index.
  std::vector<uint32_t> root(cells);
  std::vector<size_t> size(cells, 0);
  for (uint32_t c = 0; c < cells; ++c) {
    root[c] = Find(parent, c);
    size[root[c]] += g.start[c + 1] - g.start[c];
  }
  std::vector<uint32_t> cell_of(points.size());
  ParallelFor(points.size() < kParallelBuildPoints ? 1 : options.jobs, cells,
              [&](size_t cb, size_t ce) {
                for (size_t c = cb; c < ce; ++c) {
                  for (uint32_t j = g.start[c]; j < g.start[c + 1]; ++j)
                    cell_of[g.order[j]] = static_cast<uint32_t>(c);
                }
              });
  constexpr uint32_t kUnassigned = std::numeric_limits<uint32_t>::max();
  constexpr uint32_t kDropped = kUnassigned - 1;
  std::vector<uint32_t> cluster_of_root(cells, kUnassigned);
  for (uint32_t i = 0; i < points.size(); ++i) {
    const uint32_t r = root[cell_of[i]];
    uint32_t& k = cluster_of_root[r];
    if (k == kUnassigned) {
      if (size[r] < options.min_points) {
        k = kDropped;
        ++out.too_small;
      } else if (size[r] > options.max_points) {
        k = kDropped;
        ++out.too_large;
      } else {
        k = static_cast<uint32_t>(out.clusters.size());
        out.clusters.emplace_back();
        out.clusters.back().reserve(size[r]);
      }
    }
    if (k != kDropped) out.clusters[k].push_back(i);
  }
  return out;
}

}  // namespace stemcut::localize
