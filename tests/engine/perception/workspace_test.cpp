#include "engine/perception/workspace.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;


core::Cloud grid() {
  core::Cloud c;
  c.width = 2;
  c.height = 2;
  c.points.resize(4);
  const float z[] = {0.5f, 1.0f, 2.0f, 4.0f};
  for (int i = 0; i < 4; ++i) {
    c.points[static_cast<std::size_t>(i)].x = 0.1f * i;
    c.points[static_cast<std::size_t>(i)].y = 0;
    c.points[static_cast<std::size_t>(i)].z = z[i];
    c.points[static_cast<std::size_t>(i)].r = static_cast<std::uint8_t>(i + 1);
  }
  c.labels = {1, 2, 3, 4};
  return c;
}

TEST(Workspace, CropKeepsTheGridAndMakesOutsidePointsMissing) {
  WorkspaceBox box;
  box.max.z() = 1.5f;
  const core::Cloud out = crop(grid(), box);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out.width, 2u);
  EXPECT_EQ(out.height, 2u);
  EXPECT_TRUE(out.points[0].valid());
  EXPECT_TRUE(out.points[1].valid());
  EXPECT_FALSE(out.points[2].valid());
  EXPECT_FALSE(out.points[3].valid());
  EXPECT_EQ(out.points[3].r, 4) << "colour kept";
  EXPECT_EQ(out.labels, grid().labels);
}

TEST(Workspace, DefaultBoxKeepsTheKinectRange) {
  const core::Cloud out = crop(grid(), WorkspaceBox{});
  EXPECT_EQ(out.valid_count(), 3u);  // 4 m is beyond 3.5 m
}

TEST(Workspace, RemoveInvalidCompactsAndReportsIndices) {
  core::Cloud c = grid();
  c.points[1].z = NAN;
  std::vector<std::uint32_t> idx;
  const core::Cloud out = remove_invalid(c, &idx);
  EXPECT_EQ(out.size(), 3u);
  EXPECT_EQ(out.height, 1u);
  EXPECT_EQ(idx, (std::vector<std::uint32_t>{0, 2, 3}));
  EXPECT_EQ(out.labels, (std::vector<std::uint32_t>{1, 3, 4}));
}

TEST(Workspace, JsonAndValidation) {
  const WorkspaceBox b = workspace_from_json({{"min", {-0.5, -0.5, 0.4}}, {"max", {0.5, 0.4, 1.2}}});
  EXPECT_FLOAT_EQ(b.min.z(), 0.4f);
  EXPECT_FLOAT_EQ(b.max.y(), 0.4f);
  EXPECT_FLOAT_EQ(workspace_from_json(to_json(b)).max.x(), 0.5f);
  EXPECT_EQ(message_of([] { workspace_from_json({{"min", {1, 0, 0}}, {"max", {0, 1, 1}}}); }),
            "workspace box on x must have finite min <= max, got [1, 0]");
  EXPECT_EQ(message_of([] { workspace_from_json({{"low", {0, 0, 0}}}); }),
            "unknown workspace option \"low\" (expected min, max)");
  EXPECT_EQ(message_of([] { workspace_from_json({{"min", {0, 0}}}); }),
            "workspace option min must be an array of 3 numbers [x, y, z] in metres");
  EXPECT_EQ(message_of([] { workspace_from_json(nlohmann::json::array()); }), "workspace options must be a JSON object");
}

}  // namespace
}  // namespace affmap::engine::perception
