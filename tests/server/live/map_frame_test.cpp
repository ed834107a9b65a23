// Map frames: the binary layouts of docs/api.md (the scene once, values per
// supervoxel), decimation, colours and weights per stream, the target, the
// scene shared by captures of the same cloud, and the caches.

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

// Where the supervoxel ids of a scene frame of n points begin (16 bits each).
std::size_t ids_at(std::size_t n) { return (kSceneHeaderBytes + 9 * n + 3) / 4 * 4; }

TEST(MapFrame, TheSceneFrameCarriesEveryPointQuantised) {
  World w;
  ASSERT_TRUE(w.action);
  const auto maps = MapSource::capture(7, 9, w.explorer, w.action, {});
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->scene().size(), testing::kScriptedSegments);  // the missing returns are left out
  const std::string& f = *maps->scene_frame(1000);
  const std::size_t n = testing::kScriptedSegments;
  // Not organised: no pixels.
  ASSERT_EQ(f.size(), scene_layout(n, 2, 0).bytes);
  EXPECT_EQ(f.size(), (ids_at(n) + 2 * n + 3) / 4 * 4);
  EXPECT_EQ(f.substr(0, 4), "AFS2");
  EXPECT_EQ(read<std::uint8_t>(f, 4), 1);
  EXPECT_EQ(read<std::uint8_t>(f, 5), kSceneSegments16);  // not decimated, no pixel bitmap
  EXPECT_EQ(read<std::uint16_t>(f, 6), kSceneHeaderBytes);
  EXPECT_EQ(read<std::int64_t>(f, 8), 7);
  EXPECT_EQ(read<std::int64_t>(f, 16), 9);
  EXPECT_EQ(read<std::uint64_t>(f, 24), maps->scene_id());
  EXPECT_NE(maps->scene_id(), 0u);
  EXPECT_EQ(read<std::uint32_t>(f, 32), n);
  EXPECT_EQ(read<std::uint32_t>(f, 40), n);
  EXPECT_EQ(read<std::uint32_t>(f, 44), 0u);  // not organised
  EXPECT_EQ(read<std::uint32_t>(f, 52), 1u);  // stride
  float origin[3], scale[3];
  for (int a = 0; a < 3; ++a) {
    origin[a] = read<float>(f, 56 + 4 * a);
    scale[a] = read<float>(f, 68 + 4 * a);
  }
  EXPECT_FLOAT_EQ(origin[0], 0.0f);
  EXPECT_FLOAT_EQ(scale[0], 0.1f * float(n - 1) / 65535.0f);
  EXPECT_EQ(scale[1], 0.0f);  // every point at the same y
  for (std::size_t i = 0; i < n; ++i) {
    const float x = origin[0] + read<std::uint16_t>(f, kSceneHeaderBytes + 6 * i) * scale[0];
    EXPECT_NEAR(x, float(i) * 0.1f, scale[0]) << i;
    EXPECT_FLOAT_EQ(origin[1] + read<std::uint16_t>(f, kSceneHeaderBytes + 6 * i + 2) * scale[1], -0.2f);
    EXPECT_EQ(read<std::uint8_t>(f, kSceneHeaderBytes + 6 * n + 3 * i), std::uint8_t(10 * i));  // r
    EXPECT_EQ(read<std::uint8_t>(f, kSceneHeaderBytes + 6 * n + 3 * i + 2), 30);                // b
    EXPECT_EQ(read<std::uint16_t>(f, ids_at(n) + 2 * i), i);  // supervoxel of point i
  }
}

