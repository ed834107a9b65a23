#include "engine/perception/screen_locator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;

using Corners = std::array<Eigen::Vector2f, 4>;  // pixels, in order around the quadrilateral

const core::Rgb kRed{210, 30, 30}, kGreen{30, 200, 60}, kBezel{28, 28, 30}, kWhite{238, 238, 234};

/// A 512 × 424 wooden table: tan, low saturation, streaked.
core::Image table() {
  core::Image im(512, 424);
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const int streak = ((x / 3 + y * 2) % 17) - 8;
      im.set(x, y, {static_cast<std::uint8_t>(196 + streak), static_cast<std::uint8_t>(168 + streak),
                    static_cast<std::uint8_t>(128 + streak)});
    }
  }
  return im;
}

bool inside(const Corners& q, float x, float y) {
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2f a = q[i], b = q[(i + 1) % 4];
    const float cross = (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x());
    const int s = cross > 0 ? 1 : cross < 0 ? -1 : 0;
    if (s != 0 && sign != 0 && s != sign) return false;
    if (s != 0) sign = s;
  }
  return true;
}

void fill(core::Image& im, const Corners& q, core::Rgb colour) {
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      if (inside(q, x + 0.5f, y + 0.5f)) im.set(x, y, colour);
    }
  }
}

Corners rect(float x, float y, float w, float h) { return {{{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}}}; }

Corners grown(const Corners& q, float by) {
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  for (const auto& p : q) centre += p / 4.0f;
  Corners out;
  for (int i = 0; i < 4; ++i) out[i] = q[i] + (q[i] - centre).normalized() * by;
  return out;
}

void disc(core::Image& im, float cx, float cy, float r, core::Rgb colour) {
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      if ((x + 0.5f - cx) * (x + 0.5f - cx) + (y + 0.5f - cy) * (y + 0.5f - cy) <= r * r) im.set(x, y, colour);
    }
  }
}

/// The display: `screen` (the status quadrilateral) in a dark bezel.
void display(core::Image& im, const Corners& screen, core::Rgb colour = kRed, float bezel = 14) {
  fill(im, grown(screen, bezel), kBezel);
  fill(im, screen, colour);
}

/// A panel of round caps in white housings, like the kitchen's.
void caps(core::Image& im, float x, float y, int n, float r) {
  fill(im, rect(x - 10, y - 20, n * 4 * r + 20, 40 + 2 * r), {150, 154, 165});
  for (int i = 0; i < n; ++i) {
    const float cx = x + r * 2 + i * 4 * r;
    fill(im, rect(cx - 1.6f * r, y - 1.6f * r + r, 3.2f * r, 3.2f * r), kWhite);
    disc(im, cx, y + r, r, i % 2 ? kGreen : kRed);
  }
}

void noise(core::Image& im, float sigma, double salt, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, sigma);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::uint8_t& v : im.rgb) {
    const double roll = u(rng);
    if (roll < salt / 2) v = 0;
    else if (roll < salt) v = 255;
    else v = static_cast<std::uint8_t>(std::clamp(v + n(rng), 0.0f, 255.0f));
  }
}

/// Share of the pixels of `truth` (axis-aligned bounds of the status
/// quadrilateral) covered by `found`, and of `found` covered by `truth`.
double overlap(const ScreenRegion& found, const Corners& q) {
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const auto& p : q) x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  const float ix = std::max(0.0f, std::min<float>(x1, found.x + found.width) - std::max<float>(x0, found.x));
  const float iy = std::max(0.0f, std::min<float>(y1, found.y + found.height) - std::max<float>(y0, found.y));
  const float inter = ix * iy, truth = (x1 - x0) * (y1 - y0), area = static_cast<float>(found.width * found.height);
  return inter / std::max(truth, area);
}

ScreenState read_at(const core::Image& im, const ScreenLocation& where) {
  ScreenOptions o;
  o.region = *where.region;
  return read_screen(im, o).state;
}

TEST(ScreenLocator, FindsTheDisplayAtSeveralPlacesAndSizes) {
  const std::vector<Corners> screens = {
      rect(100, 80, 96, 44),  // the kitchen's, about
      rect(330, 40, 150, 80),
      rect(30, 300, 40, 24),  // small and far
      // Perspective: a display turned away, seen from above.
      {{{260, 220}, {380, 205}, {372, 268}, {268, 290}}},
      {{{60, 150}, {170, 160}, {160, 215}, {50, 200}}},
  };
  for (const Corners& screen : screens) {
    for (const core::Rgb colour : {kRed, kGreen}) {
      SCOPED_TRACE(::testing::Message() << "screen at " << screen[0].transpose() << ", green " << (colour.g > 100));
      core::Image im = table();
      display(im, screen, colour);
      const std::vector<std::uint8_t> pixels = im.rgb;
      const ScreenLocation where = locate_screen(im, ScreenOptions{});
      EXPECT_EQ(im.rgb, pixels) << "the image is read, never filtered in place";
      ASSERT_TRUE(where.region) << where.why_not;
      EXPECT_GT(overlap(*where.region, screen), 0.9);
      EXPECT_EQ(where.colour, colour.g > 100 ? ScreenState::green : ScreenState::red);
      EXPECT_EQ(read_at(im, where), where.colour);
    }
  }
}

