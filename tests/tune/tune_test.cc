#include "stemcut/tune/tune.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stemcut/params/limits.h"
#include "stemcut/tune/cut_time.h"
#include "stemcut/tune/optics.h"
#include "stemcut/tune/placement.h"
#include "test_util.h"

namespace stemcut::tune {
namespace {

using ::testing::HasSubstr;

TEST(Optics, WaistAndRayleighRangeByHand) {
  const LaserSpec laser;  // 1064 nm, M² 1.5, 7 mm
  const GaussianBeam beam(laser, 300.0);
  // D0 = 4 · 1.5 · 1.064e-3 mm · 300 mm / (π · 7 mm) = 1.9152 / 21.99115 = 0.0870897 mm.
  EXPECT_NEAR(beam.waist_diameter_mm(), 1.9152 / (std::numbers::pi * 7.0), 1e-12);
  EXPECT_NEAR(beam.waist_diameter_mm(), 0.08709, 1e-5);
  // zR = π D0² / (4 M² λ) = π · 0.0870897² / 0.006384 = 3.7324 mm.
  EXPECT_NEAR(beam.rayleigh_range_mm(), 3.7324, 1e-4);
  EXPECT_NEAR(beam.DiameterAt(0.0), beam.waist_diameter_mm(), 1e-15);
  EXPECT_NEAR(beam.DiameterAt(beam.rayleigh_range_mm()), beam.waist_diameter_mm() * std::sqrt(2.0),
              1e-12);
  EXPECT_NEAR(beam.DiameterAt(-beam.rayleigh_range_mm()), beam.waist_diameter_mm() * std::sqrt(2.0),
              1e-12);
  // Far from focus D ≈ D_in |z| / f: at z = 30 mm, 0.7 mm (to 1%).
  EXPECT_NEAR(beam.DiameterAt(30.0), 0.7, 0.007);
  // Inverse on both sides: L = f ± z.
  const auto z = beam.DefocusFor(0.9);
  ASSERT_TRUE(z);
  EXPECT_NEAR(SpotDiameter(laser, 300.0, 300.0 + *z), 0.9, 1e-12);
  EXPECT_NEAR(SpotDiameter(laser, 300.0, 300.0 - *z), 0.9, 1e-12);
  EXPECT_FALSE(beam.DefocusFor(0.05));
}

TEST(Optics, SpotRangeMatchesADenseScanWithinItsBound) {
  OpticsConfig config;
  for (double L : {268.0, 300.5, 331.0}) {
    const SpotRange r = SpotRangeOverTolerance(config, L);
    double lo = 1e9, hi = 0;
    for (int i = 0; i <= 400; ++i) {
      const double f = 300.0 * (0.99 + 0.02 * i / 400.0);
      for (int j = 0; j <= 400; ++j) {
        const double offset = -2.0 + 4.0 * j / 400.0;
        const double d = SpotDiameter(config.laser, f, L, offset);
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    }
    EXPECT_LE(r.lo_mm, lo + 1e-12) << L;
    EXPECT_GE(r.lo_mm, lo - r.error_bound_mm - 1e-4) << L;
    EXPECT_GE(r.hi_mm, hi - 1e-12) << L;
    EXPECT_LE(r.hi_mm, hi + r.error_bound_mm + 1e-4) << L;
    EXPECT_LT(r.error_bound_mm, 1e-4);
  }
  // No tolerance and no groove: the range collapses to the nominal spot.
  config.lens.focal_length_tolerance = 0.0;
  config.placement.groove_width_mm = 0.0;
  const SpotRange point = SpotRangeOverTolerance(config, 280.0);
  EXPECT_NEAR(point.lo_mm, SpotDiameter(config.laser, 300.0, 280.0), 1e-12);
  EXPECT_NEAR(point.hi_mm, point.lo_mm, 1e-12);
}

double TestCurve(double d) {
  const double u = std::log(d / 0.8);
  return 1.6 * std::exp(-u * u / (2 * 0.5 * 0.5));
}

TEST(Placement, NloptAgreesWithABruteForceScan) {
  OpticsConfig config;
  const PlacementResult r = PlaceLens(config, TestCurve, 0.8, {}, {});
  double best_L = 0, best = -1;
  for (int i = 0; i <= 20000; ++i) {
    const double L = 250.0 + 100.0 * i / 20000.0;
    const double v =
        PlacementObjectiveValue(config, TestCurve, {}, PlacementObjective::kWorstCase, L);
    if (v > best) best = v, best_L = L;
  }
  // The optimiser is at least as good as the 0.005 mm scan, and not better
  // than the scan's resolution allows.
  EXPECT_GE(r.robust.worst_cp_mm2_s, best - 1e-9);
  EXPECT_NEAR(r.robust.worst_cp_mm2_s, best, 1e-4);
  // The two sides of focus are near mirror images; the optimiser may pick
  // either when they tie, so compare distances from focus.
  EXPECT_NEAR(std::abs(r.robust.lens_distance_mm - 300.0), std::abs(best_L - 300.0), 0.01);
  EXPECT_GE(r.robust.worst_cp_mm2_s, r.nominal.worst_cp_mm2_s);
  // The nominal placement puts D* at nominal focus.
  EXPECT_NEAR(r.nominal.nominal_spot_mm, 0.8, 1e-9);
  EXPECT_LE(r.robust.spot_range.lo_mm, r.robust.nominal_spot_mm);
  EXPECT_GE(r.robust.spot_range.hi_mm, r.robust.nominal_spot_mm);
  EXPECT_THAT(r.algorithm, HasSubstr("GN_DIRECT_L"));
}

TEST(Placement, ExpectedObjectiveAveragesTheBootstrapCurves) {
  OpticsConfig config;
  std::vector<CpCurve> curves;
  for (double d_star : {0.7, 0.8, 0.9}) {
    curves.push_back([d_star](double d) {
      const double u = std::log(d / d_star);
      return 1.6 * std::exp(-u * u / 0.5);
    });
  }
  PlacementOptions options;
  options.objective = PlacementObjective::kExpectedWorstCase;
  const PlacementResult r = PlaceLens(config, TestCurve, 0.8, curves, options);
  double mean = 0.0;
  for (const CpCurve& c : curves) {
    mean += std::min(c(r.robust.spot_range.lo_mm), c(r.robust.spot_range.hi_mm)) / 3.0;
  }
  EXPECT_NEAR(r.robust.expected_worst_cp_mm2_s, mean, 1e-12);
  // It maximises that mean: no scanned distance does better.
  for (int i = 0; i <= 2000; ++i) {
    const double L = 250.0 + 100.0 * i / 2000.0;
    EXPECT_LE(PlacementObjectiveValue(config, TestCurve, curves, options.objective, L), mean + 1e-9)
        << L;
  }
  EXPECT_THROW(PlaceLens(config, TestCurve, 0.8, {}, options), InputError);
}

TEST(CutTime, RecoversKAndItsPredictionBound) {
  auto cp = [](double d) { return TestCurve(d); };
  std::vector<CutPoint> points;
  const double k = 2.0;
  const double noise[] = {1.1, 0.9, 1.05, 0.95};
  int i = 0;
  for (double spot : {0.5, 0.7, 0.9, 1.2}) {
    const double stem = 2.2;
    const double t = k * std::numbers::pi * stem * stem / 4.0 / cp(spot) * noise[i++];
    points.push_back({"p" + std::to_string(i), spot, stem, t, 1});
  }
  const CutTimeModel m = FitCutTime(points, cp);
  ASSERT_TRUE(m.usable) << m.problem;
  // ln k̂ = ln 2 + mean(ln noise).
  const double mean_log = (std::log(1.1) + std::log(0.9) + std::log(1.05) + std::log(0.95)) / 4.0;
  EXPECT_NEAR(m.k, 2.0 * std::exp(mean_log), 1e-12);
  double ss = 0;
  for (double n : noise) ss += (std::log(n) - mean_log) * (std::log(n) - mean_log);
  EXPECT_NEAR(m.log_sd, std::sqrt(ss / 3.0), 1e-12);
  // Upper bound = prediction · exp(t(0.975, 3) · s · √(1 + 1/4)); t(0.975, 3) = 3.182446.
  const double predicted = m.Predict(3.0, 1.0);
  EXPECT_NEAR(predicted, m.k * std::numbers::pi * 9.0 / 4.0, 1e-12);
  EXPECT_NEAR(m.PredictUpper95(3.0, 1.0),
              predicted * std::exp(3.182446305 * m.log_sd * std::sqrt(1.25)), 1e-6);
  EXPECT_EQ(m.residuals.size(), 4u);
  EXPECT_FALSE(FitCutTime({points[0]}, cp).usable);
}

TEST(Tune, PaperFitToAValidParameterSet) {
  TuneOptions o;
  o.fit_path = stemcut::testing::SourcePath("fits/paper/joint.json");
  o.optics_path = stemcut::testing::SourcePath("data/config/optics.yaml");
  o.harvester_path = stemcut::testing::SourcePath("data/config/harvester.yaml");
  o.cut_tables = {stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv"),
                  stemcut::testing::SourcePath("data/paper/harvest_demo.csv")};
  const TuneResult r = Tune(o);
  EXPECT_TRUE(params::Validate(r.params).ok());
  EXPECT_EQ(r.curve.model, "lognormal");
  EXPECT_EQ(r.curve.session, "paper_coarse");
  EXPECT_FALSE(r.curve.bootstrap.empty());
  EXPECT_GE(r.placement.robust.worst_cp_mm2_s, r.placement.nominal.worst_cp_mm2_s);
  EXPECT_LE(r.params.laser_on_time_limit_s, limits::kMaxLaserOnTimeS);
  EXPECT_EQ(r.cut.points, 11);
  EXPECT_EQ(r.input_sha256.size(), 5u);
  const auto j = TuneJson(r);
  EXPECT_EQ(j["schema"], "stemcut.tune/1");
  EXPECT_TRUE(j["placement"]["robust"]["lens_distance_mm"].is_number());
  // Bad config: an unknown key is named with its line.
  const auto dir = stemcut::testing::ScratchDir("tune_bad_config");
  o.harvester_path =
      stemcut::testing::WriteText(dir / "h.yaml", "lateral_speed_mm_s: 96\nlaser_power_w: 50\n");
  try {
    Tune(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("h.yaml:2 (laser_power_w): unknown key 'laser_power_w'"));
  }
}

}  // namespace
}  // namespace stemcut::tune
