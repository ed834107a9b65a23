#include "engine/perception/cloud_io.h"

#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "tests/engine/perception/real_data.h"
#include "tests/support/temp_dir.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;

using testing::real_data;
using affmap::testing::TempDir;


void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

core::Cloud small_cloud() {
  core::Cloud c;
  c.width = 3;
  c.height = 2;
  for (int i = 0; i < 6; ++i) {
    core::Point p;
    p.x = 0.1f * i;
    p.y = -0.2f * i;
    p.z = 1.0f + 0.01f * i;
    p.r = static_cast<std::uint8_t>(10 * i);
    p.g = static_cast<std::uint8_t>(200 - i);
    p.b = static_cast<std::uint8_t>(i);
    c.points.push_back(p);
  }
  c.points[4].x = c.points[4].y = c.points[4].z = NAN;
  return c;
}

struct Expected {
  const char* file;
  std::uint32_t width, height;
  std::vector<std::string> fields;
};

TEST(CloudIo, LoadsEveryRealFileWithItsSizeAndFields) {
  AFFMAP_REQUIRE_REAL_DATA();
  const std::vector<std::string> mosd = {"label", "x", "y", "z", "rgba"};
  const std::vector<std::string> pcl = {"x", "y", "z", "rgba"};
  const std::vector<Expected> files = {
      {"mosd/learn6.pcd", 640, 480, mosd},   {"mosd/learn7.pcd", 640, 480, mosd},
      {"mosd/learn9.pcd", 640, 480, mosd},   {"mosd/learn10.pcd", 640, 480, mosd},
      {"mosd/learn11.pcd", 640, 480, mosd},  {"mosd/learn12.pcd", 640, 480, mosd},
      {"mosd/learn14.pcd", 640, 480, mosd},  {"mosd/learn15.pcd", 640, 480, mosd},
      {"mosd/learn33.pcd", 640, 480, mosd},
      {"pcl/milk_cartoon_all_small_clorox.pcd", 640, 480, pcl},
      {"pcl/frame_20121214T142255.814212.pcd", 640, 480, pcl},
      {"pcl/frame_20121214T142256.068683.pcd", 640, 480, pcl},
      {"pcl/frame_20121214T142256.332395.pcd", 640, 480, pcl},
      {"rosi/table.pcd", 23239, 1, {"x", "y", "z", "rgb"}},
  };
  for (const Expected& e : files) {
    SCOPED_TRACE(e.file);
    const CloudFile f = load_cloud_file(real_data(e.file));
    EXPECT_EQ(f.cloud.width, e.width);
    EXPECT_EQ(f.cloud.height, e.height);
    EXPECT_EQ(f.cloud.size(), std::size_t{e.width} * e.height);
    EXPECT_EQ(f.fields, e.fields);
    EXPECT_EQ(f.cloud.has_labels(), e.fields.front() == "label");
    EXPECT_GT(f.cloud.valid_count(), f.cloud.size() / 2);
    EXPECT_NO_THROW(f.cloud.validate());
  }
}

TEST(CloudIo, MosdAlphaZeroDoesNotInvalidatePointsAndColoursAreRead) {
  AFFMAP_REQUIRE_REAL_DATA();
  const core::Cloud c = load_cloud(real_data("mosd/learn6.pcd"));
  // 209,002 of 307,200 points have a depth; labels 0 exactly on the others.
  EXPECT_EQ(c.valid_count(), 209002u);
  std::size_t coloured = 0, labelled_valid = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.points[i].valid()) continue;
    coloured += (c.points[i].r | c.points[i].g | c.points[i].b) != 0;
    labelled_valid += c.labels[i] != 0;
  }
  EXPECT_GT(coloured, c.valid_count() * 99 / 100);
  EXPECT_EQ(labelled_valid, c.valid_count());
}

TEST(CloudIo, PcdAndPlyRoundTripKeepOrderNansColoursAndLabels) {
  TempDir dir;
  core::Cloud c = small_cloud();
  c.labels = {0, 1, 2, 3, 4, 5};
  for (const char* name : {"c.pcd", "c.ply"}) {
    SCOPED_TRACE(name);
    save_cloud(dir.file(name), c);
    const core::Cloud back = load_cloud(dir.file(name));
    ASSERT_EQ(back.size(), c.size());
    EXPECT_EQ(back.width, 3u);
    EXPECT_EQ(back.height, 2u);
    EXPECT_EQ(back.labels, c.labels);
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_EQ(back.points[i].valid(), c.points[i].valid()) << i;
      if (!c.points[i].valid()) continue;
      EXPECT_FLOAT_EQ(back.points[i].x, c.points[i].x);
      EXPECT_FLOAT_EQ(back.points[i].z, c.points[i].z);
      EXPECT_EQ(back.points[i].r, c.points[i].r);
      EXPECT_EQ(back.points[i].g, c.points[i].g);
      EXPECT_EQ(back.points[i].b, c.points[i].b);
    }
  }
}

