#include "stemcut/sim/simulate.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "stemcut/controller/machine.h"
#include "stemcut/controller/param_store.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/core/random.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/plant/sim_hal.h"

namespace stemcut::sim {

using controller::Alarm;
using controller::State;

namespace {

std::string Outcome(const plant::CycleRecord& r) {
  if (r.harvested) return "harvested";
  if (r.alarm != Alarm::kNone) {
    return fmt::format("alarm {} ({})", static_cast<int>(r.alarm), controller::ToString(r.alarm));
  }
  return r.cut ? "cut, not detected" : "not cut";
}

}  // namespace

PreparedRun Prepare(const Scene& scene, const params::ParamSet& params) {
  PreparedRun run;
  Random rng(scene.seed);
  const double sd = scene.cut_time.log_sd;
  for (const SceneFruit& f : scene.fruit) {
    const double z = rng.Normal();
    const double median = scene.cut_time.MedianS(f.stem_diameter_mm, params.spot_diameter_mm);
    plant::Fruit pf;
    pf.target = f.target;
    pf.cut_time_s = static_cast<float>(median * std::exp(sd * z - 0.5 * sd * sd));
    run.fruit.push_back(pf);
  }
  run.config = scene.plant;
  run.config.trapper_closed_deg = params.trapper_closed_deg;
  return run;
}

namespace {

// A float as a C++ literal that reads back to the same bits.
std::string F(float v) {
  std::string s = fmt::format("{:.9g}", v);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

}  // namespace

std::string FirmwareSceneHeader(const Scene& scene, const SimOptions& options) {
  const PreparedRun run = Prepare(scene, options.params);
  const std::vector<uint8_t> blob = paramio::ParamsToBlob(options.params);
  const plant::Config& c = run.config;
  std::string h = fmt::format(
      "// The harvest run for the firmware's emulation build, written by\n"
      "// `stemcut sim --emit-header` from {} with {}.\n"
      "#pragma once\n\n#include <cstdint>\n\n#include \"stemcut/controller/controller.h\"\n"
      "#include \"stemcut/plant/plant.h\"\n\nnamespace stemcut::firmware::scene {{\n\n",
      scene.path, options.params_label);
  h += fmt::format("inline constexpr uint32_t kFruitCount = {};\n", run.fruit.size());
  h += "inline const plant::Fruit kFruit[kFruitCount] = {\n";
  for (const plant::Fruit& f : run.fruit) {
    h += fmt::format("    {{{{{}, {}, {}, {}}}, {}}},\n", F(f.target.x_mm), F(f.target.y_mm),
                     F(f.target.z_bottom_mm), F(f.target.z_top_mm), F(f.cut_time_s));
  }
  h += "};\n\ninline plant::Config PlantConfig() {\n  plant::Config c;\n";
  for (int a = 0; a < 3; ++a) {
    h +=
        fmt::format("  c.axes[{}] = {{{}, {}}};\n  c.start_mm[{}] = {};\n", a,
                    F(c.axes[a].max_speed_mm_s), F(c.axes[a].max_accel_mm_s2), a, F(c.start_mm[a]));
  }
  h += fmt::format(
      "  c.in_position_tolerance_mm = {};\n  c.lens_start_mm = {};\n  c.lens_min_mm = {};\n  "
      "c.lens_max_mm = {};\n"
      "  c.servo_speed_deg_s = {};\n  c.fall_height_mm = {};\n  c.fruit_length_mm = {};\n"
      "  c.trapper_capture_mm = {};\n  c.depth_capture_mm = {};\n  c.cut_clearance_mm = {};\n"
      "  c.stem_length_mm = {};\n  c.trapper_closed_deg = {};\n  return c;\n}}\n\n",
      F(c.in_position_tolerance_mm), F(c.lens_start_mm), F(c.lens_min_mm), F(c.lens_max_mm),
      F(c.servo_speed_deg_s), F(c.fall_height_mm), F(c.fruit_length_mm), F(c.trapper_capture_mm),
      F(c.depth_capture_mm), F(c.cut_clearance_mm), F(c.stem_length_mm), F(c.trapper_closed_deg));
  h += fmt::format("inline constexpr uint8_t kParamsBlob[{}] = {{", blob.size());
  for (size_t i = 0; i < blob.size(); ++i) {
    h += fmt::format("{}{}0x{:02x}", i ? "," : "", i % 12 ? " " : "\n    ", blob[i]);
  }
  h += "};\n\n";
  h += fmt::format("inline constexpr controller::Options kOptions = {{{}, {}}};\n\n",
                   options.overlap.rehome_lens_while_moving,
                   options.overlap.descend_while_traversing);
  h += "}  // namespace stemcut::firmware::scene\n";
  return h;
}

std::string ReportLines(const SimResult& result) {
  std::string out;
  controller::TextLine line;
  for (uint32_t i = 0; i < result.harvest.cycles; ++i) {
    line.Clear();
    plant::FormatCycle(i, result.harvest.records[i], &line);
    out += std::string(line.c_str()) + "\n";
  }
  line.Clear();
  plant::FormatSummary(result.harvest, static_cast<uint32_t>(result.drawn_cut_s.size()), &line);
  return out + line.c_str() + "\n";
}

SimResult Simulate(const Scene& scene, const SimOptions& options) {
  SimResult result;
  result.options = options;
  const params::Result valid = params::Validate(options.params);
  if (!valid.ok())
    throw InputError(InFile(options.params_label),
                     paramio::DescribeProblem(valid, &options.params));

  const bool own_targets = options.targets.empty();
  const size_t target_count = own_targets ? scene.fruit.size() : options.targets.size();
  if (target_count > plant::kMaxFruit) {
    throw InputError(
        InFile(options.targets_label),
        fmt::format("{} targets: the controller holds at most {}", target_count, plant::kMaxFruit));
  }
  for (size_t i = 0; i < target_count; ++i) {
    const controller::Target& t = own_targets ? scene.fruit[i].target : options.targets[i];
    if (!controller::TargetInTravel(t, options.params)) {
      const float* travel = controller::config::kGantryTravelMm;
      throw InputError(
          InFile(own_targets ? scene.path : options.targets_label),
          fmt::format("{}[{}]: its cycle would leave the gantry's travel (x 0–{} mm, y {}–{} mm, z "
                      "0–{} mm, with the approach {} mm below and {} mm above)",
                      own_targets ? "fruit" : "target", i, travel[0],
                      controller::config::kRetractMm, travel[1], travel[2],
                      options.params.approach_below_mm, options.params.approach_above_mm));
    }
  }
  const PreparedRun run = Prepare(scene, options.params);
  for (size_t i = 0; i < run.fruit.size(); ++i) {
    result.drawn_cut_s.push_back(static_cast<double>(run.fruit[i].cut_time_s));
    result.stem_diameter_mm.push_back(scene.fruit[i].stem_diameter_mm);
  }
  const std::vector<plant::Fruit>& fruit = run.fruit;
  const plant::Config& config = run.config;
  plant::Plant plant;
  plant.Reset(config, fruit.data(), static_cast<uint32_t>(fruit.size()), options.fault);

  // The parameters reach the controller as on the machine: stored in flash, loaded at boot.
  static constexpr size_t kSector = 1024;
  std::vector<uint8_t> storage(4 * kSector);
  plant::RamFlash flash(storage.data(), storage.size(), kSector);
  if (!controller::SaveParams(flash, options.params))
    throw std::logic_error("simulated flash refused the parameters");
  plant::SimHal hal(plant, flash);
  controller::Machine machine(hal, options.overlap);
  machine.Boot();
  if (machine.boot_params().fault)
    throw std::logic_error("simulated boot did not load the stored parameters");

  // The laser-safety rules (controller.h), checked every tick by the plant's
  // monitor from the pins and the commands the run takes.
  plant::SafetyMonitor monitor(options.params);
  plant::HarvestOptions harvest_options;
  harvest_options.monitor = &monitor;
  if (!own_targets) {
    harvest_options.targets = options.targets.data();
    harvest_options.target_count = static_cast<uint32_t>(options.targets.size());
  }
  result.harvest = plant::RunHarvest(machine, hal, plant, fruit.data(),
                                     static_cast<uint32_t>(fruit.size()), harvest_options);
  result.invariants_held = monitor.violations() == 0;
  if (!result.invariants_held) {
    result.violation =
        fmt::format("{} (t = {:.3f} s; {} ticks broke a rule)", monitor.first_violation(),
                    monitor.first_violation_ms() / 1000.0, monitor.violations());
  }

  const plant::HarvestResult& h = result.harvest;
  int n = 0;
  for (uint32_t i = 0; i < h.cycles; ++i) {
    const plant::CycleRecord& r = h.records[i];
    if (!r.harvested) continue;
    ++n;
    result.mean_cycle_s += (r.end_ms - r.start_ms) / 1000.0;
    result.mean_cut_s += static_cast<double>(r.cut_s);
    result.mean_on_time_s += r.laser_on_ms / 1000.0;
  }
  if (n > 0) {
    result.mean_cycle_s /= n;
    result.mean_cut_s /= n;
    result.mean_on_time_s /= n;
  }
  if (h.cycles > 0)
    result.total_s = (h.records[h.cycles - 1].end_ms - h.records[0].start_ms) / 1000.0;
  return result;
}

std::string SimResult::BriefReport() const {
  const plant::HarvestResult& h = harvest;
  std::string s = fmt::format("{}/{} harvested", h.harvested, drawn_cut_s.size());
  if (h.harvested > 0) {
    s += fmt::format(
        ", mean cycle {:.2f} s, mean cut {:.2f} s, mean laser on-time {:.2f} s, total {:.2f} s",
        mean_cycle_s, mean_cut_s, mean_on_time_s, total_s);
  }
  if (h.final_state == State::kAlarm) {
    s += fmt::format("; ended in alarm {} ({})", static_cast<int>(h.final_alarm),
                     controller::ToString(h.final_alarm));
  } else {
    s += fmt::format("; ended {}", controller::ToString(h.final_state));
  }
  s += h.laser_on_at_end ? ", LASER ON" : ", laser off";
  s += invariants_held ? "; safety invariants held on every tick"
                       : "; SAFETY VIOLATION: " + violation;
  return s;
}

OutputTable CycleTable(const SimResult& result) {
  OutputTable t;
  t.columns = {"fruit",   "target", "stem_diameter_mm", "stem_cut_time_s",
               "cycle_s", "cut_s",  "laser_on_s",       "outcome"};
  const plant::HarvestResult& h = result.harvest;
  const bool own_targets = result.options.targets.empty();
  for (size_t i = 0; i < result.drawn_cut_s.size(); ++i) {
    // The cycle that cut this fruit's stem; with the fruit's own targets,
    // else the fruit's own cycle (to show how it ended).
    int cycle = -1;
    for (uint32_t c = 0; c < h.cycles; ++c) {
      if (h.records[c].fruit == static_cast<int32_t>(i)) cycle = static_cast<int>(c);
    }
    if (cycle < 0 && own_targets && i < h.cycles) cycle = static_cast<int>(i);
    const long long fruit = static_cast<long long>(i + 1);
    if (cycle >= 0) {
      const plant::CycleRecord& r = h.records[cycle];
      t.AddRow({fruit, static_cast<long long>(cycle + 1), result.stem_diameter_mm[i],
                result.drawn_cut_s[i], (r.end_ms - r.start_ms) / 1000.0,
                static_cast<double>(r.cut_s), r.laser_on_ms / 1000.0, Outcome(r)});
    } else {
      t.AddRow({fruit, std::monostate{}, result.stem_diameter_mm[i], result.drawn_cut_s[i],
                std::monostate{}, std::monostate{}, std::monostate{},
                std::string(own_targets ? "not reached" : "not cut by any target")});
    }
  }
  return t;
}

Comparison Compare(const Scene& scene, const std::string& candidate_params_path) {
  const std::string candidate =
      candidate_params_path.empty() ? scene.tuned_params_path : candidate_params_path;
  if (candidate.empty()) {
    throw InputError(InFile(scene.path),
                     "--compare needs 'tuned_params' in the scene, or --params FILE");
  }
  Comparison c;
  const params::ParamSet baseline = paramio::ReadParamFile(scene.params_path);
  const params::ParamSet tuned = paramio::ReadParamFile(candidate);
  const controller::Options sequential;
  controller::Options overlapped;
  overlapped.rehome_lens_while_moving = true;
  overlapped.descend_while_traversing = true;
  for (const auto& [set, label] :
       {std::pair{baseline, scene.params_path}, std::pair{tuned, candidate}}) {
    for (const controller::Options& o : {sequential, overlapped}) {
      SimOptions options;
      options.params = set;
      options.params_label = label;
      options.overlap = o;
      c.runs.push_back(Simulate(scene, options));
    }
  }
  return c;
}

OutputTable ComparisonTable(const Comparison& comparison) {
  OutputTable t;
  t.columns = {"params",       "spot_diameter_mm", "overlaps", "harvested",
               "mean_cycle_s", "mean_cut_s",       "total_s",  "saving_pct"};
  const double base = comparison.runs.empty() ? 0.0 : comparison.runs.front().total_s;
  for (const SimResult& r : comparison.runs) {
    const bool overlap =
        r.options.overlap.rehome_lens_while_moving || r.options.overlap.descend_while_traversing;
    // The set's single-precision value as it was written (0.9, not 0.899999976).
    const double spot_mm =
        ParseNumber(fmt::format("{}", r.options.params.spot_diameter_mm)).number.value;
    t.AddRow({r.options.params_label, spot_mm, std::string(overlap ? "rehome+descend" : "none"),
              static_cast<long long>(r.harvest.harvested), r.mean_cycle_s, r.mean_cut_s, r.total_s,
              OptionalCell(base > 0.0 ? std::optional<double>(100.0 * (base - r.total_s) / base)
                                      : std::nullopt)});
  }
  return t;
}

}  // namespace stemcut::sim
