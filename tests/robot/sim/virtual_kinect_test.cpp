#include "robot/sim/virtual_kinect.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace affmap::robot::sim {
namespace {

/// A fixed box of `size` centred at `centre` (world frame).
SceneObject box_object(const std::string& name, const Eigen::Vector3f& size,
                       const Eigen::Vector3f& centre, core::Rgb colour) {
  SceneObject o;
  o.name = name;
  o.fixed = true;
  o.pose = Eigen::Translation3f(centre) * Eigen::Isometry3f::Identity();
  Part part;
  part.shape = Shape::box(size);
  part.colour = colour;
  o.parts.push_back(part);
  return o;
}

/// A camera at (0, 0, 1) looking along world +x: optical x = world −y,
/// optical y = world −z, depth = world x.
KinectOptions level_camera(const KinectNoise& noise) {
  KinectOptions o;
  o.position = {0.0, 0.0, 1.0};
  o.look_at = {1.0, 0.0, 1.0};
  o.noise = noise;
  return o;
}

/// A light wall whose face is at world x = `distance`.
Scene wall_at(float distance) {
  Scene scene;
  scene.objects.push_back(box_object("wall", {0.1f, 6.0f, 6.0f}, {distance + 0.05f, 0.0f, 1.0f}, {200, 200, 200}));
  return scene;
}

struct Stats {
  double mean = 0, sd = 0;
  std::size_t n = 0;
};

/// Depth statistics over the central 200 × 200 pixels.
Stats centre_depth(const Frame& frame) {
  std::vector<double> z;
  for (int v = 112; v < 312; ++v) {
    for (int u = 156; u < 356; ++u) {
      const core::Point& p = frame.cloud.points[static_cast<std::size_t>(v) * 512 + u];
      if (p.valid()) z.push_back(p.z);
    }
  }
  Stats s;
  s.n = z.size();
  for (const double x : z) s.mean += x / z.size();
  for (const double x : z) s.sd += (x - s.mean) * (x - s.mean) / (z.size() - 1);
  s.sd = std::sqrt(s.sd);
  return s;
}

TEST(VirtualKinect, AKnownBoxAppearsAtTheRightPixelsAndDepth) {
  Scene scene;
  // 0.2 m cube whose front face is 0.9 m ahead, 0.1 m to the robot's left.
  scene.objects.push_back(box_object("box", {0.2f, 0.2f, 0.2f}, {1.0f, 0.1f, 1.0f}, {180, 40, 40}));
  const VirtualKinect kinect(level_camera(KinectNoise::none()));
  const Frame frame = kinect.render(scene, 0.0, 1, 0);
  ASSERT_EQ(frame.cloud.width, 512u);
  ASSERT_EQ(frame.cloud.height, 424u);
  // Left edge of the box is world y = 0.2 → optical x = −0.2 at z = 0.9:
  // u = 365.5 · (−0.2 / 0.9) + 255.5 = 174.3; right edge y = 0 → u = 255.5.
  auto at = [&](int u, int v) { return frame.cloud.points[static_cast<std::size_t>(v) * 512 + u]; };
  for (const int u : {176, 215, 254}) {
    for (const int v : {172, 211, 250}) {
      ASSERT_TRUE(at(u, v).valid()) << u << "," << v;
      EXPECT_NEAR(at(u, v).z, 0.9f, 1e-5f);
      EXPECT_EQ(at(u, v).r, frame.image.at(u, v).r);
    }
  }
  EXPECT_NEAR(at(215, 211).x, (215 - 255.5f) / 365.5f * 0.9f, 1e-5f);
  EXPECT_FALSE(at(172, 211).valid());  // beside the box: nothing (no floor)
  EXPECT_FALSE(at(258, 211).valid());
  EXPECT_FALSE(at(215, 168).valid());  // above: v = 211.5 − 365.5 · 0.1 / 0.9 = 170.9
  EXPECT_GT(frame.image.at(215, 211).r, 120);
  EXPECT_LT(frame.image.at(215, 211).g, 60);
  EXPECT_EQ(kinect.project(Eigen::Vector3f(at(215, 211).x, at(215, 211).y, at(215, 211).z)),
            Eigen::Vector2i(215, 211));
  // With the sensor's noise, inside the box's outline every return is within
  // 4 σ (σ = 1.5 mm · 0.9²) plus half a quantisation step of 0.9 m.
  const Frame noisy = VirtualKinect(level_camera(KinectNoise{})).render(scene, 0.0, 9, 0);
  int inside = 0;
  for (int v = 174; v <= 249; ++v) {
    for (int u = 177; u <= 253; ++u) {
      const core::Point& p = noisy.cloud.points[static_cast<std::size_t>(v) * 512 + u];
      ASSERT_TRUE(p.valid());
      EXPECT_NEAR(p.z, 0.9f, 4 * 0.0015f * 0.81f + 0.0005f + 1e-5f);
      ++inside;
    }
  }
  EXPECT_EQ(inside, 76 * 77);
}

TEST(VirtualKinect, DepthNoiseFollowsTheStatedModel) {
  const KinectNoise noise;  // σ = 1.5 mm · z², 1 mm steps
  const VirtualKinect kinect(level_camera(noise));
  const Stats one = centre_depth(kinect.render(wall_at(1.0f), 0.0, 3, 0));
  const Stats two = centre_depth(kinect.render(wall_at(2.0f), 0.0, 3, 0));
  ASSERT_GT(one.n, 39000u);
  // Quantisation adds 1/12 mm² of variance: expected 1.53 mm at 1 m, 6.0 mm at 2 m.
  EXPECT_NEAR(one.mean, 1.0, 1e-4);
  EXPECT_NEAR(one.sd, 0.00153, 0.00012);
  EXPECT_NEAR(two.mean, 2.0, 3e-4);
  EXPECT_NEAR(two.sd, 0.00601, 0.0004);
  const Frame frame = kinect.render(wall_at(1.0f), 0.0, 3, 0);
  for (std::size_t i = 0; i < frame.cloud.size(); i += 97) {
    const float z = frame.cloud.points[i].z;
    if (std::isfinite(z)) {
      EXPECT_NEAR(z * 1000.0f, std::round(z * 1000.0f), 2e-3f);
    }
  }
}

TEST(VirtualKinect, TheSameSeedGivesTheSameFrameAndFramesDiffer) {
  const VirtualKinect kinect(level_camera(KinectNoise{}));
  const Scene scene = wall_at(1.2f);
  const Frame a = kinect.render(scene, 0.0, 11, 5);
  const Frame b = kinect.render(scene, 0.0, 11, 5);
  const Frame c = kinect.render(scene, 0.0, 11, 6);
  const Frame d = kinect.render(scene, 0.0, 12, 5);
  std::size_t same_ab = 0, same_ac = 0, same_ad = 0, valid = 0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    if (!a.cloud.points[i].valid()) continue;
    ++valid;
    same_ab += a.cloud.points[i].z == b.cloud.points[i].z;
    same_ac += a.cloud.points[i].z == c.cloud.points[i].z;
    same_ad += a.cloud.points[i].z == d.cloud.points[i].z;
  }
  EXPECT_EQ(same_ab, valid);
  EXPECT_EQ(a.image.rgb, b.image.rgb);
  EXPECT_LT(same_ac, valid * 6 / 10);  // σ = 2.2 mm over 1 mm steps: most differ
  EXPECT_LT(same_ad, valid * 6 / 10);
  EXPECT_NE(a.image.rgb, c.image.rgb);
}

