#include "stemcut/localize/accuracy.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"

namespace stemcut::localize {

std::string TruthJson(const SceneTruth& truth) {
  nlohmann::ordered_json j;
  j["schema"] = "stemcut.scene_truth/1";
  j["lighting"] = truth.lighting;
  j["seed"] = truth.seed;
  nlohmann::ordered_json fruit = nlohmann::ordered_json::array();
  for (const TruthFruit& f : truth.fruit) {
    fruit.push_back({{"centre_m", {f.centre_m.x(), f.centre_m.y(), f.centre_m.z()}},
                     {"semi_axes_m", {f.semi_axes_m.x(), f.semi_axes_m.y(), f.semi_axes_m.z()}},
                     {"ripe", f.ripe},
                     {"visible_pixels", f.visible_pixels}});
  }
  j["fruit"] = fruit;
  return j.dump(2) + "\n";
}

SceneTruth ReadTruth(const std::string& path) {
  SceneTruth t;
  const nlohmann::json j = ReadJsonFile(path);  // syntax errors name the line and column
  try {
    if (j.at("schema").get<std::string>() != "stemcut.scene_truth/1") {
      throw InputError(InFile(path), "expected schema stemcut.scene_truth/1");
    }
    t.lighting = j.at("lighting").get<std::string>();
    t.seed = j.at("seed").get<uint64_t>();
    for (const auto& f : j.at("fruit")) {
      TruthFruit fruit;
      const auto c = f.at("centre_m").get<std::vector<double>>();
      const auto a = f.at("semi_axes_m").get<std::vector<double>>();
      if (c.size() != 3 || a.size() != 3)
        throw InputError(InFile(path), "centre_m and semi_axes_m need 3 numbers");
      fruit.centre_m = Eigen::Vector3d(c[0], c[1], c[2]);
      fruit.semi_axes_m = Eigen::Vector3d(a[0], a[1], a[2]);
      fruit.ripe = f.at("ripe").get<bool>();
      fruit.visible_pixels = f.at("visible_pixels").get<std::vector<size_t>>();
      t.fruit.push_back(fruit);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(InFile(path), std::string("expected a scene truth file (") + e.what() + ")");
  }
  return t;
}

SceneScore ScoreScene(const SceneTruth& truth, const LocalizeResult& result, double gate_mm) {
  SceneScore s;
  s.lighting = truth.lighting;
  s.clusters = result.clusters.size();
  struct Pair {
    double d;
    size_t fruit, cluster;
  };
  std::vector<Pair> pairs;
  for (size_t f = 0; f < truth.fruit.size(); ++f) {
    if (!truth.fruit[f].ripe) continue;
    ++s.ripe;
    for (size_t c = 0; c < result.clusters.size(); ++c) {
      const double d = 1000.0 * (result.clusters[c].centre_m - truth.fruit[f].centre_m).norm();
      if (d <= gate_mm) pairs.push_back({d, f, c});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.d != b.d) return a.d < b.d;
    return a.fruit != b.fruit ? a.fruit < b.fruit : a.cluster < b.cluster;
  });
  std::vector<bool> fruit_used(truth.fruit.size()), cluster_used(result.clusters.size());
  for (const Pair& p : pairs) {
    if (fruit_used[p.fruit] || cluster_used[p.cluster]) continue;
    fruit_used[p.fruit] = cluster_used[p.cluster] = true;
    ++s.true_positives;
    s.centre_error_mm.push_back(p.d);
    const FruitCluster& c = result.clusters[p.cluster];
    s.box_centre_error_mm.push_back(
        1000.0 * ((c.box_min_m + c.box_max_m) / 2.0 - truth.fruit[p.fruit].centre_m).norm());
  }
  s.false_negatives = s.ripe - s.true_positives;
  s.false_positives = s.clusters - s.true_positives;
  return s;
}

namespace {

AccuracySummary Combine(const std::string& group, const std::vector<const SceneScore*>& scores) {
  AccuracySummary a;
  a.group = group;
  std::vector<double> errors, box_errors;
  for (const SceneScore* s : scores) {
    ++a.scenes;
    a.ripe += s->ripe;
    a.true_positives += s->true_positives;
    a.false_positives += s->false_positives;
    a.false_negatives += s->false_negatives;
    errors.insert(errors.end(), s->centre_error_mm.begin(), s->centre_error_mm.end());
    box_errors.insert(box_errors.end(), s->box_centre_error_mm.begin(),
                      s->box_centre_error_mm.end());
  }
  a.recall = a.ripe ? static_cast<double>(a.true_positives) / static_cast<double>(a.ripe) : 1.0;
  const size_t detections = a.true_positives + a.false_positives;
  a.precision =
      detections ? static_cast<double>(a.true_positives) / static_cast<double>(detections) : 1.0;
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    double sum = 0.0;
    for (double e : errors) sum += e;
    a.centre_error_mean_mm = sum / static_cast<double>(errors.size());
    a.centre_error_p95_mm =
        errors[static_cast<size_t>(std::ceil(0.95 * static_cast<double>(errors.size()))) - 1];
    a.centre_error_max_mm = errors.back();
    double box_sum = 0.0;
    for (double e : box_errors) box_sum += e;
    a.box_centre_error_mean_mm = box_sum / static_cast<double>(box_errors.size());
    a.box_centre_error_max_mm = *std::max_element(box_errors.begin(), box_errors.end());
  }
  return a;
}

}  // namespace

std::vector<AccuracySummary> Summarize(const std::vector<SceneScore>& scores) {
  std::vector<std::string> groups;
  for (const SceneScore& s : scores) {
    if (std::find(groups.begin(), groups.end(), s.lighting) == groups.end())
      groups.push_back(s.lighting);
  }
  std::vector<AccuracySummary> out;
  std::vector<const SceneScore*> all;
  for (const SceneScore& s : scores) all.push_back(&s);
  for (const std::string& g : groups) {
    std::vector<const SceneScore*> members;
    for (const SceneScore& s : scores) {
      if (s.lighting == g) members.push_back(&s);
    }
    out.push_back(Combine(g, members));
  }
  out.push_back(Combine("all", all));
  return out;
}

OutputTable AccuracyTable(const std::vector<AccuracySummary>& summaries) {
  OutputTable t;
  t.columns = {"lighting",
               "scenes",
               "ripe",
               "true_positives",
               "false_positives",
               "false_negatives",
               "recall",
               "precision",
               "centre_error_mean_mm",
               "centre_error_p95_mm",
               "centre_error_max_mm",
               "box_centre_error_mean_mm",
               "box_centre_error_max_mm"};
  for (const AccuracySummary& a : summaries) {
    t.AddRow({a.group, static_cast<long long>(a.scenes), static_cast<long long>(a.ripe),
              static_cast<long long>(a.true_positives), static_cast<long long>(a.false_positives),
              static_cast<long long>(a.false_negatives), a.recall, a.precision,
              a.centre_error_mean_mm, a.centre_error_p95_mm, a.centre_error_max_mm,
              a.box_centre_error_mean_mm, a.box_centre_error_max_mm});
  }
  return t;
}

}  // namespace stemcut::localize
