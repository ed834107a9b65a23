#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/gripper_detector.h"
#include "engine/perception/screen_detector.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;


/// A 160 × 120 grey panel with a 40 × 20 status rectangle at (60, 50).
core::Image panel(core::Rgb screen, float brightness = 1.0f, float noise = 0.0f, unsigned seed = 1) {
  core::Image im(160, 120);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, noise);
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const bool in = x >= 60 && x < 100 && y >= 50 && y < 70;
      const core::Rgb c = in ? screen : core::Rgb{120, 120, 125};
      auto px = [&](std::uint8_t v) {
        const float f = v * brightness + (noise > 0 ? n(rng) : 0.0f);
        return static_cast<std::uint8_t>(std::clamp(f, 0.0f, 255.0f));
      };
      im.set(x, y, {px(c.r), px(c.g), px(c.b)});
    }
  }
  return im;
}

ScreenOptions options() {
  ScreenOptions o;
  o.region = {55, 45, 50, 30};  // the rectangle with a margin of panel around it
  return o;
}

TEST(ScreenDetector, RedGreenAndBlank) {
  EXPECT_EQ(read_screen(panel({230, 40, 30}), options()).state, ScreenState::red);
  EXPECT_EQ(read_screen(panel({40, 210, 60}), options()).state, ScreenState::green);
  EXPECT_EQ(read_screen(panel({20, 20, 20}), options()).state, ScreenState::unknown);
  EXPECT_EQ(read_screen(panel({200, 200, 200}), options()).state, ScreenState::unknown);
  const ScreenReading r = read_screen(panel({230, 40, 30}), options());
  EXPECT_NEAR(r.red, 800.0f / 1500.0f, 0.02f);
  EXPECT_FLOAT_EQ(r.green, 0.0f);
}

TEST(ScreenDetector, RobustToBrightnessAndNoise) {
  for (float brightness : {0.3f, 0.6f, 1.3f}) {
    SCOPED_TRACE(brightness);
    EXPECT_EQ(read_screen(panel({230, 40, 30}, brightness), options()).state, ScreenState::red);
    EXPECT_EQ(read_screen(panel({40, 190, 60}, brightness), options()).state, ScreenState::green);
  }
  for (unsigned seed : {1u, 2u, 3u}) {
    EXPECT_EQ(read_screen(panel({230, 40, 30}, 1.0f, 25.0f, seed), options()).state, ScreenState::red);
    EXPECT_EQ(read_screen(panel({40, 190, 60}, 0.5f, 15.0f, seed), options()).state, ScreenState::green);
    EXPECT_EQ(read_screen(panel({120, 120, 125}, 1.0f, 25.0f, seed), options()).state, ScreenState::unknown);
  }
}

TEST(ScreenDetector, HalfRedHalfGreenIsUnknown) {
  core::Image im = panel({230, 40, 30});
  for (int y = 50; y < 70; ++y) {
    for (int x = 80; x < 100; ++x) im.set(x, y, {40, 210, 60});
  }
  EXPECT_EQ(read_screen(im, options()).state, ScreenState::unknown);
}

TEST(ScreenDetector, BadRegionAndOptionsAreNamed) {
  ScreenOptions o = options();
  o.region = {150, 100, 20, 30};
  EXPECT_EQ(message_of([&] { read_screen(panel({0, 0, 0}), o); }),
            "screen region x 150, y 100, 20x30 is not inside the 160x120 image");
  o.region = {0, 0, 0, 10};
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "screen detector option region must have x, y >= 0 and a positive size, got x 0, y 0, 0x10");
  EXPECT_NO_THROW(ScreenOptions{}.validate()) << "an unset region validates";
  EXPECT_EQ(message_of([&] { read_screen(panel({0, 0, 0}), ScreenOptions{}); }),
            "screen detector option region is not set: give the status rectangle's "
            "{x, y, width, height} in image pixels");
  EXPECT_EQ(message_of([&] { read_screen(core::Image{}, options()); }),
            "screen detector needs an RGB image, got an empty or inconsistent one");
  const ScreenOptions back = screen_options_from_json(to_json(options()));
  EXPECT_EQ(back.region.width, 50);
  EXPECT_EQ(message_of([] { screen_options_from_json({{"region", {{"x", 1}, {"w", 2}}}}); }),
            "unknown screen detector option \"region.w\" (expected x, y, width, height)");
  EXPECT_EQ(message_of([] { screen_options_from_json({{"region", {{"x", -5}, {"width", 2}, {"height", 2}}}}); }),
            "screen detector option region.x must be in [0, 1048576], got -5");
  EXPECT_EQ(message_of([] { screen_options_from_json({{"region", {{"width", 4000000000LL}, {"height", 2}}}}); }),
            "screen detector option region.width must be in [0, 1048576], got 4000000000");
  EXPECT_EQ(message_of([] { screen_options_from_json({{"region", {{"x", 1.5}}}}); }),
            "screen detector option region.x must be an integer");
  EXPECT_EQ(message_of([] {
              screen_options_from_json({{"region", {{"x", 0}, {"y", 0}, {"width", 4}, {"height", 4}}},
                                        {"median_aperture", 4}});
            }),
            "screen detector option median_aperture must be 1, 3, 5 or 7, got 4");
  EXPECT_EQ(to_string(ScreenState::green), "green");
}

TEST(GripperDetector, OpeningAboveTheThresholdMeansLifted) {
  EXPECT_FALSE(lifted(0.0));
  EXPECT_FALSE(lifted(0.005));
  EXPECT_TRUE(lifted(0.0051));
  EXPECT_TRUE(lifted(0.03));
  GripperOptions o;
  o.closed_opening = 0.02;
  EXPECT_FALSE(lifted(0.015, o));
  EXPECT_EQ(message_of([] { lifted(-0.01); }),
            "gripper opening must be a finite non-negative number of metres, got -0.01");
  o.closed_opening = 0;
  EXPECT_EQ(message_of([&] { lifted(0.01, o); }),
            "gripper detector option closed_opening must be in (0, 0.2] m, got 0");
}

TEST(GripperDetector, ALiftThatStalledBelowItsHeightLiftedNothing) {
  // The fingers hold something, and the arm rose as far as it was to.
  EXPECT_TRUE(lifted(0.03, 0.0));
  EXPECT_TRUE(lifted(0.03, 0.02));
  // It stalled under what it held: too heavy, or fixed.
  EXPECT_FALSE(lifted(0.03, 0.021));
  EXPECT_FALSE(lifted(0.03, 0.07));
  // Not measured: the opening alone decides.
  EXPECT_TRUE(lifted(0.03, std::nullopt));
  // Shut fingers hold nothing however high the arm rose.
  EXPECT_FALSE(lifted(0.002, 0.0));
  GripperOptions o;
  o.max_shortfall = 0.08;
  EXPECT_TRUE(lifted(0.03, 0.07, o));
  EXPECT_EQ(message_of([] { lifted(0.03, -0.01); }),
            "lift shortfall must be a finite non-negative number of metres, got -0.01");
  EXPECT_EQ(message_of([] { lifted(0.03, std::nan("")); }),
            "lift shortfall must be a finite non-negative number of metres, got nan");
  o.max_shortfall = 0;
  EXPECT_EQ(message_of([&] { lifted(0.03, 0.0, o); }),
            "gripper detector option max_shortfall must be in (0, 0.5] m, got 0");
}

}  // namespace
}  // namespace affmap::engine::perception
