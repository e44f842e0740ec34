// `stemcut sim`: a scene run through the controller (the same Machine the
// firmware runs) against the plant model, with a fault injected or not.
#pragma once

#include <string>
#include <vector>

#include "stemcut/core/output_table.h"
#include "stemcut/params/schema.h"
#include "stemcut/plant/harvest.h"
#include "stemcut/sim/scene.h"

namespace stemcut::sim {

struct SimOptions {
  params::ParamSet params{};    // the parameter set the controller runs
  std::string params_label;     // for tables: where it came from
  controller::Options overlap;  // motion overlaps
  plant::FaultSpec fault;       // an injected fault
  // The targets the controller is sent, e.g. from `stemcut localize`
  // (empty: the scene's fruit positions). The plant cuts each stem where
  // the scene says it hangs, so a target a few mm off still harvests and
  // one that misses does not.
  std::vector<controller::Target> targets;
  std::string targets_label;  // where they came from
};

struct SimResult {
  SimOptions options;
  std::vector<double> stem_diameter_mm;
  std::vector<double> drawn_cut_s;  // each fruit's cut time (the stem's need)
  plant::HarvestResult harvest;
  // Over the fruit harvested:
  double mean_cycle_s = 0.0;
  double mean_cut_s = 0.0;
  double mean_on_time_s = 0.0;
  double total_s = 0.0;  // first move to the end of the run
  // Safety, checked on every tick of the run: a violation names its tick.
  bool invariants_held = true;
  std::string violation;

  std::string BriefReport() const;
};

// The plant's inputs for a run: the fruit with their drawn cut times (the
// same normal draws for every parameter set, so runs compare fruit for
// fruit) and the plant constants, with the parameter set's trapper angle.
struct PreparedRun {
  std::vector<plant::Fruit> fruit;
  plant::Config config;
};
PreparedRun Prepare(const Scene& scene, const params::ParamSet& params);

// The run as the firmware's emulation build takes it: a C++ header with the
// fruit, the plant constants, the parameter blob to program into flash and
// the overlaps.
std::string FirmwareSceneHeader(const Scene& scene, const SimOptions& options);

// The firmware-format report lines of a run (plant::FormatCycle, FormatSummary).
std::string ReportLines(const SimResult& result);

// Runs the scene once.
SimResult Simulate(const Scene& scene, const SimOptions& options);

// Per fruit: the target whose cycle cut it, cycle, cut, laser on-time, outcome.
OutputTable CycleTable(const SimResult& result);

// The scene's params against a candidate set (`candidate_params_path`, or
// the scene's tuned_params when it is empty), each with and without the
// motion overlaps, side by side. Cut times come from the scene's cut_time
// model for every set (the same draws).
struct Comparison {
  std::vector<SimResult> runs;
};
Comparison Compare(const Scene& scene, const std::string& candidate_params_path = "");
OutputTable ComparisonTable(const Comparison& comparison);

}  // namespace stemcut::sim
