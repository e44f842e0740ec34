#include <gtest/gtest.h>

#include <cmath>

#include "stemcut/models/all_models.h"

namespace stemcut::models {
namespace {

TEST(Models, EveryModelPeaksAtDStarWithValueCStar) {
  for (const ModelInfo& m : AllModels()) {
    std::vector<double> p(m.params.size(), 2.0);
    p[kCStarIndex] = 1.4;
    p[kDStarIndex] = 0.9;
    EXPECT_EQ(m.params[kCStarIndex].name, "c_star_mm2_s") << m.name;
    EXPECT_EQ(m.params[kDStarIndex].name, "d_star_mm") << m.name;
    EXPECT_NEAR(m.evaluate(p.data(), 0.9), 1.4, 1e-12) << m.name;
    for (double d : {0.3, 0.6, 0.85, 0.95, 1.3, 2.0}) {
      EXPECT_LT(m.evaluate(p.data(), d), 1.4) << m.name << " at " << d;
    }
  }
}

TEST(Models, HandComputedValues) {
  const double lognormal[] = {1.0, 1.0, 0.5};
  // exp(-ln(2)² / (2 · 0.25)) = exp(-0.960906) = 0.382546.
  EXPECT_NEAR(FindModel("lognormal")->evaluate(lognormal, 2.0), 0.382546, 1e-6);
  const double gamma[] = {1.0, 1.0, 2.0};
  // 2² · exp(2 · (1 - 2)) = 4 e⁻² = 0.541341.
  EXPECT_NEAR(FindModel("gamma")->evaluate(gamma, 2.0), 0.541341, 1e-6);
  const double rational[] = {1.0, 1.0};
  EXPECT_NEAR(FindModel("rational")->evaluate(rational, 2.0), 0.8, 1e-12);
  const double blowoff[] = {1.0, 1.0};
  // 2 · (1 + ln(1/2)) = 0.613706; clamped to 0 past D = e · d_star.
  EXPECT_NEAR(FindModel("blowoff")->evaluate(blowoff, 2.0), 0.613706, 1e-6);
  EXPECT_EQ(FindModel("blowoff")->evaluate(blowoff, 3.0), 0.0);
}

TEST(Models, LookupByName) {
  EXPECT_EQ(FindModel("nope"), nullptr);
  EXPECT_EQ(ModelNamesList(), "lognormal, gamma, rational, blowoff");
  EXPECT_EQ(FindModel("gamma")->ParamIndex("n"), 2);
  EXPECT_EQ(FindModel("gamma")->ParamIndex("zz"), -1);
}

}  // namespace
}  // namespace stemcut::models