TEST(VirtualKinect, DarkSurfacesAndGrazingAnglesLoseReturns) {
  const VirtualKinect kinect(level_camera(KinectNoise{}));
  Scene dark;
  dark.objects.push_back(box_object("black", {0.1f, 6.0f, 6.0f}, {1.05f, 0.0f, 1.0f}, {15, 15, 15}));
  const Frame black = kinect.render(dark, 0.0, 1, 0);
  const Frame light = kinect.render(wall_at(1.0f), 0.0, 1, 0);
  EXPECT_LT(black.cloud.valid_count(), black.cloud.size() / 2);
  EXPECT_EQ(light.cloud.valid_count(), light.cloud.size());
  // A wall 1.5 m ahead turned about the vertical: at 40° every return
  // comes back, at 86° (past grazing_start 75°) most are lost.
  auto valid_fraction = [&](float degrees) {
    Scene turned;
    turned.objects.push_back(box_object("wall", {0.02f, 3.0f, 3.0f}, {1.5f, 0.0f, 1.0f}, {200, 200, 200}));
    turned.objects[0].pose.rotate(Eigen::AngleAxisf(degrees * 3.14159265f / 180.0f, Eigen::Vector3f::UnitZ()));
    const Frame frame = kinect.render(turned, 0.0, 1, 0);
    int valid = 0;
    for (int v = 112; v < 312; ++v) {
      for (int u = 246; u < 266; ++u) valid += frame.cloud.points[static_cast<std::size_t>(v) * 512 + u].valid();
    }
    return valid / 4000.0;
  };
  EXPECT_EQ(valid_fraction(40.0f), 1.0);
  EXPECT_LT(valid_fraction(86.0f), 0.3);
}

TEST(VirtualKinect, DepthEdgesHaveFlyingPixels) {
  Scene scene = wall_at(2.0f);
  scene.objects.push_back(box_object("box", {0.2f, 0.4f, 0.4f}, {1.1f, 0.0f, 1.0f}, {200, 200, 200}));
  const VirtualKinect kinect(level_camera(KinectNoise{}));
  const Frame frame = kinect.render(scene, 0.0, 5, 0);
  int between = 0;
  for (const core::Point& p : frame.cloud.points) between += p.valid() && p.z > 1.05f && p.z < 1.95f;
  // The box's outline is ~4 × 162 edge pixels on each side; half fly.
  EXPECT_GT(between, 200);
  EXPECT_LT(between, 1500);
  const VirtualKinect clean(level_camera(KinectNoise::none()));
  int clean_between = 0;
  for (const core::Point& p : clean.render(scene, 0.0, 5, 0).cloud.points) {
    clean_between += p.valid() && p.z > 1.05f && p.z < 1.95f;
  }
  EXPECT_EQ(clean_between, 0);
}

}  // namespace
}  // namespace affmap::robot::sim
