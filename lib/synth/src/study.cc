#include "stemcut/synth/study.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "stemcut/core/csv.h"
#include "stemcut/core/number.h"
#include "stemcut/core/random.h"
#include "stemcut/models/all_models.h"

namespace stemcut::synth {

double TrueCurve::operator()(double spot_diameter_mm) const {
  return model->evaluate(params.data(), spot_diameter_mm);
}

std::string TrueCurve::ToString() const {
  std::string out = std::string(model->name) + "(";
  for (size_t i = 0; i < params.size(); ++i) {
    if (i > 0) out += ", ";
    out += fmt::format("{}={}", model->params[i].name, params[i]);
  }
  return out + ")";
}

TrueCurve ParseTrueCurve(const std::string& text) {
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  TrueCurve curve;
  curve.model = models::FindModel(name);
  if (!curve.model) {
    throw InputError("--curve: unknown model '" + name + "'; expected one of " +
                     models::ModelNamesList());
  }
  curve.params.assign(curve.model->params.size(), kNaN);
  std::string expected;
  for (const auto& p : curve.model->params)
    expected += (expected.empty() ? "" : ",") + std::string(p.name) + "=…";
  const std::string usage = "expected '" + name + ":" + expected + "'";
  if (colon == std::string::npos) throw InputError("--curve: no parameters; " + usage);
  std::string_view rest(text);
  rest.remove_prefix(colon + 1);
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const auto eq = item.find('=');
    if (eq == std::string_view::npos) {
      throw InputError("--curve: '" + std::string(item) + "' is not param=value; " + usage);
    }
    const std::string key(item.substr(0, eq));
    const int index = curve.model->ParamIndex(key);
    if (index < 0) throw InputError("--curve: unknown parameter '" + key + "'; " + usage);
    const NumberParse value = ParseNumber(item.substr(eq + 1));
    if (value.status != NumberStatus::kOk || !(value.number.value > 0.0)) {
      throw InputError("--curve: " + key + " must be a positive number, got '" +
                       std::string(item.substr(eq + 1)) + "'");
    }
    curve.params[index] = value.number.value;
  }
  for (size_t i = 0; i < curve.params.size(); ++i) {
    if (std::isnan(curve.params[i])) {
      throw InputError("--curve: missing parameter '" + std::string(curve.model->params[i].name) +
                       "'; " + usage);
    }
  }
  return curve;
}

bool StudyOptions::Validate(std::string* error) const {
  auto fail = [&](std::string message) {
    *error = std::move(message);
    return false;
  };
  if (spot_diameters_mm.empty()) return fail("spot_diameters_mm: need at least one");
  for (double d : spot_diameters_mm) {
    if (!(d > 0.0) || !std::isfinite(d))
      return fail(fmt::format("spot_diameters_mm: {} is not > 0", d));
  }
  for (double v : lateral_speeds_mm_s) {
    if (!(v > 0.0) || !std::isfinite(v))
      return fail(fmt::format("lateral_speeds_mm_s: {} is not > 0", v));
  }
  if (experiment == Experiment::kLateralSpeed && lateral_speeds_mm_s.empty()) {
    return fail("lateral_speeds_mm_s: lateral_speed studies need at least one speed");
  }
  if (trials_per_setting < 1) return fail("trials_per_setting: must be >= 1");
  if (!(stem_diameter_min_mm > 0.0 && stem_diameter_min_mm <= stem_diameter_mean_mm &&
        stem_diameter_mean_mm <= stem_diameter_max_mm)) {
    return fail("stem diameters: need 0 < min <= mean <= max");
  }
  if (!(stem_diameter_sd_mm >= 0.0)) return fail("stem_diameter_sd_mm: must be >= 0");
  if (!(timing_noise >= 0.0 && timing_noise < 2.0)) return fail("timing_noise: must be in [0, 2)");
  if (!(cut_k > 0.0)) return fail("cut_k: must be > 0");
  if (!(outlier_factor > 0.0)) return fail("outlier_factor: must be > 0");
  if (session.empty()) return fail("session: must not be empty");
  return true;
}

