#include "robot/sim/internal/catalogue.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "robot/sim/internal/draws.h"

namespace affmap::robot::sim::internal {
namespace {

using V = Eigen::Vector3f;

const core::Rgb kDark{22, 22, 24};
const core::Rgb kSilver{180, 185, 190};

/// A lighter shade (windows, lids): halfway to white.
core::Rgb lighter(core::Rgb c) {
  return {static_cast<std::uint8_t>((c.r + 255) / 2), static_cast<std::uint8_t>((c.g + 255) / 2),
          static_cast<std::uint8_t>((c.b + 255) / 2)};
}

}  // namespace

Top flat_top(const Thing& thing, float inset) {
  const Eigen::AlignedBox3f& b = thing.felt_box();
  const Eigen::Vector2f d = Eigen::Vector2f::Constant(inset);
  return {Eigen::AlignedBox2f(b.min().head<2>() + d, b.max().head<2>() - d), b.max().z()};
}

Thing cube(Rng& rng, const Palette& palette) {
  Thing t("cube");
  const float s = uniform(rng, 0.035, 0.06);
  const bool wooden = chance(rng, 0.5);
  const Look look{palette.draw(rng, wooden ? wood_colours() : object_colours()),
                  wooden ? Texture::wood : Texture::none};
  t.box(V(s, s, s), V(0, 0, 0.5f * s), look);
  t.density(wooden ? uniform(rng, 550, 750) : uniform(rng, 250, 500));
  t.friction(uniform(rng, 0.4, 0.65));
  t.restitution(uniform(rng, 0.1, 0.3));
  t.top = flat_top(t, 0.004f);
  return t;
}

Thing flat_box(Rng& rng, const Palette& palette) {
  Thing t("flat_box");
  const float x = uniform(rng, 0.07, 0.15), y = uniform(rng, 0.05, std::min(x, 0.10f)),
              z = uniform(rng, 0.02, 0.045);
  const Look look{palette.draw(rng)};
  t.box(V(x, y, z), V(0, 0, 0.5f * z), look);
  if (chance(rng, 0.35)) {  // a lid of another colour, 1 mm proud
    t.box(V(x + 0.002f, y + 0.002f, 0.008f), V(0, 0, z - 0.004f), seen_only({palette.draw(rng)}));
  }
  t.density(uniform(rng, 200, 600));
  t.friction(uniform(rng, 0.35, 0.6));
  t.restitution(uniform(rng, 0.1, 0.3));
  t.top = flat_top(t, 0.005f);
  return t;
}

Thing tall_box(Rng& rng, const Palette& palette) {
  Thing t("tall_box");
  const float x = uniform(rng, 0.04, 0.07), y = uniform(rng, 0.04, 0.07);
  const float z = uniform(rng, std::max(0.10, 2.0 * std::max(x, y)), 0.16);
  t.box(V(x, y, z), V(0, 0, 0.5f * z), {palette.draw(rng)});
  if (chance(rng, 0.5)) {  // a printed band around its middle
    t.box(V(x + 0.002f, y + 0.002f, 0.3f * z), V(0, 0, 0.5f * z), seen_only({palette.draw(rng)}));
  }
  t.density(uniform(rng, 150, 350));
  t.friction(uniform(rng, 0.35, 0.55));
  t.restitution(uniform(rng, 0.1, 0.25));
  return t;
}

Thing can(Rng& rng, const Palette& palette) {
  Thing t("can");
  const float r = uniform(rng, 0.028, 0.04), h = uniform(rng, 0.065, 0.12);
  t.cylinder(r, h, V(0, 0, 0.5f * h), {palette.draw(rng)});
  t.cylinder(r - 0.002f, 0.003f, V(0, 0, h - 0.001f), seen_only({kSilver}));
  t.mass(chance(rng, 0.7) ? uniform(rng, 0.2, 0.45) : uniform(rng, 0.02, 0.05));  // full or empty
  t.friction(uniform(rng, 0.3, 0.5));
  t.restitution(uniform(rng, 0.1, 0.3));
  return t;
}

Thing ball(Rng& rng, const Palette& palette) {
  Thing t("ball");
  const float r = uniform(rng, 0.025, 0.045);
  t.sphere(r, V(0, 0, r), {palette.draw(rng, chance(rng, 0.5) ? toy_colours() : object_colours())});
  t.mass(uniform(rng, 0.03, 0.2));
  t.friction(uniform(rng, 0.6, 0.9));
  t.restitution(uniform(rng, 0.3, 0.7));
  return t;
}

BowlSpec draw_bowl(Rng& rng, const Palette& palette) {
  BowlSpec s;
  s.rim = uniform(rng, 0.06, 0.085);
  s.height = uniform(rng, 0.04, 0.06);
  s.base = s.rim * uniform(rng, 0.55, 0.65);
  s.wall = uniform(rng, 0.004, 0.006);
  s.colour = palette.draw(rng);
  const bool ceramic = chance(rng, 0.7);
  s.mass = ceramic ? uniform(rng, 0.18, 0.35) : uniform(rng, 0.04, 0.1);
  s.friction = ceramic ? uniform(rng, 0.5, 0.7) : uniform(rng, 0.4, 0.6);
  return s;
}

Thing build_bowl(const BowlSpec& s) {
  Thing t("bowl");
  t.bowl(s.rim, s.height, s.base, s.wall, {s.colour});
  t.mass(s.mass);
  t.friction(s.friction);
  t.restitution(0.15);
  return t;
}

Thing bowl(Rng& rng, const Palette& palette) { return build_bowl(draw_bowl(rng, palette)); }

MugSpec draw_mug(Rng& rng, const Palette& palette) {
  MugSpec s;
  s.radius = uniform(rng, 0.035, 0.045);
  s.height = uniform(rng, 0.08, 0.105);
  s.colour = palette.draw(rng);
  s.mass = uniform(rng, 0.25, 0.4);
  s.friction = uniform(rng, 0.5, 0.7);
  return s;
}

Thing build_mug(const MugSpec& s) {
  Thing t("mug");
  t.cylinder(s.radius, s.height, V(0, 0, 0.5f * s.height), {s.colour});
  // The handle, 4 mm into the wall so that the two are one solid.
  t.box(V(0.012f, 0.02f, 0.5f * s.height), V(0, s.radius + 0.006f, 0.52f * s.height), {s.colour});
  t.mass(s.mass);
  t.friction(s.friction);
  t.restitution(0.15);
  return t;
}

Thing mug(Rng& rng, const Palette& palette) { return build_mug(draw_mug(rng, palette)); }

Thing plate(Rng& rng, const Palette& palette) {
  Thing t("plate");
  const float r = uniform(rng, 0.09, 0.125), h = uniform(rng, 0.014, 0.02);
  static const std::vector<core::Rgb> china = {{245, 245, 240}, {240, 232, 210}, {200, 220, 235}};
  const core::Rgb colour = chance(rng, 0.6) ? jitter(rng, one_of(rng, china), 6) : palette.draw(rng);
  // Seen as a disc, felt as the square inscribed in it: a box meets the
  // table and what stands on it without the general convex collision.
  t.cylinder(r, h, V(0, 0, 0.5f * h), seen_only({colour}));
  const float side = std::sqrt(2.0f) * r - 0.002f;
  t.box(V(side, side, h), V(0, 0, 0.5f * h), felt_only({colour}));
  t.mass(uniform(rng, 0.3, 0.6));
  t.friction(uniform(rng, 0.4, 0.6));
  t.restitution(0.1);
  t.top = flat_top(t, 0.006f);
  return t;
}

BrickSpec draw_brick(Rng& rng, const Palette& palette) {
  BrickSpec s;
  static const std::vector<int> lengths = {2, 2, 3, 4, 4, 6};
  s.studs = one_of(rng, lengths);
  s.height = chance(rng, 0.25) ? 0.0096f : 0.0192f;
  s.colour = palette.draw(rng, toy_colours());
  return s;
}

Thing build_brick(const BrickSpec& s) {
  Thing t("brick");
  const float x = kStudPitch * static_cast<float>(s.studs), y = 2.0f * kStudPitch;
  t.box(V(x, y, s.height), V(0, 0, 0.5f * s.height), {s.colour});
  // Studs: seen, not simulated (bricks stack flat on one another).
  for (int i = 0; i < s.studs; ++i) {
    for (int j = 0; j < 2; ++j) {
      const float sx = (static_cast<float>(i) - 0.5f * static_cast<float>(s.studs - 1)) * kStudPitch;
      const float sy = (static_cast<float>(j) - 0.5f) * kStudPitch;
      t.cylinder(0.0047f, 0.0045f, V(sx, sy, s.height + 0.00225f), seen_only({s.colour}));
    }
  }
  t.density(600);
  t.friction(0.5);
  t.restitution(0.2);
  t.top = flat_top(t, 0.002f);
  return t;
}

Thing brick(Rng& rng, const Palette& palette) { return build_brick(draw_brick(rng, palette)); }

Thing toy_car(Rng& rng, const Palette& palette) {
  Thing t("toy_car");
  const float s = uniform(rng, 0.8, 1.15);
  const core::Rgb body = palette.draw(rng, toy_colours());
  t.box(V(0.14f, 0.07f, 0.03f) * s, V(0, 0, 0.028f) * s, {body});
  t.box(V(0.06f, 0.062f, 0.025f) * s, V(-0.01f, 0, 0.0555f) * s, {lighter(body)});
  for (float wx : {-0.045f, 0.045f}) {
    for (float wy : {-0.039f, 0.039f}) {
      t.cylinder(0.014f * s, 0.012f * s, V(wx, wy, 0.014f) * s, seen_only({kDark}), V(90, 0, 0));
    }
  }
  // It stands on a chassis the camera does not see (the wheels are seen only).
  t.box(V(0.12f, 0.06f, 0.016f) * s, V(0, 0, 0.008f) * s, felt_only({body}));
  t.mass(uniform(rng, 0.05, 0.15));
  t.friction(uniform(rng, 0.5, 0.7));
  t.restitution(0.2);
  return t;
}

Thing locomotive(Rng& rng, const Palette& palette) {
  Thing t("locomotive");
  const float s = uniform(rng, 0.85, 1.15);
  const core::Rgb body = palette.draw(rng, toy_colours());
  const core::Rgb trim = chance(rng, 0.5) ? core::Rgb{40, 40, 40} : palette.draw(rng, toy_colours());
  t.box(V(0.14f, 0.05f, 0.03f) * s, V(0, 0, 0.025f) * s, {body});
  t.cylinder(0.02f * s, 0.09f * s, V(0.025f, 0, 0.06f) * s, {body}, V(0, 90, 0));
  t.box(V(0.04f, 0.05f, 0.045f) * s, V(-0.045f, 0, 0.0625f) * s, {trim});
  t.cylinder(0.008f * s, 0.02f * s, V(0.055f, 0, 0.09f) * s, seen_only({trim}));
  for (float wx : {-0.045f, 0.045f}) {
    for (float wy : {-0.029f, 0.029f}) {
      t.cylinder(0.012f * s, 0.008f * s, V(wx, wy, 0.012f) * s, seen_only({kDark}), V(90, 0, 0));
    }
  }
  t.box(V(0.12f, 0.046f, 0.012f) * s, V(0, 0, 0.006f) * s, felt_only({body}));
  t.mass(uniform(rng, 0.08, 0.2));
  t.friction(uniform(rng, 0.45, 0.65));
  t.restitution(0.2);
  return t;
}

BookSpec draw_book(Rng& rng, const Palette& palette) {
  BookSpec s;
  const float x = uniform(rng, 0.13, 0.22), y = uniform(rng, 0.10, std::min(x - 0.02f, 0.16f)),
              z = uniform(rng, 0.012, 0.04);
  s.size = V(x, y, z);
  s.cover = palette.draw(rng);
  s.pages = jitter(rng, {235, 228, 205}, 8);
  s.density = uniform(rng, 600, 850);
  s.friction = uniform(rng, 0.4, 0.6);
  return s;
}

Thing build_book(const BookSpec& s) {
  Thing t("book");
  const float x = s.size.x(), y = s.size.y(), z = s.size.z();
  // Felt as one block; seen as covers and a spine around the pages, which
  // are recessed 2.5 mm on the three open sides.
  t.box(s.size, V(0, 0, 0.5f * z), felt_only({s.cover}));
  t.box(V(x, y, 0.002f), V(0, 0, z - 0.001f), seen_only({s.cover}));
  t.box(V(x, y, 0.002f), V(0, 0, 0.001f), seen_only({s.cover}));
  t.box(V(x, 0.002f, z), V(0, -0.5f * y + 0.001f, 0.5f * z), seen_only({s.cover}));
  t.box(V(x - 0.005f, y - 0.0045f, z - 0.004f), V(0, -0.00025f, 0.5f * z), seen_only({s.pages}));
  t.density(s.density);
  t.friction(s.friction);
  t.restitution(0.05);
  t.top = flat_top(t, 0.005f);
  return t;
}

Thing book(Rng& rng, const Palette& palette) { return build_book(draw_book(rng, palette)); }

Thing coaster(Rng& rng, const Palette& palette) {
  Thing t("coaster");
  const bool cork = chance(rng, 0.5);
  const Look look{cork ? jitter(rng, {190, 150, 100}, 10) : palette.draw(rng),
                  cork ? Texture::speckle : Texture::none};
  const float h = uniform(rng, 0.004, 0.007);
  if (chance(rng, 0.6)) {
    const float r = uniform(rng, 0.042, 0.05);
    t.cylinder(r, h, V(0, 0, 0.5f * h), seen_only(look));
    const float side = std::sqrt(2.0f) * r - 0.002f;
    t.box(V(side, side, h), V(0, 0, 0.5f * h), felt_only(look));
  } else {
    const float side = uniform(rng, 0.09, 0.1);
    t.box(V(side, side, h), V(0, 0, 0.5f * h), look);
  }
  t.mass(uniform(rng, 0.01, 0.03));
  t.friction(uniform(rng, 0.6, 0.8));
  t.restitution(0.05);
  t.top = flat_top(t, 0.004f);
  return t;
}

Thing tray(Rng& rng, const Palette& palette) {
  Thing t("tray");
  // Long along its x; the layout turns it across the table (see groups).
  const float l = uniform(rng, 0.26, 0.34), w = uniform(rng, 0.17, 0.22);
  constexpr float kBase = 0.01f, kRim = 0.008f, kHeight = 0.035f;
  const bool wooden = chance(rng, 0.4);
  const Look look{palette.draw(rng, wooden ? wood_colours() : object_colours()),
                  wooden ? Texture::wood : Texture::none};
  t.box(V(l - 2 * kRim, w - 2 * kRim, kBase), V(0, 0, 0.5f * kBase), look);
  for (float sy : {-1.0f, 1.0f}) t.box(V(l, kRim, kHeight), V(0, sy * 0.5f * (w - kRim), 0.5f * kHeight), look);
  for (float sx : {-1.0f, 1.0f}) {
    t.box(V(kRim, w - 2 * kRim, kHeight), V(sx * 0.5f * (l - kRim), 0, 0.5f * kHeight), look);
  }
  t.mass(uniform(rng, 0.3, 0.6));
  t.friction(uniform(rng, 0.4, 0.6));
  t.restitution(0.1);
  const Eigen::Vector2f inner(0.5f * l - kRim - 0.005f, 0.5f * w - kRim - 0.005f);
  t.top = Top{Eigen::AlignedBox2f(-inner, inner), kBase};
  return t;
}

Thing cast_iron_pot(Rng& rng, const Palette&) {
  Thing t("cast_iron_pot");
  // Enamelled cast iron: 6–8.5 kg, more than the arm's 20 N push overcomes
  // (μ m g ≥ 0.55 × 6 × 9.8 = 32 N) and more than its 25 N lift raises.
  static const std::vector<core::Rgb> enamel = {{200, 40, 30}, {230, 110, 30}, {30, 70, 150}, {40, 110, 70},
                                                {230, 220, 200}, {70, 70, 72}, {130, 30, 50}};
  const core::Rgb colour = jitter(rng, one_of(rng, enamel), 8);
  const float r = uniform(rng, 0.085, 0.105), h = uniform(rng, 0.08, 0.11);
  t.cylinder(r, h, V(0, 0, 0.5f * h), {colour});
  t.cylinder(r + 0.003f, 0.012f, V(0, 0, h + 0.006f), {colour});
  t.cylinder(0.015f, 0.02f, V(0, 0, h + 0.022f), seen_only({{50, 50, 52}}));
  for (float sx : {-1.0f, 1.0f}) t.box(V(0.03f, 0.05f, 0.015f), V(sx * (r + 0.013f), 0, 0.8f * h), {colour});
  t.mass(uniform(rng, 6.0, 8.5));
  t.friction(uniform(rng, 0.55, 0.75));
  t.restitution(0.05);
  return t;
}

Thing stone_block(Rng& rng, const Palette&) {
  Thing t("stone_block");
  static const std::vector<core::Rgb> stones = {{150, 150, 150}, {120, 115, 110}, {190, 180, 165},
                                                {90, 90, 95},    {170, 140, 110}};
  const float x = uniform(rng, 0.16, 0.19), y = uniform(rng, 0.14, 0.17), z = uniform(rng, 0.09, 0.10);
  const V size(x, y, z);
  t.box(size, V(0, 0, 0.5f * size.z()), {jitter(rng, one_of(rng, stones), 8), Texture::speckle});
  // Granite is ~2800 kg/m³; at least 6 kg (see cast_iron_pot). Its height
  // stays under its half width × 1.4, so the push does not tip it either.
  t.mass(std::max(6.0, 2800.0 * size.prod()));
  t.friction(uniform(rng, 0.6, 0.8));
  t.restitution(0.05);
  t.top = flat_top(t, 0.01f);
  return t;
}

const std::vector<Kind>& catalogue() {
  static const std::vector<Kind> kinds = {
      {"cube", false, &cube},
      {"flat_box", false, &flat_box},
      {"tall_box", false, &tall_box},
      {"can", false, &can},
      {"ball", false, &ball},
      {"bowl", false, &bowl},
      {"mug", false, &mug},
      {"plate", false, &plate},
      {"brick", false, &brick},
      {"toy_car", false, &toy_car},
      {"locomotive", false, &locomotive},
      {"book", false, &book},
      {"coaster", false, &coaster},
      {"tray", false, &tray},
      {"cast_iron_pot", false, &cast_iron_pot},
      {"stone_block", false, &stone_block},
      {"bottle", true, &bottle},
      {"dumbbell", true, &dumbbell},
      {"toy_duck", true, &toy_duck},
      {"teapot", true, &teapot},
      {"l_bracket", true, &l_bracket},
  };
  return kinds;
}

const Kind& kind(const std::string& name) {
  std::string names;
  for (const Kind& k : catalogue()) {
    if (name == k.name) return k;
    names += (names.empty() ? "" : ", ") + std::string(k.name);
  }
  throw Error("no object kind \"" + name + "\" (" + names + ")");
}

}  // namespace affmap::robot::sim::internal
