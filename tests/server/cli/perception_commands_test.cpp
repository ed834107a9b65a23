// `affmap segment` and `affmap change` end to end on the real mOSD clouds.

#include <cstdlib>
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "engine/perception/cloud_io.h"
#include "tests/support/run_affmap.h"

namespace affmap {
namespace {

using Result = testing::CommandResult;

Result run(const testing::TempDir& dir, const std::string& args) { return testing::run_affmap(dir, args); }

const std::string kMosd = std::string(AFFMAP_SHARED_DATA_DIR) + "/mosd";

TEST(PerceptionCli, SegmentWritesEveryInputPointLabelledBySupervoxel) {
  if (!std::filesystem::exists(kMosd)) GTEST_SKIP() << "no shared data at " << kMosd;
  testing::TempDir dir;
  const Result r = run(dir, "segment " + kMosd + "/learn6.pcd --out " + dir.file("s.pcd") + " --png " +
                                dir.file("s.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("points 307200"), std::string::npos) << r.out;
  const core::Cloud cloud = engine::perception::load_cloud(dir.file("s.pcd"));
  EXPECT_EQ(cloud.width, 640u);  // same points, same order, organised
  EXPECT_EQ(cloud.height, 480u);
  ASSERT_TRUE(cloud.has_labels());
  std::set<std::uint32_t> ids(cloud.labels.begin(), cloud.labels.end());
  EXPECT_TRUE(ids.count(0));      // points in no supervoxel (missing returns)
  EXPECT_GT(ids.size(), 400u);    // ~536 supervoxels, ids from 1
  EXPECT_TRUE(std::filesystem::exists(dir.file("s.png")));
}

TEST(PerceptionCli, ChangeTellsTheMovedBoxFromTheTable) {
  if (!std::filesystem::exists(kMosd)) GTEST_SKIP() << "no shared data at " << kMosd;
  testing::TempDir dir;
  const std::string pair = kMosd + "/learn9.pcd " + kMosd + "/learn10.pcd";
  const Result box = run(dir, "change " + pair + " --at -0.049,0.034,0.68");  // the knocked-over box
  ASSERT_EQ(box.code, 0) << box.err;
  EXPECT_NE(box.out.find("changed: yes"), std::string::npos) << box.out;
  const Result table = run(dir, "change " + pair + " --at 0.2,0.1,0.9");
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("changed: no"), std::string::npos) << table.out;
}

TEST(PerceptionCli, BadInputIsAClearError) {
  testing::TempDir dir;
  const Result missing = run(dir, "segment " + dir.file("none.pcd") + " --out " + dir.file("o.pcd"));
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("none.pcd"), std::string::npos) << missing.err;
  const std::string garbage = dir.write("g.pcd", "this is not a point cloud\n");
  const Result bad = run(dir, "segment " + garbage + " --out " + dir.file("o.pcd"));
  EXPECT_EQ(bad.code, 1) << bad.err;
  EXPECT_NE(bad.err.find("g.pcd"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace affmap