TEST(MapFrame, AnOrganisedCloudsPixelsAreABitmap) {
  World w;
  w.explorer.outcome(core::Outcome{}, World::observation(101));
  core::Observation o = World::observation(102);
  o.cloud.width = 7;
  o.cloud.height = 2;  // 14 pixels, the last two without a return
  w.explorer.observe(std::move(o));
  const auto maps = MapSource::capture(1, 2, w.explorer, std::nullopt, {});
  const std::size_t n = testing::kScriptedSegments;
  const std::string& f = *maps->scene_frame(1000);
  const SceneLayout layout = scene_layout(n, 2, 14);
  ASSERT_EQ(f.size(), layout.bytes);
  EXPECT_EQ(layout.bytes - layout.pixels, 2u);  // 14 bits
  EXPECT_EQ(read<std::uint8_t>(f, 5), kSceneSegments16 | kScenePixelBitmap);
  EXPECT_EQ(read<std::uint32_t>(f, 44), 7u);
  EXPECT_EQ(read<std::uint32_t>(f, 48), 2u);
  EXPECT_EQ(read<std::uint16_t>(f, layout.pixels), 0x0FFF);  // pixels 0–11
  // Every 3rd point: pixels 0, 3, 6, 9.
  const std::string& d = *maps->scene_frame(5);
  const SceneLayout dl = scene_layout(4, 2, 14);
  ASSERT_EQ(d.size(), dl.bytes);
  EXPECT_EQ(read<std::uint8_t>(d, 5), kSceneDecimated | kSceneSegments16 | kScenePixelBitmap);
  EXPECT_EQ(read<std::uint16_t>(d, dl.pixels), (1 << 0) | (1 << 3) | (1 << 6) | (1 << 9));
  EXPECT_EQ(read<std::uint16_t>(d, dl.segments + 2), 3u);
}

TEST(MapFrame, AValueFrameHoldsOneColourAndValuePerSupervoxel) {
  World w;
  const auto maps = MapSource::capture(7, 9, w.explorer, w.action, {});
  const std::size_t n = testing::kScriptedSegments;
  const std::string& f = *maps->frame(MapStream::relevance);
  ASSERT_EQ(f.size(), kValueHeaderBytes + kValueBytes * n);
  EXPECT_EQ(f.substr(0, 4), "AFV2");
  EXPECT_EQ(read<std::uint8_t>(f, 4), 2);
  EXPECT_EQ(read<std::uint16_t>(f, 6), kValueHeaderBytes);
  EXPECT_EQ(read<std::int64_t>(f, 8), 7);
  EXPECT_EQ(read<std::int64_t>(f, 16), 9);
  EXPECT_EQ(read<std::uint64_t>(f, 24), maps->scene_id());
  EXPECT_EQ(read<std::uint32_t>(f, 32), n);
  EXPECT_EQ(read<std::int32_t>(f, 40), static_cast<std::int32_t>(w.action->segment_id));
  EXPECT_FLOAT_EQ(read<float>(f, 44), w.action->target.x());
  EXPECT_EQ(read<std::uint32_t>(f, 60), 1u);  // the run's first capture
  const auto& relevance = w.explorer.relevance();
  for (std::size_t s = 0; s < n; ++s) {
    const float p = static_cast<float>(relevance[static_cast<Eigen::Index>(s)]);
    const core::Rgb expected = engine::perception::weight_colour(p);
    EXPECT_EQ(read<std::uint8_t>(f, kValueHeaderBytes + 4 * s), expected.r);
    EXPECT_EQ(read<std::uint8_t>(f, kValueHeaderBytes + 4 * s + 3), static_cast<std::uint8_t>(std::lround(255 * p)));
    EXPECT_FLOAT_EQ(read<float>(f, kValueHeaderBytes + 4 * n + 4 * s), p);
  }
  // Learnt: effect supervoxels score higher than the others.
  EXPECT_GT(relevance[10], relevance[1]);
  // The scene's own value frame: the target, no values.
  const std::string& scene = *maps->frame(MapStream::scene);
  EXPECT_EQ(scene.size(), kValueHeaderBytes);
  EXPECT_EQ(read<std::uint32_t>(scene, 32), 0u);
  EXPECT_EQ(read<std::int32_t>(scene, 40), static_cast<std::int32_t>(w.action->segment_id));
}

