// Localization and clustering speed, side by side in one run (bench/localize_vs_pcl.sh).
//
// The scene: the shipped 11-fruit demo row (data/sim/scene.yaml's fruit,
// copied below) rendered by synth::RenderRgbdScene as two 1280 × 720 RGB-D
// frames from the default rig. Timed, each as the median of repeated runs:
//   1. localize::Localize on the two frames (the pixel-grid pass) and on the
//      same data as two organised clouds (the point-by-point pass), jobs 1;
//      the PNG decoding of the two frames, separately;
//   2. the Euclidean clustering of the merged red cloud (the fruit) and of
//      the whole workspace crop (table, leaves, stems, fruit: a cloud as
//      large as a full-resolution crop gets), by
//        - localize::EuclideanClusters (grid + union-find), jobs 1 and 2;
//        - an exact k-d tree version: nanoflann radius search per point +
//          union-find (the other structure the issue allowed);
//        - pcl::EuclideanClusterExtraction with its default search
//          (pcl::search::KdTree, sorted results).
// Every partition is compared with the grid's; any difference is reported
// and the program exits 1.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nanoflann.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "stemcut/localize/cloud_io.h"
#include "stemcut/localize/cluster.h"
#include "stemcut/localize/localize.h"
#include "stemcut/synth/rgbd_scene.h"

namespace {

using namespace stemcut;
using Clock = std::chrono::steady_clock;
using Partition = std::vector<std::vector<uint32_t>>;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
}

// Median wall time of `runs` calls, ms.
double TimeMs(int runs, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
  }
  return Median(t);
}

Partition Normalised(Partition p) {
  for (auto& c : p) std::sort(c.begin(), c.end());
  std::sort(p.begin(), p.end());
  return p;
}

// ---- exact clustering over nanoflann's k-d tree: every radius neighbour joined by union-find.
struct CloudAdaptor {
  const std::vector<localize::Point3>& pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const {
    return dim == 0 ? pts[i].x : dim == 1 ? pts[i].y : pts[i].z;
  }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};

