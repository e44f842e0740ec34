// Accuracy of the localization on scenes with a known truth (the synthetic
// RGB-D scenes of `stemcut synth scene`, whose truth.json lists every fruit).
//
// Matching: each ripe fruit is matched to the nearest unmatched cluster
// whose centre lies within `gate_mm` of the fruit's centre (greedy, closest
// pairs first). A matched ripe fruit is a true positive; a ripe fruit left
// over a false negative; a cluster left over (an unripe fruit, a leaf, two
// clusters for one fruit) a false positive. The centre error is the 3-D
// distance between the cluster's centre (the one the controller is given)
// and the fruit's, mm; the box-centre error is the same for the bounding
// box's centre.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "stemcut/core/output_table.h"
#include "stemcut/localize/localize.h"

namespace stemcut::localize {

struct TruthFruit {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();     // base frame
  Eigen::Vector3d semi_axes_m = Eigen::Vector3d::Zero();  // along base x, y, z
  bool ripe = true;
  std::vector<size_t> visible_pixels;  // per camera, of its red body
};

struct SceneTruth {
  std::string lighting;  // the lighting preset's name
  uint64_t seed = 0;
  std::vector<TruthFruit> fruit;
};

std::string TruthJson(const SceneTruth& truth);
SceneTruth ReadTruth(const std::string& path);

struct SceneScore {
  std::string name;  // the scene (its directory)
  std::string lighting;
  size_t ripe = 0;  // ripe fruit in the truth
  size_t clusters = 0;
  size_t true_positives = 0, false_positives = 0, false_negatives = 0;
  std::vector<double> centre_error_mm;      // per true positive
  std::vector<double> box_centre_error_mm;  // per true positive
};

SceneScore ScoreScene(const SceneTruth& truth, const LocalizeResult& result, double gate_mm = 15.0);

struct AccuracySummary {
  std::string group;  // a lighting preset, or "all"
  size_t scenes = 0, ripe = 0, true_positives = 0, false_positives = 0, false_negatives = 0;
  double recall = 0.0, precision = 0.0;
  double centre_error_mean_mm = 0.0, centre_error_p95_mm = 0.0, centre_error_max_mm = 0.0;
  double box_centre_error_mean_mm = 0.0, box_centre_error_max_mm = 0.0;
};

// Per lighting preset (in order of first appearance), then "all".
std::vector<AccuracySummary> Summarize(const std::vector<SceneScore>& scores);
OutputTable AccuracyTable(const std::vector<AccuracySummary>& summaries);

}  // namespace stemcut::localize