std::vector<Trial> GenerateStudy(const TrueCurve& truth, const StudyOptions& options) {
  Random random(options.seed);
  const bool pierce = MeasuresPierce(options.experiment);
  std::vector<std::optional<double>> speeds;
  for (double v : options.lateral_speeds_mm_s) speeds.emplace_back(v);
  if (speeds.empty()) speeds.emplace_back(std::nullopt);

  std::vector<Trial> trials;
  for (double spot : options.spot_diameters_mm) {
    const double cp = truth(spot);
    for (const auto& speed : speeds) {
      for (int k = 0; k < options.trials_per_setting; ++k) {
        Trial t;
        t.trial_id = fmt::format("{}{:04d}", options.trial_id_prefix, trials.size() + 1);
        t.session = options.session;
        t.experiment = options.experiment;
        t.spot_diameter_mm = spot;
        t.lateral_speed_mm_s = speed;
        // Draw every random number for every trial, so the stream (and the
        // table) does not depend on clipping or the model's value.
        const double z_stem = random.Normal();
        const double z_time = random.Normal();
        const double stem =
            std::clamp(options.stem_diameter_mean_mm + options.stem_diameter_sd_mm * z_stem,
                       options.stem_diameter_min_mm, options.stem_diameter_max_mm);
        // Stems are measured on a ruler to 0.01 mm.
        t.stem_diameter_mm = std::round(stem * 100.0) / 100.0;
        const double noise = std::exp(options.timing_noise * z_time);
        const double true_time =
            pierce ? t.stem_diameter_mm * spot / cp
                   : options.cut_k *
                         (std::numbers::pi * t.stem_diameter_mm * t.stem_diameter_mm / 4.0) / cp;
        // Times are read from video to the millisecond.
        const double time = std::max(0.001, std::round(true_time * noise * 1000.0) / 1000.0);
        (pierce ? t.pierce_time_s : t.cut_time_s) = time;
        trials.push_back(std::move(t));
      }
    }
  }
  if (options.outlier && !trials.empty()) {
    Trial& t = trials[random.Below(trials.size())];
    auto& time = pierce ? t.pierce_time_s : t.cut_time_s;
    *time = std::max(0.001, std::round(*time * options.outlier_factor * 1000.0) / 1000.0);
    t.notes = fmt::format("synthetic outlier: time x{}", options.outlier_factor);
  }
  return trials;
}

std::string StudyToCsv(const std::vector<Trial>& trials, const TrueCurve& truth,
                       const StudyOptions& options) {
  const bool pierce = MeasuresPierce(options.experiment);
  const bool speeds = !options.lateral_speeds_mm_s.empty();
  std::string out;
  out += "# synthetic study generated by stemcut synth study\n";
  out += "# truth: " + truth.ToString() + "\n";
  out += fmt::format(
      "# seed={} trials_per_setting={} timing_noise={} stem_diameter_mm=N({}, {}) clipped to [{}, "
      "{}] cut_k={} outlier={}\n",
      options.seed, options.trials_per_setting, options.timing_noise, options.stem_diameter_mean_mm,
      options.stem_diameter_sd_mm, options.stem_diameter_min_mm, options.stem_diameter_max_mm,
      options.cut_k, options.outlier ? "yes" : "no");
  out += fmt::format("{},{},{},{},", col::kTrialId, col::kSession, col::kExperiment,
                     col::kSpotDiameter);
  if (speeds) out += fmt::format("{},", col::kLateralSpeed);
  out += fmt::format("{},{},{}\n", col::kStemDiameter, pierce ? col::kPierceTime : col::kCutTime,
                     col::kNotes);
  for (const Trial& t : trials) {
    out += CsvEscape(t.trial_id) + "," + CsvEscape(t.session) + "," + ToString(t.experiment) + "," +
           FormatShortest(t.spot_diameter_mm) + ",";
    if (speeds) out += FormatShortest(*t.lateral_speed_mm_s) + ",";
    out += FormatFixed(t.stem_diameter_mm, 2) + "," +
           FormatFixed(pierce ? *t.pierce_time_s : *t.cut_time_s, 3) + "," + CsvEscape(t.notes) +
           "\n";
  }
  return out;
}

}  // namespace stemcut::synth