uint32_t Find(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

Partition NanoflannClusters(const std::vector<localize::Point3>& pts, double t, size_t min_pts,
                            size_t max_pts) {
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                          CloudAdaptor, 3, uint32_t>;
  CloudAdaptor adaptor{pts};
  Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<uint32_t> parent(pts.size());
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<std::pair<uint32_t, float>> found;
  const nanoflann::SearchParams params(32, 0.0f, false);
  const float r2 = static_cast<float>(t * t);
  for (uint32_t i = 0; i < pts.size(); ++i) {
    const float q[3] = {pts[i].x, pts[i].y, pts[i].z};
    found.clear();
    tree.radiusSearch(q, r2, found, params);
    for (const auto& [j, d] : found) {
      const uint32_t a = Find(parent, i), b = Find(parent, j);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::vector<std::vector<uint32_t>> by_root(pts.size());
  for (uint32_t i = 0; i < pts.size(); ++i) by_root[Find(parent, i)].push_back(i);
  Partition out;
  for (auto& c : by_root) {
    if (!c.empty() && c.size() >= min_pts && c.size() <= max_pts) out.push_back(std::move(c));
  }
  return out;
}

Partition PclClusters(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, double t, size_t min_pts,
                      size_t max_pts) {
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(
      new pcl::search::KdTree<pcl::PointXYZ>);  // sorted: the default
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(t);
  ec.setMinClusterSize(static_cast<int>(min_pts));
  ec.setMaxClusterSize(static_cast<int>(std::min<size_t>(max_pts, 2147483647)));
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  Partition out;
  for (const auto& c : found) out.emplace_back(c.indices.begin(), c.indices.end());
  return out;
}

struct CaseResult {
  size_t points = 0, clusters = 0;
  double grid_ms = 0, grid2_ms = 0, nanoflann_ms = 0, pcl_ms = 0;
  bool nanoflann_same = false, pcl_same = false, jobs_same = false;
};

CaseResult ClusterCase(const char* name, const std::vector<localize::Point3>& pts, double t,
                       size_t min_pts, size_t max_pts, int runs, int pcl_runs) {
  CaseResult r;
  r.points = pts.size();
  localize::ClusterOptions o;
  o.tolerance_m = t, o.min_points = min_pts, o.max_points = max_pts;
  localize::ClusterOptions o2 = o;
  o2.jobs = 2;
  const Partition grid = Normalised(localize::EuclideanClusters(pts, o).clusters);
  r.clusters = grid.size();
  r.jobs_same = Normalised(localize::EuclideanClusters(pts, o2).clusters) == grid;
  r.grid_ms = TimeMs(runs, [&] { localize::EuclideanClusters(pts, o); });
  r.grid2_ms = TimeMs(runs, [&] { localize::EuclideanClusters(pts, o2); });
  r.nanoflann_same = Normalised(NanoflannClusters(pts, t, min_pts, max_pts)) == grid;
  r.nanoflann_ms =
      TimeMs(std::max(1, runs / 4), [&] { NanoflannClusters(pts, t, min_pts, max_pts); });
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : pts) cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  Partition pcl_partition;
  r.pcl_ms = TimeMs(pcl_runs, [&] { pcl_partition = PclClusters(cloud, t, min_pts, max_pts); });
  r.pcl_same = Normalised(pcl_partition) == grid;
  std::printf("| %s | %zu | %zu | %.3f | %.3f | %.2f | %.1f | **%.0f×** | %s |\n", name, r.points,
              r.clusters, r.grid_ms, r.grid2_ms, r.nanoflann_ms, r.pcl_ms, r.pcl_ms / r.grid_ms,
              r.pcl_same && r.nanoflann_same && r.jobs_same ? "identical" : "DIFFERENT");
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 21;
  const int pcl_runs = argc > 2 ? std::atoi(argv[2]) : 3;
  // data/sim/scene.yaml's fruit (gantry mm).
  const float kFruit[11][4] = {{40, 150, 180, 218},  {78, 162, 172, 212},  {115, 147, 185, 221},
                               {152, 158, 176, 216}, {190, 151, 182, 219}, {231, 166, 170, 211},
                               {268, 149, 184, 220}, {307, 155, 179, 217}, {345, 160, 174, 213},
                               {384, 146, 186, 222}, {422, 157, 178, 216}};
  std::vector<controller::Target> targets;
  for (const auto& f : kFruit) targets.push_back({f[0], f[1], f[2], f[3]});
  const localize::Rig rig = synth::DefaultRig();
  synth::RgbdSceneOptions scene;
  scene.fruit = synth::FruitAtTargets(targets, rig);
  const synth::RenderedScene rendered = synth::RenderRgbdScene(scene, rig);

  std::vector<localize::CameraData> frames, clouds;
  for (const auto& f : rendered.frames) {
    frames.push_back({f});
    clouds.push_back({localize::FrameToCloud(f)});
  }
  const localize::LocalizeConfig config;
  localize::LocalizeOptions lo;
  localize::LocalizeOptions lo2 = lo;
  lo2.jobs = 2;
  const localize::LocalizeResult r = localize::Localize(frames, rig, config, lo);
  std::printf(
      "scene: 11-fruit demo row, 2 × %d×%d RGB-D, %zu red points, %zu clusters, %zu targets\n\n",
      scene.width, scene.height, r.red_points, r.clusters.size(), r.targets.size());
  const auto dir = std::filesystem::temp_directory_path() / "stemcut_localize_bench";
  std::filesystem::create_directories(dir);
  std::vector<std::string> yamls;
  for (size_t k = 0; k < rendered.frames.size(); ++k) {
    yamls.push_back(localize::WriteRgbd(rendered.frames[k], dir.string(), rig.cameras[k].name));
  }
  std::printf("| stage | median (ms) |\n|---|---|\n");
  std::printf("| Localize, two RGB-D frames (pixel grid), -j 1 | %.3f |\n",
              TimeMs(runs, [&] { localize::Localize(frames, rig, config, lo); }));
  std::printf("| Localize, two RGB-D frames (pixel grid), -j 2 | %.3f |\n",
              TimeMs(runs, [&] { localize::Localize(frames, rig, config, lo2); }));
  std::printf("| Localize, the same as two organised clouds (point by point), -j 1 | %.3f |\n",
              TimeMs(runs, [&] { localize::Localize(clouds, rig, config, lo); }));
  std::printf("| reading the two frames (PNG decode, camera YAML) | %.3f |\n\n",
              TimeMs(std::max(3, runs / 4), [&] {
                for (const auto& y : yamls) localize::ReadCamera(y);
              }));
  // Same answer from both passes.
  const localize::LocalizeResult rc = localize::Localize(clouds, rig, config, lo);
  bool same = rc.targets.size() == r.targets.size();
  for (size_t k = 0; same && k < r.targets.size(); ++k) {
    same =
        rc.targets[k].x_mm == r.targets[k].x_mm && rc.targets[k].z_top_mm == r.targets[k].z_top_mm;
  }
  std::printf("pixel-grid and point-by-point passes give the same targets: %s\n\n",
              same ? "yes" : "NO");

  // The clouds to cluster.
  localize::LocalizeOptions keep = lo;
  keep.keep_points = true;
  const localize::LocalizeResult kept = localize::Localize(frames, rig, config, keep);
  std::vector<localize::Point3> red, crop;
  for (const auto& k : kept.kept) {
    for (const auto& p : k.red) red.push_back({p.x, p.y, p.z});
    for (const auto& p : k.workspace) crop.push_back({p.x, p.y, p.z});
  }
  std::printf(
      "| cloud | points | clusters | grid -j 1 (ms) | grid -j 2 (ms) | nanoflann k-d tree + "
      "union-find (ms) | PCL EuclideanClusterExtraction (ms) | PCL / grid -j 1 | partitions "
      "|\n|---|---|---|---|---|---|---|---|---|\n");
  const CaseResult a =
      ClusterCase("merged red points (the fruit)", red, config.cluster_tolerance_m,
                  config.cluster_min_points, config.cluster_max_points, runs, pcl_runs);
  const CaseResult b =
      ClusterCase("whole workspace crop, both cameras", crop, config.cluster_tolerance_m, 1,
                  std::numeric_limits<size_t>::max(), std::max(3, runs / 4), std::min(pcl_runs, 3));
  const bool ok = same && a.pcl_same && a.nanoflann_same && a.jobs_same && b.pcl_same &&
                  b.nanoflann_same && b.jobs_same;
  std::printf("\n%s\n", ok ? "all partitions identical" : "PARTITIONS DIFFER");
  return ok ? 0 : 1;
}
