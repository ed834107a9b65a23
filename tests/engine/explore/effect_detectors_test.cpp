#include "engine/explore/effect_detectors.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::engine::explore {
namespace {

// A 60 × 60 cm table at 1 m (2 mm grid would be heavy: 1 cm) with a 10 cm
// box; `box_x` moves the box.
core::Cloud table(float box_x) {
  core::Cloud c;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      core::Point p;
      p.x = -0.3f + 0.01f * float(i);
      p.y = -0.3f + 0.01f * float(j);
      const bool box = std::abs(p.x - box_x) < 0.05f && std::abs(p.y) < 0.05f;
      p.z = box ? 0.9f : 1.0f;
      p.r = box ? 200 : 120;
      p.g = p.b = 120;
      c.points.push_back(p);
    }
  }
  c.width = 60;
  c.height = 60;
  return c;
}

core::Segment segment_where(const core::Cloud& c, bool on_box) {
  core::Segment s;
  for (std::uint32_t i = 0; i < c.size(); ++i) {
    const bool box = c.points[i].z < 0.95f;
    if (box == on_box && std::abs(c.points[i].y) < 0.03f && s.point_indices.size() < 30) {
      s.point_indices.push_back(i);
    }
  }
  return s;
}

Detection run_detector(EffectDetector& d, const Scene& before, const core::Segment& target,
                       const core::Observation& after, const core::Outcome& outcome = {}) {
  const core::Action action;
  return d.detect(EffectEvidence{before, target, action, outcome, after});
}

TEST(ChangeEffectDetector, TheMovedBoxChangedTheTableDidNot) {
  Scene before;
  before.observation.cloud = table(0.0f);
  core::Observation after;
  after.cloud = table(0.2f);
  ChangeEffectDetector detector({}, {});
  const Detection box = run_detector(detector, before, segment_where(before.observation.cloud, true), after);
  EXPECT_EQ(box.kind, Detection::Kind::labelled);
  EXPECT_EQ(box.label, core::Label::effect);
  core::Segment far_table;
  for (std::uint32_t i = 0; i < 60; ++i) far_table.point_indices.push_back(i);  // the x = −0.3 m row
  EXPECT_EQ(run_detector(detector, before, far_table, after).label, core::Label::no_effect);
  core::Observation same;
  same.cloud = table(0.0f);
  EXPECT_EQ(run_detector(detector, before, segment_where(before.observation.cloud, true), same).label,
            core::Label::no_effect);
}

TEST(ChangeEffectDetector, NothingOfTheTargetVisibleAfterIsUndecided) {
  Scene before;
  before.observation.cloud = table(0.0f);
  const core::Segment box = segment_where(before.observation.cloud, true);
  core::Observation after;
  after.cloud = table(0.0f);
  for (core::Point& p : after.cloud.points) {
    if (p.z < 0.95f) p.z = NAN;  // no depth on the box
  }
  ChangeEffectDetector detector({}, {});
  const Detection d = run_detector(detector, before, box, after);
  EXPECT_EQ(d.kind, Detection::Kind::undecided);
  EXPECT_EQ(d.reason, "nothing of the target is visible after the action: of its 30 points, 0 are hidden behind "
                      "surfaces that were already there and 30 have no depth");
  // Something new in front of it: a change.
  for (std::uint32_t i : box.point_indices) after.cloud.points[i].z = 0.7f;
  EXPECT_EQ(run_detector(detector, before, box, after).label, core::Label::effect);
  core::Segment nothing;
  nothing.point_indices = {0};
  before.observation.cloud.points[0].x = NAN;
  EXPECT_EQ(run_detector(detector, before, nothing, after).reason, "the target has no valid point in the before cloud");
}

core::Image screen(core::Rgb colour) {
  core::Image image(64, 48);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) image.set(x, y, {40, 40, 40});
  }
  for (int y = 10; y < 30; ++y) {
    for (int x = 20; x < 44; ++x) image.set(x, y, colour);
  }
  return image;
}

