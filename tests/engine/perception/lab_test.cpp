#include "engine/perception/lab.h"

#include <gtest/gtest.h>

namespace affmap::engine::perception {
namespace {

// Reference values: the CIE formulas with the D65 white, as published in
// colour-science tables (e.g. Bruce Lindbloom's calculator).
TEST(Lab, WhiteIsL100AndNeutral) {
  const Lab w = srgb_to_lab(255, 255, 255);
  EXPECT_NEAR(w.l, 100.0, 0.01);
  EXPECT_NEAR(w.a, 0.0, 0.01);
  EXPECT_NEAR(w.b, 0.0, 0.01);
}

TEST(Lab, BlackIsZero) {
  const Lab k = srgb_to_lab(0, 0, 0);
  EXPECT_NEAR(k.l, 0.0, 1e-4);
  EXPECT_NEAR(k.a, 0.0, 1e-4);
  EXPECT_NEAR(k.b, 0.0, 1e-4);
}

TEST(Lab, PrimariesMatchReferenceValues) {
  const Lab r = srgb_to_lab(255, 0, 0);
  EXPECT_NEAR(r.l, 53.24, 0.02);
  EXPECT_NEAR(r.a, 80.09, 0.05);
  EXPECT_NEAR(r.b, 67.20, 0.05);
  const Lab g = srgb_to_lab(0, 255, 0);
  EXPECT_NEAR(g.l, 87.73, 0.02);
  EXPECT_NEAR(g.a, -86.18, 0.05);
  EXPECT_NEAR(g.b, 83.18, 0.05);
  const Lab b = srgb_to_lab(0, 0, 255);
  EXPECT_NEAR(b.l, 32.30, 0.02);
  EXPECT_NEAR(b.a, 79.19, 0.05);
  EXPECT_NEAR(b.b, -107.86, 0.05);
}

TEST(Lab, MidGreyUsesTheGammaCurve) {
  // sRGB 128 is 21.6% linear light, L* 53.59; without the gamma it would be ~76.
  const Lab m = srgb_to_lab(128, 128, 128);
  EXPECT_NEAR(m.l, 53.59, 0.02);
  EXPECT_NEAR(m.a, 0.0, 0.01);
  EXPECT_NEAR(m.b, 0.0, 0.01);
}

TEST(Lab, DarkValuesUseTheLinearSegments) {
  // sRGB 10: linear 10/255/12.92 = 0.003035, below (6/29)^3: L = 903.3·Y = 2.74.
  const Lab d = srgb_to_lab(10, 10, 10);
  EXPECT_NEAR(d.l, 2.74, 0.01);
}

}  // namespace
}  // namespace affmap::engine::perception
