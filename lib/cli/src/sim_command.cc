// stemcut sim: a harvest scene through the controller and the plant model.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/localize/targets.h"
#include "stemcut/paramio/param_files.h"

namespace stemcut::cli {
namespace {

// "none, beam_never_breaks, ... <last> stem_never_cuts", from the plant's table.
std::string FaultNames(const std::string& last) {
  std::string out;
  const size_t n = std::size(plant::kAllFaults);
  for (size_t i = 0; i < n; ++i) {
    out += (i == 0       ? ""
            : i + 1 == n ? last
                         : ", ") +
           std::string(plant::ToString(plant::kAllFaults[i]));
  }
  return out;
}

}  // namespace

bool SimCommandOptions::Validate(std::string* error) const {
  plant::Fault f;
  if (!plant::FaultFromString(fault.c_str(), &f)) {
    *error = "--fault: unknown fault '" + fault + "' (expected " + FaultNames(" or ") + ")";
    return false;
  }
  if (fault_fruit < 1) {
    *error = "--fault-fruit: expected a fruit number ≥ 1";
    return false;
  }
  if (!(fault_after_s >= 0.0)) {
    *error = "--fault-after: expected seconds ≥ 0";
    return false;
  }
  if (!targets.empty() && (compare || !emit_header.empty())) {
    *error = std::string("--targets: not with ") + (compare ? "--compare" : "--emit-header") +
             " (it drives one run of the scene's fruit from other targets)";
    return false;
  }
  return true;
}

namespace {

std::string Limits(const sim::Scene& scene) {
  const plant::Config& p = scene.plant;
  return fmt::format(
      "axis limits (assumed): speed x {:.0f}, y {:.0f}, z {:.0f} mm/s; acceleration x {:.0f}, y "
      "{:.0f}, z {:.0f} mm/s²; trapper servo {:.0f} °/s; fall to the beams {:.0f} mm",
      p.axes[0].max_speed_mm_s, p.axes[1].max_speed_mm_s, p.axes[2].max_speed_mm_s,
      p.axes[0].max_accel_mm_s2, p.axes[1].max_accel_mm_s2, p.axes[2].max_accel_mm_s2,
      p.servo_speed_deg_s, p.fall_height_mm);
}

nlohmann::json ResultJson(const sim::SimResult& r) {
  nlohmann::json j;
  j["params"] = r.options.params_label;
  j["targets"] = r.options.targets.empty() ? nlohmann::json("the scene's fruit")
                                           : nlohmann::json(r.options.targets_label);
  j["overlap"] = {{"rehome_lens_while_moving", r.options.overlap.rehome_lens_while_moving},
                  {"descend_while_traversing", r.options.overlap.descend_while_traversing}};
  j["fault"] = {{"name", plant::ToString(r.options.fault.fault)},
                {"fruit", r.options.fault.fruit + 1},
                {"after_s", r.options.fault.after_s}};
  j["fruit"] = ToJsonRows(sim::CycleTable(r));
  j["harvested"] = r.harvest.harvested;
  j["mean_cycle_s"] = r.mean_cycle_s;
  j["mean_cut_s"] = r.mean_cut_s;
  j["mean_laser_on_s"] = r.mean_on_time_s;
  j["total_s"] = r.total_s;
  j["final_state"] = controller::ToString(r.harvest.final_state);
  j["final_alarm"] = {{"code", static_cast<int>(r.harvest.final_alarm)},
                      {"text", controller::ToString(r.harvest.final_alarm)}};
  j["laser_on_at_end"] = r.harvest.laser_on_at_end;
  j["invariants_held"] = r.invariants_held;
  if (!r.invariants_held) j["violation"] = r.violation;
  return j;
}

}  // namespace

int RunSim(const SimCommandOptions& options, Context& ctx) {
  return Guarded("sim", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    const sim::Scene scene = sim::LoadScene(options.scene);
    std::string content;
    bool safe = true;
    if (options.compare) {
      const sim::Comparison c = sim::Compare(scene, options.params);
      for (const sim::SimResult& r : c.runs)
        safe = safe && r.invariants_held && !r.harvest.laser_on_at_end;
      const OutputTable table = sim::ComparisonTable(c);
      if (options.format == OutputFormat::kJson) {
        nlohmann::json j;
        j["scene"] = options.scene;
        j["runs"] = nlohmann::json::array();
        for (const sim::SimResult& r : c.runs) j["runs"].push_back(ResultJson(r));
        j["comparison"] = ToJsonRows(table);
        content = DumpJson(j) + "\n";
      } else if (options.format == OutputFormat::kCsv) {
        content = ToCsv(table);
      } else {
        content = fmt::format("scene {} ({} fruit)\n{}\n\n", options.scene, scene.fruit.size(),
                              Limits(scene)) +
                  ToMarkdown(table, 4) + "\n";
        for (const sim::SimResult& r : c.runs) content += "- " + r.BriefReport() + "\n";
      }
    } else {
      sim::SimOptions o;
      o.params_label = options.params.empty() ? scene.params_path : options.params;
      o.params = paramio::ReadParamFile(o.params_label);
      o.overlap.rehome_lens_while_moving = options.overlap;
      o.overlap.descend_while_traversing = options.overlap;
      plant::FaultFromString(options.fault.c_str(), &o.fault.fault);
      o.fault.fruit = static_cast<uint32_t>(options.fault_fruit - 1);
      o.fault.after_s = static_cast<float>(options.fault_after_s);
      if (!options.targets.empty()) {
        o.targets = localize::ReadTargetsCsv(options.targets, &o.params);
        if (o.targets.empty())
          throw InputError(InFile(options.targets), "no targets (only the header)");
        o.targets_label = options.targets;
      }
      if (!options.emit_header.empty()) {
        Emit(sim::FirmwareSceneHeader(scene, o), options.emit_header, ctx);
        return kExitOk;
      }
      const sim::SimResult r = sim::Simulate(scene, o);
      safe = r.invariants_held && !r.harvest.laser_on_at_end;
      const OutputTable table = sim::CycleTable(r);
      if (options.report_lines) {
        content = sim::ReportLines(r);
      } else if (options.format == OutputFormat::kJson) {
        nlohmann::json j = ResultJson(r);
        j["scene"] = options.scene;
        content = DumpJson(j) + "\n";
      } else if (options.format == OutputFormat::kCsv) {
        content = ToCsv(table);
      } else {
        const std::string targets =
            o.targets.empty()
                ? ""
                : fmt::format(", {} targets from {}", o.targets.size(), o.targets_label);
        content =
            fmt::format("scene {} ({} fruit){}, params {}, overlaps {}, fault {}\n{}\n\n",
                        options.scene, scene.fruit.size(), targets, o.params_label,
                        options.overlap ? "rehome+descend" : "none", options.fault, Limits(scene)) +
            ToMarkdown(table, 4) + "\n" + r.BriefReport() + "\n";
      }
    }
    Emit(content, options.output, ctx);
    // A safety invariant broken in simulation is a controller bug, not bad input.
    return safe ? kExitOk : kExitInternal;
  });
}