TEST(MapFrame, ALiveViewIsFlaggedAndSharesTheRunsNumbering) {
  World w;
  const auto acted = MapSource::capture(7, 9, w.explorer, w.action, {});
  EXPECT_FALSE(acted->live());
  EXPECT_EQ(read<std::uint8_t>(*acted->frame(MapStream::relevance), 5), 0);
  // Another view, scored apart from the explorer (the live map does so).
  const engine::explore::Scoring scoring = w.explorer.scoring();
  const engine::explore::Scene view = testing::describe_scripted(World::observation(200));
  const engine::explore::Scoring::Maps scored = scoring.score(view);
  const ScoredScene live_scene{view, scored.relevance, scored.choice, "push", {230, 25, 75}, true};
  const Eigen::Vector3f target(0.3f, -0.2f, 1.0f);
  const auto live = MapSource::capture(7, 10, live_scene, target, -1, {}, acted.get());
  ASSERT_TRUE(live);
  EXPECT_TRUE(live->live());
  EXPECT_EQ(live->sequence(), 2u);  // after the run's own capture
  // The scripted view has the same points as the scene acted on: it shares its scene.
  EXPECT_EQ(&live->scene(), &acted->scene());
  for (MapStream stream : kMapStreams) {
    const std::string& f = *live->frame(stream);
    EXPECT_EQ(read<std::uint8_t>(f, 5), kValuesLive) << to_string(stream);
    EXPECT_EQ(read<std::int32_t>(f, 40), -1);  // the target lies in no supervoxel of this view
    EXPECT_FLOAT_EQ(read<float>(f, 44), 0.3f);
  }
  const std::string& relevance = *live->frame(MapStream::relevance);
  const std::size_t n = testing::kScriptedSegments;
  for (std::size_t s = 0; s < n; ++s) {
    EXPECT_FLOAT_EQ(read<float>(relevance, kValueHeaderBytes + 4 * n + 4 * s),
                    static_cast<float>(scored.relevance[static_cast<Eigen::Index>(s)]));
  }
  ASSERT_TRUE(live->target());
  EXPECT_TRUE(live->target()->isApprox(target));
  const nlohmann::json json = live->to_json(MapStream::choice);
  EXPECT_EQ(json["live"], true);
  EXPECT_TRUE(json["target"]["segment"].is_null());
  EXPECT_EQ(acted->to_json(MapStream::choice)["target"]["segment"], w.action->segment_id);
}

TEST(MapFrame, StreamsColourAndWeighDifferently) {
  World w;
  const auto maps = MapSource::capture(1, 1, w.explorer, w.action, {});
  const std::size_t n = testing::kScriptedSegments;
  const std::string& choice = *maps->frame(MapStream::choice);
  const Eigen::VectorXd distribution = w.explorer.choice_distribution();
  EXPECT_FLOAT_EQ(read<float>(choice, 56), static_cast<float>(distribution.maxCoeff()));
  std::uint8_t highest = 0;
  for (std::size_t s = 0; s < n; ++s) {
    highest = std::max(highest, read<std::uint8_t>(choice, kValueHeaderBytes + 4 * s + 3));
    EXPECT_FLOAT_EQ(read<float>(choice, kValueHeaderBytes + 4 * n + 4 * s),
                    static_cast<float>(distribution[static_cast<Eigen::Index>(s)]));
  }
  EXPECT_EQ(highest, 255);  // the most likely target has full weight
  const std::string& affordances = *maps->frame(MapStream::affordances);
  for (std::size_t s = 0; s < n; ++s) {
    const double p = w.explorer.relevance()[static_cast<Eigen::Index>(s)];
    const auto weight = read<std::uint8_t>(affordances, kValueHeaderBytes + 4 * s + 3);
    if (p < 0.5) EXPECT_EQ(weight, 0) << s;  // under the threshold
    else EXPECT_GT(weight, 0) << s;
  }
  // Per point (RViz): the scene in its camera colours, the maps by supervoxel.
  const MapSource::Points scene = maps->points(MapStream::scene);
  EXPECT_EQ(scene.colours[3].r, 30);
  EXPECT_FLOAT_EQ(scene.weights[3], 1.0f);
  const MapSource::Points relevance = maps->points(MapStream::relevance);
  EXPECT_EQ(relevance.colours[4].r, read<std::uint8_t>(*maps->frame(MapStream::relevance), kValueHeaderBytes + 16));
}