TEST(ScreenLocator, TakesTheDisplayNotTheButtonCapsNorALargerRedBox) {
  core::Image im = table();
  const Corners screen = rect(90, 80, 100, 46);
  display(im, screen);
  caps(im, 280, 110, 5, 9);  // discs of 254 px in white housings
  // A red box bigger than the display, lying on the table: two faces, lit differently.
  fill(im, rect(330, 220, 130, 80), {200, 28, 28});
  fill(im, rect(330, 300, 130, 24), {150, 20, 22});
  // A large red cap on the dark bezel-like panel: dark all round, but round.
  fill(im, rect(20, 280, 90, 90), kBezel);
  disc(im, 65, 325, 28, kRed);
  const ScreenLocation where = locate_screen(im, ScreenOptions{});
  ASSERT_TRUE(where.region) << where.why_not;
  EXPECT_GT(overlap(*where.region, screen), 0.9);
  // The box is the largest candidate and is turned down for its surround,
  // the big cap for its shape; the small caps are under min_area.
  ASSERT_EQ(where.candidates.size(), 3u);
  EXPECT_GT(where.candidates[0].area, 10000);
  EXPECT_EQ(where.candidates[0].rejected.rfind("no dark bezel around it", 0), 0u) << where.candidates[0].rejected;
  const auto cap = std::find_if(where.candidates.begin(), where.candidates.end(),
                                [](const ScreenCandidate& c) { return c.box.x > 30 && c.box.x < 40; });
  ASSERT_NE(cap, where.candidates.end());
  EXPECT_LT(cap->quad_fill, 0.75f);
  EXPECT_EQ(cap->rejected.rfind("it fills its quadrilateral", 0), 0u) << cap->rejected;
}

TEST(ScreenLocator, ABoxShowingThreeRedFacesIsNoDisplayEvenOnADarkFloor) {
  core::Image im(512, 424);
  for (int y = 0; y < 424; ++y) {
    for (int x = 0; x < 512; ++x) im.set(x, y, {30, 30, 34});
  }
  // A cube seen from a corner: a hexagon of three rhombi, shaded apart.
  const Eigen::Vector2f c(250, 200);
  std::array<Eigen::Vector2f, 6> v;
  for (int k = 0; k < 6; ++k) {
    const float a = static_cast<float>(M_PI) * (90.0f + 60.0f * static_cast<float>(k)) / 180.0f;
    v[k] = c + 70.0f * Eigen::Vector2f(std::cos(a), -std::sin(a));
  }
  fill(im, {{c, v[0], v[1], v[2]}}, {220, 30, 30});
  fill(im, {{c, v[2], v[3], v[4]}}, {170, 24, 24});
  fill(im, {{c, v[4], v[5], v[0]}}, {120, 18, 18});
  const ScreenLocation where = locate_screen(im, ScreenOptions{});
  EXPECT_FALSE(where.region);
  ASSERT_EQ(where.candidates.size(), 1u);
  EXPECT_LT(where.candidates[0].quad_fill, 0.75f);
  EXPECT_EQ(where.why_not.rfind("1 red or green region, none a display: red ", 0), 0u) << where.why_not;
}

TEST(ScreenLocator, NoiseAndPartialOcclusionDoNotHideIt) {
  const Corners screen = rect(150, 120, 100, 46);
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    core::Image im = table();
    display(im, screen);
    caps(im, 300, 200, 5, 9);
    noise(im, 20.0f, 0.02, seed);
    const ScreenLocation where = locate_screen(im, ScreenOptions{});
    ASSERT_TRUE(where.region) << where.why_not;
    EXPECT_GT(overlap(*where.region, screen), 0.85);
    EXPECT_EQ(read_at(im, where), ScreenState::red);
  }
  // A grey mug in front of the lower left corner: a fifth of the display hidden.
  core::Image im = table();
  display(im, screen);
  fill(im, rect(135, 140, 45, 60), {120, 120, 125});
  const ScreenLocation where = locate_screen(im, ScreenOptions{});
  ASSERT_TRUE(where.region) << where.why_not;
  EXPECT_GT(overlap(*where.region, screen), 0.8);
  EXPECT_EQ(read_at(im, where), ScreenState::red);
}