TEST(ScreenEffectDetector, RedToGreenIsAnEffect) {
  perception::ScreenOptions options;
  options.region = {20, 10, 24, 20};
  ScreenEffectDetector detector(options);
  const core::Rgb red{220, 30, 30}, green{30, 200, 40}, grey{128, 128, 128};
  Scene before;
  before.observation.rgb = screen(red);
  core::Observation after;
  after.rgb = screen(green);
  const core::Segment target;
  EXPECT_EQ(run_detector(detector, before, target, after).label, core::Label::effect);
  after.rgb = screen(red);
  EXPECT_EQ(run_detector(detector, before, target, after).label, core::Label::no_effect);
  after.rgb = screen(grey);
  const Detection hidden = run_detector(detector, before, target, after);
  EXPECT_EQ(hidden.kind, Detection::Kind::undecided);
  EXPECT_EQ(hidden.reason.rfind("the screen read unknown after the press", 0), 0u) << hidden.reason;
  before.observation.rgb = screen(green);
  after.rgb = screen(green);
  const Detection still = run_detector(detector, before, target, after);
  EXPECT_EQ(still.kind, Detection::Kind::undecided);
  EXPECT_EQ(still.reason, "the screen read green before the press, not red");
  after.rgb.reset();
  EXPECT_THROW(run_detector(detector, before, target, after), Error);
}

/// A 200 × 150 light wall with a display at x0: a 40 × 30 status rectangle
/// of `colour` in a dark bezel; a red box on the wall when `box`.
core::Image wall(int x0, core::Rgb colour, bool box = false) {
  core::Image image(200, 150);
  for (int y = 0; y < 150; ++y) {
    for (int x = 0; x < 200; ++x) {
      const bool bezel = x >= x0 - 10 && x < x0 + 50 && y >= 20 && y < 70;
      const bool screen = x >= x0 && x < x0 + 40 && y >= 30 && y < 60;
      const bool red_box = box && x >= 20 && x < 180 && y >= 90 && y < 140;
      image.set(x, y, screen ? colour : bezel ? core::Rgb{28, 28, 30} : red_box ? core::Rgb{200, 30, 30}
                                                                              : core::Rgb{180, 180, 175});
    }
  }
  return image;
}

TEST(ScreenEffectDetector, WithoutARegionItFindsTheDisplayOnTheBeforeImage) {
  ScreenEffectDetector detector({});
  const core::Rgb red{220, 30, 30}, green{30, 200, 40};
  const core::Segment target;
  for (int x0 : {20, 140}) {
    SCOPED_TRACE(x0);
    Scene before;
    before.observation.rgb = wall(x0, red, true);
    core::Observation after;
    after.rgb = wall(x0, green, true);
    EXPECT_EQ(run_detector(detector, before, target, after).label, core::Label::effect);
    after.rgb = wall(x0, red, true);
    EXPECT_EQ(run_detector(detector, before, target, after).label, core::Label::no_effect);
  }
  Scene blank;
  blank.observation.rgb = wall(-100, red, true);  // the red box alone
  core::Observation after;
  after.rgb = wall(20, green);
  const Detection none = run_detector(detector, blank, target, after);
  EXPECT_EQ(none.kind, Detection::Kind::undecided);
  EXPECT_EQ(none.reason.rfind("no status display found in the image: 1 red or green region, none a display: ", 0), 0u)
      << none.reason;
  // Only where the registered points lie in the workspace: this before
  // scene has no cloud registered with its image.
  perception::ScreenOptions within;
  within.locate.within_workspace = true;
  ScreenEffectDetector restricted(within);
  blank.observation.rgb = wall(20, red);
  try {
    run_detector(restricted, blank, target, after);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "screen locator: locate.within_workspace needs an organised cloud registered with the "
                           "200x150 image, got 0x1");
  }
}