TEST(MapFrame, DecimatesTheSceneToTheBudgetAndCachesPerBudget) {
  World w;
  const auto maps = MapSource::capture(1, 1, w.explorer, std::nullopt, {});
  const auto a = maps->scene_frame(5);
  EXPECT_EQ(read<std::uint32_t>(*a, 32), 4u);  // every 3rd of 12
  EXPECT_EQ(read<std::uint32_t>(*a, 52), 3u);
  EXPECT_EQ(read<std::uint8_t>(*a, 5), kSceneDecimated | kSceneSegments16);
  EXPECT_EQ(a->size(), scene_layout(4, 2, 0).bytes);
  EXPECT_EQ(read<std::uint16_t>(*a, ids_at(4) + 2), 3u);  // the second point is supervoxel 3
  EXPECT_EQ(maps->scene_frame(5).get(), a.get());  // shared
  EXPECT_NE(maps->scene_frame(6).get(), a.get());
  const auto values = maps->frame(MapStream::relevance);
  EXPECT_EQ(read<std::int32_t>(*values, 40), -1);  // no target
  EXPECT_TRUE(std::isnan(read<float>(*values, 44)));
  EXPECT_EQ(maps->frame(MapStream::relevance).get(), values.get());  // one per stream, for every budget
  const nlohmann::json j = maps->scene().to_json(5);
  EXPECT_EQ(j["points"].size(), 4u);
  EXPECT_EQ(j["total_points"], 12);
  EXPECT_EQ(j["scene"], std::to_string(maps->scene_id()));
  const nlohmann::json v = maps->to_json(MapStream::relevance);
  EXPECT_EQ(v["supervoxels"].size(), testing::kScriptedSegments);
  EXPECT_TRUE(v["target"].is_null());
}

TEST(MapFrame, TheSameCloudSharesItsSceneAndANewOneDoesNot) {
  World w;
  const auto first = MapSource::capture(1, 1, w.explorer, w.action, {});
  const auto encoded = first->scene_frame(1000);
  // The same scene rescored (after learning): the same geometry, one more capture.
  const auto second = MapSource::capture(1, 1, w.explorer, w.action, {}, first.get());
  EXPECT_EQ(&second->scene(), &first->scene());
  EXPECT_EQ(second->scene_frame(1000).get(), encoded.get());
  EXPECT_EQ(second->sequence(), 2u);
  // Without the previous capture: a new object, the same id (the id is the content's).
  const auto alone = MapSource::capture(1, 1, w.explorer, w.action, {});
  EXPECT_NE(&alone->scene(), &first->scene());
  EXPECT_EQ(alone->scene_id(), first->scene_id());
  // Another cloud: another scene.
  w.explorer.outcome(core::Outcome{}, World::observation(101));
  core::Observation moved = World::observation(102);
  moved.cloud.points[2].x += 0.01f;
  w.explorer.observe(std::move(moved));
  const auto third = MapSource::capture(1, 2, w.explorer, std::nullopt, {}, second.get());
  EXPECT_NE(third->scene_id(), first->scene_id());
  EXPECT_EQ(third->sequence(), 3u);
  EXPECT_EQ(frame_scene_id(*third->frame(MapStream::choice)), third->scene_id());
  EXPECT_EQ(frame_scene_id(*third->scene_frame(10)), third->scene_id());
}

TEST(MapFrame, RequirementsJoinTheAffordancesMap) {
  World w;
  const std::size_t n = testing::kScriptedSegments;
  ExtraLayer push{"reach", {0, 255, 0}, Eigen::VectorXf::Ones(static_cast<Eigen::Index>(n))};
  const auto maps = MapSource::capture(1, 1, w.explorer, w.action, {push});
  const std::string& f = *maps->frame(MapStream::affordances);
  for (std::size_t s = 0; s < n; ++s) EXPECT_EQ(read<std::uint8_t>(f, kValueHeaderBytes + 4 * s + 3), 255) << s;
}

TEST(MapFrame, StreamNames) {
  for (MapStream s : kMapStreams) EXPECT_EQ(parse_map_stream(to_string(s)), s);
  EXPECT_FALSE(parse_map_stream("colour"));
}

}  // namespace
}  // namespace affmap::server::live