TEST(ScreenLocator, NoDisplaySaysWhy) {
  core::Image im = table();
  EXPECT_EQ(locate_screen(im, ScreenOptions{}).why_not, "no red or green region of 300 pixels or more");
  caps(im, 100, 100, 5, 9);
  const ScreenLocation small = locate_screen(im, ScreenOptions{});
  EXPECT_FALSE(small.region);
  EXPECT_EQ(small.why_not.rfind("no red or green region of 300 pixels or more (the largest has ", 0), 0u)
      << small.why_not;
  fill(im, rect(300, 250, 120, 70), kRed);  // a red box on the table
  const ScreenLocation box = locate_screen(im, ScreenOptions{});
  EXPECT_FALSE(box.region);
  // 8400 px less the corners the median filter rounds off.
  EXPECT_EQ(box.why_not.rfind("1 red or green region, none a display: red 83", 0), 0u) << box.why_not;
  EXPECT_NE(box.why_not.find(" px at x 300, y 250, 120x70 (quadrilateral 0.9"), std::string::npos) << box.why_not;
  EXPECT_NE(box.why_not.find(": no dark bezel around it"), std::string::npos) << box.why_not;
  // Without the bezel test the box would do.
  ScreenOptions no_bezel;
  no_bezel.locate.min_bezel_fraction = 0;
  EXPECT_TRUE(locate_screen(im, no_bezel).region);
}

/// A cloud registered with `im`: every pixel at 1 m, except those of `far`
/// at 2 m.
core::Cloud registered(const core::Image& im, const Corners& far) {
  core::Cloud c;
  c.width = static_cast<std::uint32_t>(im.width);
  c.height = static_cast<std::uint32_t>(im.height);
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      core::Point p;
      p.z = inside(far, x + 0.5f, y + 0.5f) ? 2.0f : 1.0f;
      p.x = (x - 256) * p.z / 365.0f;
      p.y = (y - 212) * p.z / 365.0f;
      c.points.push_back(p);
    }
  }
  return c;
}

TEST(ScreenLocator, WithinTheWorkspaceOnlyThePixelsOfPointsInsideCount) {
  core::Image im = table();
  const Corners screen = rect(90, 80, 100, 46), decoy = rect(330, 60, 150, 70);
  display(im, screen);
  display(im, decoy, kGreen);  // a larger display, behind the workspace
  const core::Cloud cloud = registered(im, grown(decoy, 16));
  ScreenOptions o;
  EXPECT_EQ(locate_screen(im, o, &cloud).colour, ScreenState::green) << "the larger one, without the workspace";
  o.locate.within_workspace = true;
  WorkspaceBox box;
  box.max.z() = 1.5f;
  const ScreenLocation where = locate_screen(im, o, &cloud, &box);
  ASSERT_TRUE(where.region) << where.why_not;
  EXPECT_EQ(where.colour, ScreenState::red);
  EXPECT_GT(overlap(*where.region, screen), 0.9);
  box.min.z() = 1.5f;
  box.max.z() = 1.8f;
  EXPECT_EQ(locate_screen(im, o, &cloud, &box).why_not,
            "no red or green region of 300 pixels or more inside the workspace");
  EXPECT_EQ(message_of([&] { locate_screen(im, o, nullptr, &box); }),
            "screen locator: locate.within_workspace needs an organised cloud registered with the 512x424 "
            "image, got none");
  EXPECT_EQ(message_of([&] { locate_screen(im, o, &cloud); }),
            "screen locator: locate.within_workspace needs the run's workspace box");
}

TEST(ScreenLocatorOptions, DefaultsValidateAndJsonNamesTheKey) {
  const ScreenOptions defaults;
  EXPECT_FALSE(defaults.region.is_set());
  EXPECT_NO_THROW(defaults.validate());
  EXPECT_EQ(to_json(defaults)["region"], "auto");
  EXPECT_EQ(to_json(screen_options_from_json(to_json(defaults))), to_json(defaults));
  EXPECT_FALSE(screen_options_from_json({{"region", "auto"}}).region.is_set());
  EXPECT_EQ(screen_options_from_json({{"region", {{"x", 1}, {"y", 2}, {"width", 3}, {"height", 4}}}}).region.height, 4);
  EXPECT_EQ(message_of([] { screen_options_from_json({{"region", "where"}}); }),
            "screen detector option region must be \"auto\" or {x, y, width, height}, got \"where\"");
  EXPECT_EQ(message_of([] { screen_options_from_json({{"locate", {{"min_quad_fill", 0}}}}); }),
            "screen detector option locate.min_quad_fill must be in (0, 1], got 0");
  EXPECT_EQ(message_of([] { screen_options_from_json({{"locate", {{"within", true}}}}); }),
            "unknown screen detector option \"locate.within\" (expected min_area, min_quad_fill, max_aspect, "
            "bezel_width, bezel_max_value, min_bezel_fraction, within_workspace)");
  EXPECT_EQ(message_of([] { screen_options_from_json({{"locate", {{"within_workspace", 1}}}}); }),
            "screen detector option locate.within_workspace must be true or false");
  EXPECT_EQ(screen_options_from_json({{"locate", {{"min_area", 500}}}}).locate.min_area, 500);
  EXPECT_EQ(message_of([] { locate_screen(core::Image{}, ScreenOptions{}); }),
            "screen locator needs an RGB image, got an empty or inconsistent one");
}

}  // namespace
}  // namespace affmap::engine::perception
