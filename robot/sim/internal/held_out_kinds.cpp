// The held-out kinds: they appear only in the novel families' scenes
// (scene_generator.h), never in a tuning or evaluation scene.

#include <cmath>

#include "robot/sim/internal/catalogue.h"
#include "robot/sim/internal/draws.h"

namespace affmap::robot::sim::internal {
namespace {

using V = Eigen::Vector3f;

}  // namespace

Thing bottle(Rng& rng, const Palette& palette) {
  Thing t("bottle", true);
  static const std::vector<core::Rgb> glass = {{40, 120, 60}, {110, 60, 25}, {180, 210, 220}, {60, 90, 140}};
  const core::Rgb colour = chance(rng, 0.6) ? jitter(rng, one_of(rng, glass), 8) : palette.draw(rng);
  const float r = uniform(rng, 0.03, 0.04), h = uniform(rng, 0.12, 0.17);
  const float neck_r = uniform(rng, 0.011, 0.015), neck_h = uniform(rng, 0.03, 0.05);
  t.cylinder(r, h, V(0, 0, 0.5f * h), {colour});
  t.cylinder(0.7f * r, 0.02f, V(0, 0, h + 0.01f), {colour});
  t.cylinder(neck_r, neck_h, V(0, 0, h + 0.02f + 0.5f * neck_h), {colour});
  t.cylinder(neck_r + 0.0015f, 0.012f, V(0, 0, h + 0.02f + neck_h + 0.004f), seen_only({palette.draw(rng)}));
  if (chance(rng, 0.6)) t.cylinder(r + 0.001f, 0.4f * h, V(0, 0, 0.5f * h), seen_only({palette.draw(rng)}));
  t.mass(uniform(rng, 0.3, 0.9));
  t.friction(uniform(rng, 0.35, 0.5));
  t.restitution(0.1);
  return t;
}

Thing dumbbell(Rng& rng, const Palette& palette) {
  Thing t("dumbbell", true);
  // 2.8–3.6 kg: the 20 N push slides it (μ m g ≤ 0.5 × 3.6 × 9.8 = 18 N),
  // the 25 N lift cannot raise it.
  const float a = uniform(rng, 0.055, 0.075), l = uniform(rng, 0.09, 0.12), r = uniform(rng, 0.012, 0.016);
  static const std::vector<core::Rgb> heads = {{60, 60, 64}, {240, 130, 170}, {60, 110, 200}, {60, 170, 90},
                                               {130, 70, 170}};
  const core::Rgb head = chance(rng, 0.8) ? jitter(rng, one_of(rng, heads), 8) : palette.draw(rng);
  for (float sy : {-1.0f, 1.0f}) t.box(V(a, a, a), V(0, sy * 0.5f * (l + a), 0.5f * a), {head});
  t.capsule(r, l, V(0, 0, 0.5f * a), {{180, 185, 190}}, V(90, 0, 0));
  t.mass(uniform(rng, 2.8, 3.6));
  t.friction(uniform(rng, 0.4, 0.5));
  t.restitution(0.05);
  return t;
}

Thing toy_duck(Rng& rng, const Palette& palette) {
  Thing t("toy_duck", true);
  const float r = uniform(rng, 0.03, 0.042);
  const core::Rgb body = chance(rng, 0.7) ? jitter(rng, {245, 210, 20}, 10) : palette.draw(rng, toy_colours());
  // Seen as spheres; felt as a flat-bottomed block inside the body, so that
  // it sits instead of rolling (its head moves the centre of mass forward).
  t.sphere(r, V(0, 0, r), seen_only({body}));
  t.sphere(0.6f * r, V(0.45f * r, 0, 1.75f * r), seen_only({body}));
  t.box(V(0.4f * r, 0.35f * r, 0.15f * r), V(0.45f * r + 0.62f * r, 0, 1.7f * r), seen_only({{240, 120, 20}}));
  t.box(V(1.3f * r, 1.1f * r, 1.25f * r), V(0, 0, 0.625f * r), felt_only({body}));
  t.mass(uniform(rng, 0.02, 0.06));
  t.friction(0.8);
  t.restitution(0.4);
  return t;
}

Thing teapot(Rng& rng, const Palette& palette) {
  Thing t("teapot", true);
  const float r = uniform(rng, 0.055, 0.07), h = uniform(rng, 0.07, 0.09);
  static const std::vector<core::Rgb> ceramic = {{245, 245, 240}, {240, 232, 210}, {40, 80, 160}, {170, 40, 40},
                                                 {60, 120, 80},   {120, 75, 40}};
  const core::Rgb colour = chance(rng, 0.7) ? jitter(rng, one_of(rng, ceramic), 8) : palette.draw(rng);
  t.cylinder(r, h, V(0, 0, 0.5f * h), {colour});
  t.cylinder(0.6f * r, 0.012f, V(0, 0, h + 0.006f), {colour});
  t.sphere(0.011f, V(0, 0, h + 0.02f), seen_only({colour}));
  // The spout leans out at 45°, its lower end inside the body.
  t.capsule(0.009f, 0.055f, V(r + 0.018f, 0, 0.45f * h), {colour}, V(0, 45, 0));
  // The handle: a bar held by two arms.
  t.box(V(0.01f, 0.016f, 0.55f * h), V(-(r + 0.022f), 0, 0.55f * h), {colour});
  for (float z : {0.275f * h + 0.005f, 0.825f * h - 0.005f}) {
    t.box(V(0.026f, 0.016f, 0.01f), V(-(r + 0.009f), 0, z), {colour});
  }
  t.mass(uniform(rng, 0.5, 0.9));
  t.friction(uniform(rng, 0.5, 0.65));
  t.restitution(0.1);
  return t;
}

Thing l_bracket(Rng& rng, const Palette& palette) {
  Thing t("l_bracket", true);
  static const std::vector<core::Rgb> finishes = {{170, 175, 180}, {45, 45, 48}, {200, 180, 80}, {150, 60, 45}};
  const core::Rgb colour = chance(rng, 0.8) ? jitter(rng, one_of(rng, finishes), 8) : palette.draw(rng);
  const float w = uniform(rng, 0.025, 0.05);
  if (chance(rng, 0.7)) {
    // Standing: a base plate and an upright at one end (the centre of mass
    // stays over the base: the upright weighs at most 1.7 bases).
    const float l = uniform(rng, 0.06, 0.12), th = uniform(rng, 0.004, 0.007), up = uniform(rng, 0.05, 0.10);
    t.box(V(l, w, th), V(0, 0, 0.5f * th), {colour});
    t.box(V(th, w, up), V(0.5f * (l - th), 0, th + 0.5f * up), {colour});
  } else {
    // Lying: an L of a thick angle profile.
    const float la = uniform(rng, 0.08, 0.13), lb = uniform(rng, 0.06, 0.10), th = uniform(rng, 0.012, 0.02);
    t.box(V(la, w, th), V(0, 0, 0.5f * th), {colour});
    t.box(V(w, lb, th), V(0.5f * (la - w), 0.5f * (lb - w), 0.5f * th), {colour});
  }
  t.density(7850);  // steel
  t.friction(uniform(rng, 0.3, 0.45));
  t.restitution(0.1);
  return t;
}

}  // namespace affmap::robot::sim::internal
