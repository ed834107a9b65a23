#include "db/internal/codec.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "db/store_error.h"

namespace affmap::db::internal {
namespace {

std::uint32_t bits(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

TEST(Codec, FeatureBlobIsLittleEndianFloat32BitForBit) {
  core::Feature f(6);
  f << 1.0f, -0.0f, std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::max(),
      0.1f, std::nanf("0x123");
  const Bytes b = encode_feature(f);
  ASSERT_EQ(b.size(), 24u);
  // 1.0f = 0x3f800000, stored low byte first.
  EXPECT_EQ(b[0], 0x00);
  EXPECT_EQ(b[3], 0x3f);
  const core::Feature back = decode_feature(b, "test");
  for (Eigen::Index i = 0; i < f.size(); ++i) EXPECT_EQ(bits(back[i]), bits(f[i])) << i;
  try {
    decode_feature(Bytes(7, 0), "sample 3");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::corrupt);
    EXPECT_STREQ(e.what(), "sample 3: feature blob of 7 bytes (the store is damaged)");
  }
}

TEST(Codec, PackCompressesOnlyAboveTheThresholdAndUnpacksExactly) {
  const std::string small = "{\"a\":1}";
  EXPECT_EQ(pack(small, 100), Bytes(small.begin(), small.end()));
  std::string large;
  for (int i = 0; i < 2000; ++i) large += std::to_string(i * 0.125) + ",";
  const Bytes packed = pack(large, 100);
  EXPECT_LT(packed.size(), large.size());
  EXPECT_EQ(unpack(packed, large.size(), "x"), large);
  // Incompressible bytes are kept as they are.
  std::mt19937 rng(1);
  std::string noise(5000, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  EXPECT_EQ(pack(noise, 100).size(), noise.size());
  EXPECT_EQ(unpack(pack(noise, 100), noise.size(), "x"), noise);
  Bytes broken = packed;
  broken[broken.size() / 2] ^= 0xff;
  EXPECT_THROW(unpack(broken, large.size(), "snapshot 1"), StoreError);
}

TEST(Codec, PointsKeepEveryStrideValidPoint) {
  core::Cloud cloud;
  for (int i = 0; i < 10; ++i) {
    core::Point p;
    if (i != 3) {
      p.x = static_cast<float>(i);
      p.y = 0.5f;
      p.z = -1.25f;
    }
    p.r = static_cast<std::uint8_t>(i);
    cloud.points.push_back(p);
  }
  cloud.width = 10;
  const std::string bytes = encode_points(cloud, 3);
  // valid points: 0 1 2 4 5 6 7 8 9 → kept 0, 4, 7
  ASSERT_EQ(bytes.size(), 3u * 15u);
  const core::Cloud back = decode_points(bytes, "camera", "scene");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back.points[1].x, 4.0f);
  EXPECT_EQ(back.points[2].r, 7);
  EXPECT_EQ(back.points[2].z, -1.25f);
  EXPECT_EQ(back.frame_id, "camera");
}

}  // namespace
}  // namespace affmap::db::internal
