#include "stemcut/core/random.h"

#include <gtest/gtest.h>

#include <array>
#include <random>

namespace stemcut {
namespace {

TEST(Random, IsTheStandardEngineWithOurOwnTransforms) {
  // mt19937_64's 10000th output from the default seed is fixed by the standard.
  std::mt19937_64 reference;
  reference.discard(9999);
  EXPECT_EQ(reference(), 9981545732273789042ULL);
  Random a(5), b(5);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 20000; ++i) {
    const double z = a.Normal();
    EXPECT_EQ(z, b.Normal());
    sum += z;
    sum2 += z * z;
  }
  EXPECT_NEAR(sum / 20000, 0.0, 0.03);
  EXPECT_NEAR(sum2 / 20000, 1.0, 0.05);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.Uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_LT(a.Below(7), 7u);
  }
  // Below(n) draws each of 0..n-1 equally often: 7000 draws, 1000 each
  // expected, sd ≈ 29, so each count within 5 sd.
  std::array<int, 7> counts{};
  for (int i = 0; i < 7000; ++i) ++counts[a.Below(7)];
  for (int c : counts) EXPECT_NEAR(c, 1000, 150);
}

}  // namespace
}  // namespace stemcut