TEST(CloudIo, AsciiPcdWithPackedFloatRgbAndNoLabel) {
  TempDir dir;
  // rgb 0x00ff8000 packed in a float is 2.3463969e-38 (orange).
  write_text(dir.file("a.pcd"),
             "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
             "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
             "0.5 0.25 1 2.3463969e-38\nnan nan nan 0\n");
  const core::Cloud c = load_cloud(dir.file("a.pcd"));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_FALSE(c.has_labels());
  EXPECT_FLOAT_EQ(c.points[0].x, 0.5f);
  EXPECT_EQ(c.points[0].r, 255);
  EXPECT_EQ(c.points[0].g, 128);
  EXPECT_EQ(c.points[0].b, 0);
  EXPECT_FALSE(c.points[1].valid());
}

TEST(CloudIo, MissingFileIsNamed) {
  EXPECT_EQ(message_of([] { load_cloud("/nonexistent/x.pcd"); }),
            "cannot read cloud file \"/nonexistent/x.pcd\": no such file");
  EXPECT_EQ(message_of([] { load_cloud("/nonexistent/x.xyz"); }),
            "cannot read cloud file \"/nonexistent/x.xyz\": extension must be .pcd or .ply");
}

TEST(CloudIo, TruncatedBinaryFileIsRejected) {
  TempDir dir;
  save_cloud(dir.file("full.pcd"), small_cloud());
  std::ifstream in(dir.file("full.pcd"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write_text(dir.file("cut.pcd"), bytes.substr(0, bytes.size() - 20));
  const std::string m = message_of([&] { load_cloud(dir.file("cut.pcd")); });
  EXPECT_EQ(m.rfind("cannot read cloud file \"" + dir.file("cut.pcd") + "\": malformed or truncated", 0), 0u)
      << m;
}

TEST(CloudIo, TruncatedAsciiFileIsRejected) {
  TempDir dir;
  write_text(dir.file("t.pcd"),
             "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
             "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
             "0.5 0.25 1 0\n");
  EXPECT_NE(message_of([&] { load_cloud(dir.file("t.pcd")); }), "(no error)");
}

TEST(CloudIo, WrongHeaderIsRejected) {
  TempDir dir;
  write_text(dir.file("h.pcd"), "this is not a point cloud\n1 2 3\n");
  EXPECT_EQ(message_of([&] { load_cloud(dir.file("h.pcd")); }),
            "cannot read cloud file \"" + dir.file("h.pcd") + "\": malformed PCD header: no FIELDS line");
  write_text(dir.file("n.pcd"),
             "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4\nTYPE F F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 0\n");
  EXPECT_EQ(message_of([&] { load_cloud(dir.file("n.pcd")); }),
            "cannot read cloud file \"" + dir.file("n.pcd") +
                "\": malformed PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  write_text(dir.file("h.ply"), "not a ply\n");
  EXPECT_EQ(message_of([&] { load_cloud(dir.file("h.ply")); }),
            "cannot read cloud file \"" + dir.file("h.ply") +
                "\": malformed PLY header: the first line is not \"ply\"");
  write_text(dir.file("empty.ply"), "");
  EXPECT_EQ(message_of([&] { load_cloud(dir.file("empty.ply")); }),
            "cannot read cloud file \"" + dir.file("empty.ply") + "\": the file is empty");
}

TEST(CloudIo, EmptyCloudAndMissingColourAreRejected) {
  TempDir dir;
  write_text(dir.file("e.pcd"),
             "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
             "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  EXPECT_EQ(message_of([&] { load_cloud(dir.file("e.pcd")); }),
            "cannot read cloud file \"" + dir.file("e.pcd") + "\": the cloud has no points");
  write_text(dir.file("xyz.pcd"),
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
             "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_EQ(message_of([&] { load_cloud(dir.file("xyz.pcd")); }),
            "cloud file \"" + dir.file("xyz.pcd") +
                "\" has no colour (fields: x y z); affmap needs an rgb or rgba field");
}

TEST(CloudIo, SaveRejectsUnknownExtensionAndInconsistentCloud) {
  TempDir dir;
  EXPECT_EQ(message_of([&] { save_cloud(dir.file("c.txt"), small_cloud()); }),
            "cannot write cloud file \"" + dir.file("c.txt") + "\": extension must be .pcd or .ply");
  core::Cloud bad = small_cloud();
  bad.width = 5;
  EXPECT_EQ(message_of([&] { save_cloud(dir.file("c.pcd"), bad); }),
            "cloud is 5x2 but has 6 points");
}

}  // namespace
}  // namespace affmap::engine::perception
