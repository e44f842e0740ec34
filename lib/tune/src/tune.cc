#include "stemcut/tune/tune.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/sha256.h"
#include "stemcut/models/all_models.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/params/limits.h"
#include "stemcut/trials/table_reader.h"

namespace stemcut::tune {
namespace {

// Fit and tune results are written by stemcut, but read from wherever the
// user points: strictly, with every structural surprise an InputError.
nlohmann::json ReadJson(const std::string& path) {
  return ReadJsonFile(path, kMaxTableBytes);
}

nlohmann::ordered_json PlacementJson(const Placement& p) {
  return {{"lens_distance_mm", p.lens_distance_mm},
          {"side", p.beyond_focus ? "beyond_focus" : "before_focus"},
          {"nominal_spot_mm", p.nominal_spot_mm},
          {"spot_range_mm", {p.spot_range.lo_mm, p.spot_range.hi_mm}},
          {"spot_range_error_bound_mm", p.spot_range.error_bound_mm},
          {"worst_case_pierce_constant_mm2_s", p.worst_cp_mm2_s},
          {"nominal_pierce_constant_mm2_s", p.nominal_cp_mm2_s},
          {"expected_worst_case_pierce_constant_mm2_s", p.expected_worst_cp_mm2_s}};
}

}  // namespace

bool TuneOptions::Validate(std::string* error) const {
  if (fit_path.empty() || optics_path.empty() || harvester_path.empty()) {
    *error = "tune needs a fit file, an optics config and a harvester config";
    return false;
  }
  return placement.Validate(error);
}

double FittedCurve::EvaluateWith(const std::vector<double>& p, double spot_diameter_mm) const {
  return models::FindModel(model)->evaluate(p.data(), spot_diameter_mm);
}

double FittedCurve::Evaluate(double spot_diameter_mm) const {
  return EvaluateWith(params, spot_diameter_mm);
}

namespace {
FittedCurve ReadFittedCurveJson(const std::string& path, const nlohmann::json& j,
                                const std::string& model_name, const std::string& session);
}  // namespace

FittedCurve ReadFittedCurve(const std::string& path, const std::string& model_name,
                            const std::string& session) {
  return WithJsonErrors(
      path, [&] { return ReadFittedCurveJson(path, ReadJson(path), model_name, session); });
}

namespace {
FittedCurve ReadFittedCurveJson(const std::string& path, const nlohmann::json& j,
                                const std::string& model_name, const std::string& session) {
  if (!j.is_object())
    throw InputError(InFile(path), "expected a stemcut.fit/1 object, got " + JsonKindName(j));
  if (j.value("schema", "") != "stemcut.fit/1") {
    throw InputError({path, 0, 0, "schema"},
                     "expected a stemcut.fit/1 file (from stemcut fit --format json)");
  }
  FittedCurve c;
  c.model =
      model_name.empty() ? (j["best"].is_string() ? j["best"].get<std::string>() : "") : model_name;
  if (c.model.empty()) {
    const std::string reason = j.contains("reason") && j["reason"].is_string()
                                   ? j["reason"].get<std::string>()
                                   : std::string("no model gave a usable fit");
    throw InputError({path, 0, 0, "best"},
                     "the fit gives no optimum to place the lens from: " + reason);
  }
  if (models::FindReferenceModel(c.model)) {
    throw InputError({path, 0, 0, c.model},
                     "model '" + c.model + "' has no optimum to place the lens from");
  }
  const nlohmann::json* m = nullptr;
  for (const auto& candidate : j["models"]) {
    if (candidate.value("name", "") == c.model) m = &candidate;
  }
  const models::ModelInfo* info = models::FindModel(c.model);
  if (!m || !info)
    throw InputError({path, 0, 0, "models"}, "the fit has no model '" + c.model + "'");
  if (!m->value("usable", false)) {
    throw InputError({path, 0, 0, c.model}, "model '" + c.model + "' is not usable: " +
                                                m->value("problem", std::string()));
  }
  const auto& params = (*m)["params"];
  const std::vector<std::string> sessions = j["data"]["sessions"].get<std::vector<std::string>>();
  std::string level(models::kCStar.name);
  if (!params.contains(level)) {
    c.session = session.empty() ? sessions.front() : session;
    if (std::find(sessions.begin(), sessions.end(), c.session) == sessions.end()) {
      throw InputError({path, 0, 0, "sessions"}, "the fit has no session '" + c.session + "'");
    }
    level = models::SessionParameterName(models::kCStar.name, c.session);
  } else {
    c.session = sessions.size() == 1 ? sessions.front() : "pooled";
  }
  std::vector<std::string> names = {level};
  for (size_t k = 1; k < info->params.size(); ++k) names.emplace_back(info->params[k].name);
  for (const auto& name : names) {
    if (!params.contains(name))
      throw InputError({path, 0, 0, name}, "the fit lacks parameter " + name);
    c.params.push_back(params[name]["value"].get<double>());
  }
  c.d_star_mm = params[std::string(models::kDStar.name)]["value"].get<double>();
  if (m->contains("bootstrap_params")) {
    const auto order = (*m)["bootstrap_param_order"].get<std::vector<std::string>>();
    std::vector<int> index;
    for (const auto& name : names) {
      index.push_back(
          static_cast<int>(std::find(order.begin(), order.end(), name) - order.begin()));
    }
    for (const auto& row : (*m)["bootstrap_params"]) {
      std::vector<double> p;
      for (int i : index) p.push_back(row.at(i).get<double>());
      c.bootstrap.push_back(std::move(p));
    }
  }
  return c;
}
}  // namespace

TuneResult Tune(const TuneOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  TuneResult r;
  r.curve = ReadFittedCurve(options.fit_path, options.model, options.session);
  r.optics = ReadOpticsConfig(options.optics_path);
  r.harvester = ReadHarvesterConfig(options.harvester_path);
  if (!r.optics.laser.values_confirmed) {
    r.warnings.push_back(
        "optics: the laser's M^2 and beam diameter are placeholders (values_confirmed: false); "
        "confirm them from the laser's datasheet before using these settings");
  }

  const FittedCurve& curve = r.curve;
  std::vector<CpCurve> bootstrap;
  for (const auto& p : curve.bootstrap) {
    bootstrap.push_back([&curve, p](double d) { return curve.EvaluateWith(p, d); });
  }
  r.placement = PlaceLens(
      r.optics, [&](double d) { return curve.Evaluate(d); }, curve.d_star_mm, bootstrap,
      options.placement);
  if (!r.placement.nominal_in_range) {
    r.warnings.push_back(
        "no lens distance in the mechanical range gives the fitted D* at nominal focus");
  }

  // Cut-time model on the cut trials given.
  ReadReport report;
  const TrialSet cut_set =
      options.cut_trials ? *options.cut_trials : ReadTrialTables(options.cut_tables, &report);
  for (const auto& w : report.warnings) r.warnings.push_back(w);
  const std::vector<CutPoint> points = CollectCutPoints(cut_set);
  r.cut = FitCutTime(points, [&](double d) { return curve.Evaluate(d); });
  if (!r.cut.usable) throw InputError("cut-time model: " + r.cut.problem);

  if (r.cut.r2_log < 0.0) {
    r.warnings.push_back(
        fmt::format("cut-time model: it fits worse than a constant (R^2 of ln t_c = {:.2f}, rms "
                    "relative error {:.0f}%): cut times do not follow (pi phi_s^2/4) / C_p(D) "
                    "across these spot diameters, so its prediction interval is wide",
                    r.cut.r2_log, 100.0 * r.cut.rms_relative_error));
  }
  const Placement& robust = r.placement.robust;
  r.on_time_upper95_s =
      r.cut.PredictUpper95(r.harvester.max_stem_diameter_mm, robust.worst_cp_mm2_s);
  r.on_time_unclamped_s = r.on_time_upper95_s * r.harvester.on_time_safety_margin;
  double limit = std::clamp(r.on_time_unclamped_s, static_cast<double>(limits::kMinLaserOnTimeS),
                            static_cast<double>(limits::kMaxLaserOnTimeS));
  r.on_time_clamped = limit != r.on_time_unclamped_s;
  if (r.on_time_clamped) {
    r.warnings.push_back(fmt::format(
        "laser on-time limit {:.3g} s clamped to the controller's hard range [{}, {}] s",
        r.on_time_unclamped_s, limits::kMinLaserOnTimeS, limits::kMaxLaserOnTimeS));
  }
  const double expected =
      r.cut.Predict(r.harvester.typical_stem_diameter_mm, robust.nominal_cp_mm2_s);

  params::ParamSet& p = r.params;
  p = params::Defaults();
  // Each value is checked against the controller's schema as it is set; a
  // refusal names the input it came from.
  auto set = [&](const char* name, double value, const std::string& from) {
    const params::Result result = params::SetField(&p, *params::FindField(name), value);
    if (!result.ok()) {
      throw InputError(InFile(from),
                       fmt::format("the tuned {} = {} is refused by the controller's schema: {}",
                                   name, value, paramio::DescribeProblem(result, nullptr)));
    }
  };
  const std::string tuned_from = options.fit_path + " with " + options.optics_path;
  set("spot_diameter_mm", robust.nominal_spot_mm, tuned_from);
  set("lens_distance_mm", robust.lens_distance_mm, tuned_from);
  set("focus_side", robust.beyond_focus ? 1 : 0, tuned_from);
  set("lateral_speed_mm_s", r.harvester.lateral_speed_mm_s, options.harvester_path);
  set("lateral_stroke_mm", r.harvester.lateral_stroke_mm, options.harvester_path);
  set("expected_cut_time_s", std::min(expected, limit), options.harvester_path);
  set("laser_on_time_limit_s", limit, options.harvester_path);
  set("approach_below_mm", r.harvester.approach_below_mm, options.harvester_path);
  set("approach_above_mm", r.harvester.approach_above_mm, options.harvester_path);
  set("trapper_open_deg", r.harvester.trapper_open_deg, options.harvester_path);
  set("trapper_closed_deg", r.harvester.trapper_closed_deg, options.harvester_path);
  set("beam_debounce_ms", r.harvester.beam_debounce_ms, options.harvester_path);
  // Placeholder optics make the spot diameter and lens distance guesses: the
  // set says so in all three forms, and stemcut push refuses it unless told.
  set("values_confirmed", r.optics.laser.values_confirmed ? 1 : 0, options.optics_path);

  // Provenance: SHA-256 over "path digest" lines of every input, in the order given.
  std::vector<std::string> inputs = {options.fit_path, options.optics_path, options.harvester_path};
  inputs.insert(inputs.end(), options.cut_tables.begin(), options.cut_tables.end());
  std::string lines;
  for (const auto& path : inputs) {
    const std::string hex = ToHex(Sha256File(path));
    const auto named = options.recorded_names.find(path);
    const std::string& name = named == options.recorded_names.end() ? path : named->second;
    r.input_sha256.emplace_back(name, hex);
    lines += hex + "  " + name + "\n";
  }
  const Sha256Digest digest = Sha256(lines);
  std::memcpy(p.provenance, digest.data(), params::kProvenanceSize);

  const params::Result valid = params::Validate(p);
  if (!valid.ok()) {
    throw InputError(InFile(options.harvester_path),
                     "the tuned set breaks a rule of the controller's schema: " +
                         paramio::DescribeProblem(valid, &p));
  }
  return r;
}

nlohmann::ordered_json TuneJson(const TuneResult& r) {
  nlohmann::ordered_json j;
  j["schema"] = "stemcut.tune/1";
  nlohmann::ordered_json inputs = nlohmann::ordered_json::array();
  for (const auto& [path, hex] : r.input_sha256)
    inputs.push_back({{"path", path}, {"sha256", hex}});
  j["inputs"] = inputs;
  j["curve"] = {{"model", r.curve.model},
                {"session", r.curve.session},
                {"d_star_mm", r.curve.d_star_mm},
                {"params", r.curve.params},
                {"bootstrap_curves", r.curve.bootstrap.size()}};
  const GaussianBeam beam(r.optics.laser, r.optics.lens.focal_length_mm);
  j["optics"] = {{"waist_diameter_mm", beam.waist_diameter_mm()},
                 {"rayleigh_range_mm", beam.rayleigh_range_mm()},
                 {"focal_length_mm", r.optics.lens.focal_length_mm},
                 {"focal_length_tolerance", r.optics.lens.focal_length_tolerance},
                 {"groove_width_mm", r.optics.placement.groove_width_mm},
                 {"laser_values_confirmed", r.optics.laser.values_confirmed}};
  j["placement"] = {{"nominal", PlacementJson(r.placement.nominal)},
                    {"robust", PlacementJson(r.placement.robust)},
                    {"nominal_in_range", r.placement.nominal_in_range},
                    {"algorithm", r.placement.algorithm},
                    {"evaluations", r.placement.evaluations}};
  nlohmann::ordered_json points = nlohmann::ordered_json::array();
  for (const auto& f : r.cut.residuals) {
    points.push_back({{"label", f.point.label},
                      {"spot_diameter_mm", f.point.spot_diameter_mm},
                      {"stem_diameter_mm", f.point.stem_diameter_mm},
                      {"n", f.point.n},
                      {"cut_time_s", f.point.cut_time_s},
                      {"predicted_cut_time_s", f.predicted_s},
                      {"ratio", f.ratio}});
  }
  j["cut_time_model"] = {
      {"formula", "t_c = k * (pi * stem_diameter_mm^2 / 4) / C_p(spot_diameter_mm)"},
      {"k", r.cut.k},
      {"log_sd", r.cut.log_sd},
      {"points", r.cut.points},
      {"trials", r.cut.trials},
      {"r2_log", r.cut.r2_log},
      {"rms_relative_error", r.cut.rms_relative_error},
      {"residuals", points}};
  j["on_time_limit"] = {{"max_stem_diameter_mm", r.harvester.max_stem_diameter_mm},
                        {"worst_case_pierce_constant_mm2_s", r.placement.robust.worst_cp_mm2_s},
                        {"upper95_cut_time_s", r.on_time_upper95_s},
                        {"safety_margin", r.harvester.on_time_safety_margin},
                        {"unclamped_s", r.on_time_unclamped_s},
                        {"hard_limit_s", limits::kMaxLaserOnTimeS},
                        {"clamped", r.on_time_clamped}};
  j["params"] = nlohmann::ordered_json::parse(paramio::ParamsToJson(r.params));
  j["warnings"] = r.warnings;
  return j;
}

std::string TuneText(const TuneResult& r) {
  const Placement& n = r.placement.nominal;
  const Placement& b = r.placement.robust;
  std::string out = fmt::format("Curve: {} (session {}), D* = {:.4g} mm\n\n", r.curve.model,
                                r.curve.session, r.curve.d_star_mm);
  out +=
      "| placement | lens_distance_mm | side | nominal spot (mm) | spot range over tolerances (mm) "
      "| worst-case C_p (mm²/s) | nominal C_p (mm²/s) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [name, p] :
       {std::pair<const char*, const Placement*>{"nominal", &n}, {"robust", &b}}) {
    out += fmt::format("| {} | {:.2f} | {} | {:.3f} | {:.3f} – {:.3f} | {:.3f} | {:.3f} |\n", name,
                       p->lens_distance_mm, p->beyond_focus ? "beyond focus" : "before focus",
                       p->nominal_spot_mm, p->spot_range.lo_mm, p->spot_range.hi_mm,
                       p->worst_cp_mm2_s, p->nominal_cp_mm2_s);
  }
  out += "\n" + r.placement.algorithm + "\n\n";
  out += fmt::format(
      "Cut-time model: k = {:.4g}, per-trial log sd {:.3g}, {} points ({} trials), R^2 (log) "
      "{:.3f}, rms relative error {:.0f}%\n",
      r.cut.k, r.cut.log_sd, r.cut.points, r.cut.trials, r.cut.r2_log,
      100 * r.cut.rms_relative_error);
  for (const auto& f : r.cut.residuals) {
    out += fmt::format(
        "  {}: spot {} mm, stem {} mm, observed {:.3g} s, predicted {:.3g} s (x{:.2f})\n",
        f.point.label, f.point.spot_diameter_mm, f.point.stem_diameter_mm, f.point.cut_time_s,
        f.predicted_s, f.ratio);
  }
  out += fmt::format(
      "Laser on-time limit: upper 95% prediction {:.3g} s for a {} mm stem at the worst-case C_p "
      "{:.3g}, x{} margin = {:.3g} s{}\n",
      r.on_time_upper95_s, r.harvester.max_stem_diameter_mm, b.worst_cp_mm2_s,
      r.harvester.on_time_safety_margin, r.on_time_unclamped_s,
      r.on_time_clamped ? fmt::format(", clamped to {} s", r.params.laser_on_time_limit_s)
                        : std::string());
  for (const auto& w : r.warnings) out += "warning: " + w + "\n";
  return out;
}

params::ParamSet ParamsFromTuneJson(const std::string& path) {
  const nlohmann::json j = ReadJson(path);
  return WithJsonErrors(path, [&] {
    if (!j.is_object() || j.value("schema", "") != "stemcut.tune/1" || !j.contains("params")) {
      throw InputError({path, 0, 0, "schema"},
                       "expected a stemcut.tune/1 file (from stemcut tune)");
    }
    return paramio::ParamsFromJson(j["params"].dump(), path);
  });
}

}  // namespace stemcut::tune