int SimMain(std::vector<std::string> args, Context& ctx) {
  SimCommandOptions options;
  CLI::App app(
      "Simulate a harvest: the controller (the firmware's own logic) drives a plant model of the "
      "gantry, lens stage, trapper, stems and beams over a scene's fruit. Prints each fruit's "
      "cycle, cut and laser on-time.",
      "sim");
  CLI::Option* scene = app.add_option("SCENE", options.scene,
                                      "Scene YAML (default: the shipped data/sim/scene.yaml)")
                           ->check(InputFile());
  app.add_option("--params", options.params,
                 "Parameter file to run (default: the scene's 'params'); with --compare, the set "
                 "compared with the scene's params (default: its 'tuned_params')")
      ->check(InputFile());
  app.add_flag(
      "--overlap", options.overlap,
      "Overlap motions: re-home the lens while the gantry moves, descend while traversing");
  app.add_option("--fault", options.fault, "Inject a fault: " + FaultNames(" or "));
  app.add_option("--fault-fruit", options.fault_fruit, "The fruit (1-based) the fault hits")
      ->default_val(1);
  app.add_option("--fault-after", options.fault_after_s, "estop_mid_cut: seconds into the cut")
      ->default_val(0.5);
  app.add_option(
         "--targets", options.targets,
         "Targets CSV to send the controller instead of the fruit's own positions (e.g. `stemcut "
         "localize --targets-out`); the plant still cuts each stem where the scene's fruit hangs")
      ->check(InputFile());
  app.add_flag("--compare", options.compare,
               "Run the scene's params and tuned_params (or --params), each with and without the "
               "overlaps, side by side");
  app.add_flag(
      "--report-lines", options.report_lines,
      "Print the run as the firmware reports it over its UART (one line per fruit and a summary)");
  app.add_option(
      "--emit-header", options.emit_header,
      "Write the run (fruit, cut times, plant constants, parameter blob, overlaps) as the C++ "
      "header the firmware's emulation build compiles in, instead of simulating");
  AddFormatOption(
      app, &options.format,
      {OutputFormat::kText, OutputFormat::kMd, OutputFormat::kCsv, OutputFormat::kJson});
  app.add_option("-o,--output", options.output, "Write here instead of stdout (atomically)");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  if (scene->count() == 0) options.scene = ShippedFile(options.scene);
  return RunSim(options, ctx);
}

}  // namespace stemcut::cli
