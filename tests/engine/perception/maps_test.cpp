#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/affordances_map.h"
#include "engine/perception/display.h"
#include "engine/perception/relevance_map.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;


/// Three segments over a 6-point cloud; point 5 is in none.
core::Segmentation three_segments() {
  core::Segmentation s;
  for (std::uint32_t i = 0; i < 3; ++i) {
    core::Segment seg;
    seg.id = i;
    seg.point_indices = {i * 2};
    if (i < 2) seg.point_indices.push_back(i * 2 + 1);
    s.segments.push_back(seg);
  }
  s.adjacency.resize(3);
  return s;
}

core::Cloud six_points() {
  core::Cloud c;
  c.width = 3;
  c.height = 2;
  for (int i = 0; i < 6; ++i) {
    core::Point p;
    p.x = 0.01f * i, p.y = 0, p.z = 1;
    p.r = p.g = p.b = 90;
    c.points.push_back(p);
  }
  return c;
}

TEST(RelevanceMap, ScoresEachColumnAndChecksTheRange) {
  Eigen::MatrixXf f(2, 3);
  f << 0.1f, 0.5f, 0.9f, 0, 0, 0;
  const Eigen::VectorXf m = relevance_map(f, Scorer([](const core::Feature& x) { return x[0]; }));
  EXPECT_FLOAT_EQ(m[0], 0.1f);
  EXPECT_FLOAT_EQ(m[2], 0.9f);
  EXPECT_EQ(message_of([&] { relevance_map(f, Scorer([](const core::Feature& x) { return x[0] * 2; })); }),
            "scorer returned 1.8 for supervoxel 2; a probability must be in [0, 1]");
  const BatchScorer batch = [](const Eigen::MatrixXf& x) { return x.row(0).transpose().cast<double>().eval(); };
  EXPECT_EQ(relevance_map(f, batch), m);
  const BatchScorer wrong = [](const Eigen::MatrixXf&) { return Eigen::VectorXd(2); };
  EXPECT_EQ(message_of([&] { relevance_map(f, wrong); }), "scorer returned 2 values for 3 supervoxels");
}

TEST(RelevanceMap, CompositeAffordanceIsMultipliedByWhatItRequires) {
  Eigen::VectorXf lift(3), push(3), grasp(3);
  lift << 0.8f, 0.8f, 0.2f;
  push << 1.0f, 0.5f, 0.9f;
  grasp << 0.5f, 1.0f, 1.0f;
  const Eigen::VectorXf c = compose(lift, {push, grasp});
  EXPECT_FLOAT_EQ(c[0], 0.4f);
  EXPECT_FLOAT_EQ(c[1], 0.4f);
  EXPECT_FLOAT_EQ(c[2], 0.18f);
  EXPECT_EQ(compose(lift, {}), lift);
  EXPECT_EQ(message_of([&] { compose(lift, {Eigen::VectorXf(2)}); }),
            "required relevance map 0 has 2 supervoxels, the affordance's has 3");
}

TEST(RelevanceMap, MapsBackToEveryPoint) {
  Eigen::VectorXf m(3);
  m << 0.1f, 0.2f, 0.3f;
  const std::vector<float> p = to_points(three_segments(), m, 6, -1.0f);
  EXPECT_EQ(p, (std::vector<float>{0.1f, 0.1f, 0.2f, 0.2f, 0.3f, -1.0f}));
  EXPECT_EQ(message_of([&] { to_points(three_segments(), Eigen::VectorXf(2), 6); }),
            "map has 2 values for 3 supervoxels");
}