TEST(ScreenEffectDetector, AScreenStillGreenFromTheLastPressIsAwaited) {
  ScreenEffectDetector detector({});
  const core::Rgb red{220, 30, 30}, green{30, 200, 40};
  core::Observation before;
  before.rgb = wall(20, green);
  const std::optional<Wait> wait = detector.wait_before(before);
  ASSERT_TRUE(wait);
  EXPECT_EQ(wait->reason.rfind("the screen to read red before the press (it reads green, ", 0), 0u) << wait->reason;
  EXPECT_DOUBLE_EQ(wait->step_seconds, 1.0);
  EXPECT_DOUBLE_EQ(wait->max_seconds, 10.0);
  before.rgb = wall(20, red);
  EXPECT_FALSE(detector.wait_before(before));  // ready
  before.rgb = wall(-100, green);              // no display: waiting would not find one
  EXPECT_FALSE(detector.wait_before(before));
  perception::ScreenOptions never;
  never.wait_seconds = 0;
  ScreenEffectDetector impatient(never);
  before.rgb = wall(20, green);
  EXPECT_FALSE(impatient.wait_before(before));
  before.rgb.reset();
  EXPECT_THROW(detector.wait_before(before), Error);
  // The options: parsed, written back, and out of range named.
  const perception::ScreenOptions o =
      perception::screen_options_from_json({{"wait_seconds", 4}, {"wait_step_seconds", 0.5}});
  EXPECT_FLOAT_EQ(o.wait_seconds, 4.0f);
  EXPECT_FLOAT_EQ(perception::screen_options_from_json(perception::to_json(o)).wait_step_seconds, 0.5f);
  try {
    perception::screen_options_from_json({{"wait_step_seconds", 0}});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "screen detector option wait_step_seconds must be in [0.05, 60], got 0");
  }
}

TEST(GripperEffectDetector, AnOpenGripperHoldsSomething) {
  GripperEffectDetector detector({});
  const Scene before;
  const core::Segment target;
  core::Observation after;
  core::Outcome outcome;
  outcome.gripper_opening = 0.03;
  EXPECT_EQ(run_detector(detector, before, target, after, outcome).label, core::Label::effect);
  outcome.gripper_opening = 0.001;
  EXPECT_EQ(run_detector(detector, before, target, after, outcome).label, core::Label::no_effect);
  outcome.gripper_opening.reset();
  after.gripper_opening = 0.04;  // from the after observation when the outcome has none
  EXPECT_EQ(run_detector(detector, before, target, after, outcome).label, core::Label::effect);
  after.gripper_opening.reset();
  EXPECT_EQ(run_detector(detector, before, target, after, outcome).kind, Detection::Kind::undecided);
}

TEST(GripperEffectDetector, AnArmThatStalledUnderItsLoadLiftedNothing) {
  GripperEffectDetector detector({});
  const Scene before;
  const core::Segment target;
  const core::Observation after;
  core::Outcome outcome;
  outcome.gripper_opening = 0.03;
  outcome.shortfall = 0.07;  // the fingers hold it, the arm stopped 7 cm below its height
  EXPECT_EQ(run_detector(detector, before, target, after, outcome).label, core::Label::no_effect);
  outcome.shortfall = 0.004;
  EXPECT_EQ(run_detector(detector, before, target, after, outcome).label, core::Label::effect);
  GripperEffectDetector lenient(detectors_from_json({{"gripper", {{"max_shortfall", 0.1}}}}).gripper);
  outcome.shortfall = 0.07;
  EXPECT_EQ(run_detector(lenient, before, target, after, outcome).label, core::Label::effect);
}

TEST(DetectorOptions, ParseAndNameErrors) {
  DetectorOptions o = detectors_from_json(nlohmann::json::parse(
      R"({"change": {"resolution": 0.02, "distance": 0.02}, "gripper": {"closed_opening": 0.01}})"));
  o.screen.region = {10, 10, 20, 10};  // the screen has no default region
  EXPECT_FLOAT_EQ(o.change.resolution, 0.02f);
  EXPECT_DOUBLE_EQ(o.gripper.closed_opening, 0.01);
  EXPECT_EQ(detectors_from_json(to_json(o)).change.resolution, o.change.resolution);
  try {
    detectors_from_json({{"gripper", {{"closed", 1}}}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "detectors.gripper: unknown gripper detector option \"closed\" (expected closed_opening, max_shortfall)");
  }
  try {
    detectors_from_json({{"gripper", {{"closed_opening", "wide"}}}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "detectors.gripper: gripper detector option closed_opening must be a number");
  }
  EXPECT_THROW(detectors_from_json({{"sonar", {}}}), Error);
  EXPECT_NE(dynamic_cast<OperatorDetector*>(make_detector(DetectorKind::operator_, o, {}).get()), nullptr);
}

}  // namespace
}  // namespace affmap::engine::explore
