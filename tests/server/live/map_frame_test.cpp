// Map frames: the binary layout of docs/api.md, decimation, colours and
// weights per stream, the target, and the cache shared by subscribers.

#include "server/live/map_frame.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/explore/explorer.h"
#include "engine/perception/display.h"
#include "tests/support/scripted_world.h"

namespace affmap::server::live {
namespace {

using engine::explore::Explorer;

// gtest's ASSERT_* cannot be used in a constructor.
#define ASSERT_TRUE_OR_THROW(x) \
  if (!(x)) throw std::runtime_error(#x " failed")

template <typename T>
T read(const std::string& frame, std::size_t offset) {
  T value;
  std::memcpy(&value, frame.data() + offset, sizeof(T));
  return value;
}

struct World {
  Explorer explorer;
  std::optional<core::Action> action;

  World()
      : explorer(
            [] {
              engine::explore::AffordanceSpec s;
              s.name = "push";
              return s;
            }(),
            {}, [] {
              engine::cmm::Options o;
              o.initial_variance = 1e-4;
              return o;
            }(),
            2, testing::describe_scripted, std::make_unique<testing::ScriptedDetector>(), {}, 5) {
    // Learn a few interactions so that the relevance is not 0.5 everywhere.
    for (int k = 0; k < 8; ++k) {
      explorer.observe(observation(k));
      ASSERT_TRUE_OR_THROW(explorer.next_action());
      explorer.outcome(core::Outcome{}, observation(k + 0.5));
    }
    explorer.observe(observation(100));
    action = explorer.next_action();
  }

  // One valid point per supervoxel, with a colour, plus two missing returns.
  static core::Observation observation(double stamp) {
    core::Observation o = testing::scripted_observation(stamp);
    o.cloud.points.resize(testing::kScriptedSegments + 2);
    o.cloud.width = static_cast<std::uint32_t>(o.cloud.points.size());
    for (std::size_t i = 0; i < testing::kScriptedSegments; ++i) {
      o.cloud.points[i] = {float(i) * 0.1f, -0.2f, 1.0f, std::uint8_t(10 * i), 20, 30};
    }
    return o;
  }
};

TEST(MapFrame, LayoutHeaderAndEveryPoint) {
  World w;
  ASSERT_TRUE(w.action);
  const auto maps = MapSource::capture(7, 9, w.explorer, w.action, {});
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->size(), testing::kScriptedSegments);  // the missing returns are left out
  const std::string& f = *maps->frame(MapStream::relevance, 1000);
  const std::size_t n = testing::kScriptedSegments;
  ASSERT_EQ(f.size(), kMapHeaderBytes + kMapPointBytes * n);
  EXPECT_EQ(f.substr(0, 4), "AFM1");
  EXPECT_EQ(read<std::uint8_t>(f, 4), 2);
  EXPECT_EQ(read<std::uint8_t>(f, 5), 0);  // not decimated
  EXPECT_EQ(read<std::uint16_t>(f, 6), 64);
  EXPECT_EQ(read<std::int64_t>(f, 8), 7);
  EXPECT_EQ(read<std::int64_t>(f, 16), 9);
  EXPECT_EQ(read<std::uint32_t>(f, 24), n);
  EXPECT_EQ(read<std::uint32_t>(f, 28), n);
  EXPECT_EQ(read<std::uint32_t>(f, 32), 0u);  // not organised
  EXPECT_EQ(read<std::int32_t>(f, 40), static_cast<std::int32_t>(w.action->segment_id));
  EXPECT_FLOAT_EQ(read<float>(f, 44), w.action->target.x());
  const auto& relevance = w.explorer.relevance();
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_FLOAT_EQ(read<float>(f, 64 + 12 * i), float(i) * 0.1f);
    EXPECT_FLOAT_EQ(read<float>(f, 64 + 12 * i + 8), 1.0f);
    const std::size_t c = 64 + 12 * n + 4 * i;
    const float p = static_cast<float>(relevance[static_cast<Eigen::Index>(i)]);
    const core::Rgb expected = engine::perception::weight_colour(p);
    EXPECT_EQ(read<std::uint8_t>(f, c), expected.r);
    EXPECT_EQ(read<std::uint8_t>(f, c + 3), static_cast<std::uint8_t>(std::lround(255 * p)));
    EXPECT_EQ(read<std::uint32_t>(f, 64 + 16 * n + 4 * i), i);  // supervoxel of point i
    EXPECT_EQ(read<std::uint32_t>(f, 64 + 20 * n + 4 * i), i);  // its pixel
  }
  // Learnt: effect supervoxels score higher than the others.
  EXPECT_GT(relevance[10], relevance[1]);
}

TEST(MapFrame, StreamsColourAndWeighDifferently) {
  World w;
  const auto maps = MapSource::capture(1, 1, w.explorer, w.action, {});
  const std::size_t n = testing::kScriptedSegments;
  const std::string& scene = *maps->frame(MapStream::scene, 1000);
  EXPECT_EQ(read<std::uint8_t>(scene, 64 + 12 * n + 4 * 3), 30);  // r of point 3
  EXPECT_EQ(read<std::uint8_t>(scene, 64 + 12 * n + 4 * 3 + 3), 255);
  const std::string& choice = *maps->frame(MapStream::choice, 1000);
  const Eigen::VectorXd distribution = w.explorer.choice_distribution();
  EXPECT_FLOAT_EQ(read<float>(choice, 56), static_cast<float>(distribution.maxCoeff()));
  std::uint8_t highest = 0;
  for (std::size_t i = 0; i < n; ++i) highest = std::max(highest, read<std::uint8_t>(choice, 64 + 12 * n + 4 * i + 3));
  EXPECT_EQ(highest, 255);  // the most likely target has full weight
  const std::string& affordances = *maps->frame(MapStream::affordances, 1000);
  for (std::size_t i = 0; i < n; ++i) {
    const double p = w.explorer.relevance()[static_cast<Eigen::Index>(i)];
    const auto weight = read<std::uint8_t>(affordances, 64 + 12 * n + 4 * i + 3);
    if (p < 0.5) EXPECT_EQ(weight, 0) << i;  // under the threshold
    else EXPECT_GT(weight, 0) << i;
  }
}

TEST(MapFrame, DecimatesToTheBudgetAndCachesPerBudget) {
  World w;
  const auto maps = MapSource::capture(1, 1, w.explorer, std::nullopt, {});
  const auto a = maps->frame(MapStream::relevance, 5);
  EXPECT_EQ(read<std::uint32_t>(*a, 24), 4u);  // every 3rd of 12
  EXPECT_EQ(read<std::uint8_t>(*a, 5), 1);
  EXPECT_EQ(read<std::uint32_t>(*a, 64 + 16 * 4 + 4), 3u);  // the second point is supervoxel 3
  EXPECT_EQ(read<std::int32_t>(*a, 40), -1);  // no target
  EXPECT_TRUE(std::isnan(read<float>(*a, 44)));
  EXPECT_EQ(maps->frame(MapStream::relevance, 5).get(), a.get());  // shared
  EXPECT_NE(maps->frame(MapStream::relevance, 6).get(), a.get());
  const nlohmann::json j = maps->to_json(MapStream::relevance, 5);
  EXPECT_EQ(j["points"].size(), 4u);
  EXPECT_EQ(j["total_points"], 12);
  EXPECT_TRUE(j["target"].is_null());
}

TEST(MapFrame, RequirementsJoinTheAffordancesMap) {
  World w;
  const std::size_t n = testing::kScriptedSegments;
  ExtraLayer push{"reach", {0, 255, 0}, Eigen::VectorXf::Ones(static_cast<Eigen::Index>(n))};
  const auto maps = MapSource::capture(1, 1, w.explorer, w.action, {push});
  const std::string& f = *maps->frame(MapStream::affordances, 1000);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(read<std::uint8_t>(f, 64 + 12 * n + 4 * i + 3), 255) << i;
}

TEST(MapFrame, StreamNames) {
  for (MapStream s : kMapStreams) EXPECT_EQ(parse_map_stream(to_string(s)), s);
  EXPECT_FALSE(parse_map_stream("colour"));
}

}  // namespace
}  // namespace affmap::server::live