TEST(AffordancesMap, ThresholdZeroesWeakWeightsAndColoursBlend) {
  AffordanceLayer push{"push", Eigen::VectorXf(3), {255, 0, 0}};
  AffordanceLayer press{"press", Eigen::VectorXf(3), {0, 0, 255}};
  push.weights << 0.9f, 0.49f, 0.6f;
  press.weights << 0.1f, 0.3f, 0.6f;
  push.weights[2] = 0.9f;
  const AffordancesMap map = merge({push, press}, AffordancesMapOptions{});
  EXPECT_EQ(map.names, (std::vector<std::string>{"push", "press"}));
  EXPECT_FLOAT_EQ(map.weights(0, 0), 0.9f);
  EXPECT_FLOAT_EQ(map.weights(1, 0), 0.0f);
  EXPECT_FLOAT_EQ(map.weights(0, 1), 0.0f);  // 0.49 < 0.5
  // Segment 0: only push holds → pure red. Segment 1: none → grey.
  EXPECT_EQ(to_string(map.colours[0]), "#ff0000");
  EXPECT_EQ(to_string(map.colours[1]), "#606060");
  // Segment 2: push 0.9, press 0.6 → (0.9·red + 0.6·blue) / 1.5.
  EXPECT_EQ(to_string(map.colours[2]), "#990066");
  AffordancesMapOptions at_half;
  at_half.threshold = 0.49f;
  EXPECT_FLOAT_EQ(merge({push}, at_half).weights(0, 1), 0.49f) << "a weight at the threshold holds";
}

TEST(AffordancesMap, BadLayersAndOptionsAreNamed) {
  AffordanceLayer a{"push", Eigen::VectorXf::Constant(3, 0.5f), {255, 0, 0}};
  AffordanceLayer b{"lift", Eigen::VectorXf::Constant(2, 0.5f), {0, 255, 0}};
  EXPECT_EQ(message_of([&] { merge({}, AffordancesMapOptions{}); }),
            "an affordances map needs at least one relevance map");
  EXPECT_EQ(message_of([&] { merge({a, b}, AffordancesMapOptions{}); }),
            "relevance map \"lift\" has 2 supervoxels, \"push\" has 3");
  a.weights[1] = 1.5f;
  EXPECT_EQ(message_of([&] { merge({a}, AffordancesMapOptions{}); }),
            "relevance map \"push\" has weight 1.5 at supervoxel 1; weights must be in [0, 1]");
  EXPECT_EQ(message_of([] { affordances_map_options_from_json({{"threshold", 2}}); }),
            "affordances map option threshold must be in [0, 1], got 2");
  EXPECT_EQ(message_of([] { affordances_map_options_from_json({{"thresh", 2}}); }),
            "unknown affordances map option \"thresh\" (expected threshold, none)");
  EXPECT_EQ(to_string(affordances_map_options_from_json({{"none", "#0a0B0c"}}).none), "#0a0b0c");
  EXPECT_EQ(message_of([] { affordances_map_options_from_json({{"none", 3}}); }),
            "affordances map option none must be a string");
  EXPECT_EQ(message_of([] { affordances_map_options_from_json({{"none", "grey"}}); }),
            "colour \"grey\" must be \"#rrggbb\" (6 hex digits)");
  EXPECT_EQ(message_of([] { parse_colour("#12345g"); }), "colour \"#12345g\" must be \"#rrggbb\" (6 hex digits)");
}

TEST(Display, SegmentColouringLabelsPointsFromOne) {
  const core::Cloud c = six_points();
  const core::Cloud out = colour_by_segment(c, three_segments());
  EXPECT_EQ(out.width, 3u);
  EXPECT_EQ(out.height, 2u);
  EXPECT_EQ(out.labels, (std::vector<std::uint32_t>{1, 1, 2, 2, 3, 0}));
  const core::Rgb s0 = segment_colour(0);
  EXPECT_EQ(out.points[0].r, s0.r);
  EXPECT_EQ(out.points[1].g, s0.g);
  EXPECT_EQ(out.points[5].r, 0);
  EXPECT_NE(to_string(segment_colour(0)), to_string(segment_colour(1)));
}

TEST(Display, MapColouringUsesTheMapAndDimsTheRest) {
  AffordanceLayer push{"push", Eigen::VectorXf(3), {255, 0, 0}};
  push.weights << 1.0f, 0.0f, 0.7f;
  const core::Cloud out = colour_by_map(six_points(), three_segments(), merge({push}, AffordancesMapOptions{}));
  EXPECT_EQ(out.points[0].r, 255);
  EXPECT_EQ(out.points[2].r, 96);
  EXPECT_EQ(out.points[5].r, 30);  // 90 / 3
  const core::Cloud heat = colour_by_weight(six_points(), three_segments(), push.weights);
  EXPECT_GT(heat.points[0].r, 200);
  EXPECT_LT(heat.points[0].b, 50);
  EXPECT_GT(heat.points[2].b, 200);
  EXPECT_LT(heat.points[2].r, 50);
}

TEST(Display, TopViewPutsNearAtTheBottomAndHighestOnTop) {
  core::Cloud c;
  c.width = 3;
  core::Point near_low, near_high, far;
  near_low.x = 0, near_low.y = 0.1f, near_low.z = 1.0f, near_low.r = 10;
  near_high = near_low, near_high.y = -0.1f, near_high.r = 200;
  far.x = 0.045f, far.y = 0, far.z = 1.045f, far.g = 255;
  c.points = {near_low, near_high, far};
  const core::Image im = top_view(c, 0.01f);
  EXPECT_EQ(im.width, 5);
  EXPECT_EQ(im.height, 5);
  EXPECT_EQ(im.at(0, 4).r, 200) << "the point nearer the viewer above wins";
  EXPECT_EQ(im.at(4, 0).g, 255);
  EXPECT_EQ(message_of([] { top_view(core::Cloud{}); }), "top view of a cloud without valid points");
}

TEST(Display, TheCameraViewPutsEachPointAtItsPixelOverTheDimmedImage) {
  core::Cloud c;
  c.width = 3;
  c.height = 2;
  c.points.resize(6);  // missing returns (NaN) but two
  c.points[1].x = 0, c.points[1].y = 0, c.points[1].z = 1, c.points[1].r = 250;
  c.points[5].x = 0, c.points[5].y = 0, c.points[5].z = 1, c.points[5].b = 240;
  core::Image rgb(3, 2);
  for (auto& v : rgb.rgb) v = 90;
  const core::Image im = camera_view(c, &rgb);
  ASSERT_EQ(im.width, 3);
  ASSERT_EQ(im.height, 2);
  EXPECT_EQ(im.at(1, 0).r, 250);
  EXPECT_EQ(im.at(2, 1).b, 240);
  EXPECT_EQ(im.at(0, 0).g, 30) << "the camera's image at a third of its brightness";
  const core::Image wrong_size(4, 4);
  EXPECT_EQ(camera_view(c, &wrong_size).at(0, 0).g, 0) << "an image of another size is not used";
  core::Cloud flat;
  flat.width = 6;
  flat.points = c.points;
  EXPECT_EQ(message_of([&] { camera_view(flat); }), "a camera view needs an organised cloud (width × height)");
}

TEST(Display, TheLegendGoesBelowWithTheRampOrTheSwatches) {
  core::Image view(300, 40);
  const core::Image ramp = with_legend(view, "relevance");
  ASSERT_EQ(ramp.width, 300);
  ASSERT_EQ(ramp.height, 40 + 52);
  EXPECT_EQ(ramp.at(10, 10).r, 0) << "the view is kept";
  const core::Rgb low = weight_colour(0.0f), high = weight_colour(1.0f);
  const core::Rgb right = ramp.at(300 - 12, 40 + 16);
  EXPECT_EQ(right.r, high.r);
  EXPECT_EQ(right.b, high.b);
  bool has_low = false;
  for (int x = 0; x < 300; ++x) {
    const core::Rgb p = ramp.at(x, 40 + 16);
    has_low = has_low || (p.r == low.r && p.g == low.g && p.b == low.b);
  }
  EXPECT_TRUE(has_low);
  const core::Image swatches = with_legend(view, "map", {{{230, 25, 75}, "push"}});
  bool has_swatch = false;
  for (int x = 0; x < 300; ++x) {
    const core::Rgb p = swatches.at(x, 40 + 14);
    has_swatch = has_swatch || (p.r == 230 && p.g == 25 && p.b == 75);
  }
  EXPECT_TRUE(has_swatch);
  EXPECT_EQ(message_of([] { with_legend(core::Image{}, "x"); }), "a legend needs an image to go under");
}

}  // namespace
}  // namespace affmap::engine::perception
