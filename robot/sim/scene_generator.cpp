#include "robot/sim/scene_generator.h"

#include <algorithm>
#include <map>
#include <utility>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "robot/sim/internal/catalogue.h"
#include "robot/sim/internal/draws.h"
#include "robot/sim/internal/fixtures.h"
#include "robot/sim/internal/layout.h"
#include "robot/sim/internal/scene_text.h"
#include "robot/sim/internal/visibility.h"
#include "robot/sim/scene_check.h"
#include "robot/sim/scene_json.h"

namespace affmap::robot::sim {
namespace {

using internal::Fixtures;
using internal::Group;
using internal::Layout;
using internal::Palette;
using internal::Placed;
using internal::PlacedGroup;
using internal::Rng;

constexpr int kMinObjects = 6;
/// Least pixels of the robot's frame on a movable object, on a cap and on
/// the status display (the screen locator wants 300).
constexpr int kSeenObject = 60;
constexpr int kSeenCap = 20;
constexpr int kSeenStatus = 400;

std::uint64_t name_hash(const std::string& name) {  // FNV-1a
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

struct Clutter {
  int target;  ///< objects wanted
  float gap;   ///< between groups, metres
};

Clutter draw_clutter(Rng& rng) {
  const double u = rng.uniform(0.0, 1.0);
  if (u < 0.3) return {internal::integer(rng, 6, 9), internal::uniform(rng, 0.03, 0.06)};
  if (u < 0.7) return {internal::integer(rng, 10, 14), internal::uniform(rng, 0.02, 0.035)};
  return {internal::integer(rng, 15, 20), internal::uniform(rng, 0.012, 0.02)};
}

float area(const Group& g) {
  const Eigen::AlignedBox3f box = g.box();
  return box.sizes().x() * box.sizes().y();
}

/// The regular groups of a scene: recipes drawn by weight, within their
/// limits, until `target` objects.
std::vector<Group> draw_regular(Rng& rng, int target, const Palette& palette) {
  const std::vector<internal::Recipe>& recipes = internal::recipes();
  std::vector<int> used(recipes.size(), 0);
  std::vector<Group> out;
  int count = 0;
  for (int attempt = 0; attempt < 60 && count < target; ++attempt) {
    std::vector<double> weights;
    for (std::size_t r = 0; r < recipes.size(); ++r) {
      weights.push_back(used[r] < recipes[r].max_per_scene ? recipes[r].weight : 0.0);
    }
    const std::size_t r = internal::weighted(rng, weights);
    Group g = recipes[r].draw(rng, palette);
    if (static_cast<int>(g.members.size()) > target - count) continue;
    ++used[r];
    count += static_cast<int>(g.members.size());
    out.push_back(std::move(g));
  }
  return out;
}

/// Fixtures placed, the groups of one draw: held-out objects first (so a
/// novel scene keeps them), then the largest first; small singles fill in.
std::vector<PlacedGroup> draw_groups(Rng& rng, const SceneFamily& family, const Fixtures& fixtures,
                                     const Palette& palette) {
  const Clutter clutter = draw_clutter(rng);
  Layout layout(fixtures, clutter.gap);
  const int held_out = family.held_out_max > 0 ? internal::integer(rng, family.held_out_min, family.held_out_max) : 0;
  for (int k = 0; k < held_out; ++k) layout.place(internal::held_out_single(rng, palette), rng);
  std::vector<Group> rest;
  if (internal::chance(rng, 0.4)) rest.push_back(internal::heavy(rng, palette));
  int count = static_cast<int>(layout.objects());
  for (const Group& g : rest) count += static_cast<int>(g.members.size());
  for (Group& g : draw_regular(rng, clutter.target - count, palette)) rest.push_back(std::move(g));
  std::stable_sort(rest.begin(), rest.end(), [](const Group& a, const Group& b) { return area(a) > area(b); });
  for (Group& g : rest) layout.place(std::move(g), rng);
  for (int attempt = 0; attempt < 40 && static_cast<int>(layout.objects()) < clutter.target; ++attempt) {
    layout.place(internal::small_single(rng, palette), rng, 20);
  }
  return std::move(layout.groups());
}

struct Assembled {
  std::vector<Placed> objects;      // fixtures first
  std::vector<int> group_of;        // per object; -1 for fixtures
  std::vector<GeneratedObject> movable;
};

/// Names the objects (kind_1, kind_2…) and says what each stands on.
Assembled assemble(const Fixtures& fixtures, const std::vector<PlacedGroup>& groups) {
  Assembled out;
  for (const Placed& p : fixtures.objects) {
    out.objects.push_back(p);
    out.group_of.push_back(-1);
  }
  std::map<std::string, int> counts;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const PlacedGroup& group = groups[g];
    std::vector<std::string> names;
    for (std::size_t i = 0; i < group.size(); ++i) {
      const internal::Member& m = group.group.members[i];
      const std::string& kind = m.thing.kind();
      names.push_back(kind + "_" + std::to_string(++counts[kind]));
      const std::string on = m.on < 0 ? "table" : names[static_cast<std::size_t>(m.on)];
      out.objects.emplace_back(names.back(), m.thing, group.position(i), group.member_yaw(i), on);
      out.group_of.push_back(static_cast<int>(g));
      out.movable.push_back({names.back(), kind, m.thing.held_out()});
    }
  }
  return out;
}

std::string describe(const char* what, int seen, int wanted) {
  return std::string(what) + " is seen by " + std::to_string(seen) + " pixels of the robot's camera (" +
         std::to_string(wanted) + " wanted)";
}

/// Takes out the groups with an object the camera hardly sees.
/// @throw affmap::Error when a cap or the status display is hidden
void drop_hidden(std::vector<PlacedGroup>* groups, const Assembled& assembled, const Scene& scene,
                 std::uint64_t seed) {
  const std::vector<std::vector<int>> pixels = internal::pixels_per_part(scene, seed);
  std::vector<bool> hidden(groups->size(), false);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    int total = 0;
    for (std::size_t p = 0; p < o.parts.size(); ++p) {
      total += pixels[i][p];
      if (o.parts[p].role == PartRole::cap && pixels[i][p] < kSeenCap) {
        throw Error(describe(("a cap of \"" + o.name + "\"").c_str(), pixels[i][p], kSeenCap));
      }
      if (o.parts[p].role == PartRole::status && pixels[i][p] < kSeenStatus) {
        throw Error(describe("the status display", pixels[i][p], kSeenStatus));
      }
    }
    const int g = assembled.group_of[i];
    if (g >= 0 && total < kSeenObject) hidden[static_cast<std::size_t>(g)] = true;
  }
  std::vector<PlacedGroup> kept;
  for (std::size_t g = 0; g < groups->size(); ++g) {
    if (!hidden[g]) kept.push_back(std::move((*groups)[g]));
  }
  *groups = std::move(kept);
}

GeneratedScene draw_once(const SceneFamily& family, std::uint64_t seed, std::uint64_t draw_seed) {
  Rng rng(draw_seed);
  const bool with_panel = internal::chance(rng, family.panel_fraction);
  const Fixtures fixtures = internal::draw_fixtures(rng, with_panel);
  const Palette palette(fixtures.table_colour, fixtures.panel_colours);
  std::vector<PlacedGroup> groups = draw_groups(rng, family, fixtures, palette);
  const std::string name = generated_scene_name(family.name, seed);
  const auto build = [&](Assembled* assembled) {
    *assembled = assemble(fixtures, groups);
    const std::string text = internal::scene_text(name, fixtures.region, assembled->objects);
    return std::make_pair(text, scene_from_json(nlohmann::json::parse(text)));
  };
  Assembled assembled;
  std::pair<std::string, Scene> built = build(&assembled);
  const std::size_t drawn = groups.size();
  drop_hidden(&groups, assembled, built.second, draw_seed);
  if (groups.size() < drawn) built = build(&assembled);
  std::string& text = built.first;
  Scene& scene = built.second;
  if (static_cast<int>(assembled.movable.size()) < kMinObjects) {
    throw Error("only " + std::to_string(assembled.movable.size()) + " objects found a free place the camera sees (" +
                std::to_string(kMinObjects) + " wanted)");
  }
  int held_out = 0;
  for (const GeneratedObject& o : assembled.movable) held_out += o.held_out ? 1 : 0;
  if (held_out < family.held_out_min) {
    throw Error("only " + std::to_string(held_out) + " held-out objects found a free place the camera sees");
  }
  check_scene(scene);  // the physics' word: throws when it refuses
  GeneratedScene out;
  out.family = family.name;
  out.seed = seed;
  out.name = name;
  out.text = std::move(text);
  out.scene = std::move(scene);
  out.objects = std::move(assembled.movable);
  out.panel_place = fixtures.panel_place;
  out.screen_place = fixtures.screen_place;
  out.caps = with_panel ? fixtures.caps : 0;
  return out;
}

}  // namespace

const std::vector<SceneFamily>& scene_families() {
  static const std::vector<SceneFamily> families = {
      {"tuning", "seeds 1-999 (use 1-100 for any choice of a preset or a parameter)", 1, 999, 1.0, 0, 0},
      {"eval", "seeds 1000 and above: the same kinds of objects as tuning", 1000, 999999999, 1.0, 0, 0},
      {"novel", "seeds 1000 and above: also 2-4 objects of kinds held out of tuning and eval", 1000, 999999999,
       1.0, 2, 4},
      {"tuning-pushlift", "as tuning, for push and lift: a third of the scenes have no panel or screen", 1, 999,
       2.0 / 3.0, 0, 0},
      {"eval-pushlift", "as eval, for push and lift: a third of the scenes have no panel or screen", 1000,
       999999999, 2.0 / 3.0, 0, 0},
      {"novel-pushlift", "as novel, for push and lift: a third of the scenes have no panel or screen", 1000,
       999999999, 2.0 / 3.0, 2, 4},
  };
  return families;
}

const SceneFamily& scene_family(const std::string& name) {
  std::string names;
  for (const SceneFamily& f : scene_families()) {
    if (f.name == name) return f;
    names += (names.empty() ? "" : ", ") + f.name;
  }
  throw Error("unknown scene family \"" + name + "\" (" + names + ")");
}

std::vector<std::string> object_kinds() {
  std::vector<std::string> out;
  for (const internal::Kind& k : internal::catalogue()) out.emplace_back(k.name);
  return out;
}

std::vector<std::string> held_out_kinds() {
  std::vector<std::string> out;
  for (const internal::Kind& k : internal::catalogue()) {
    if (k.held_out) out.emplace_back(k.name);
  }
  return out;
}

std::string generated_scene_name(const std::string& family, std::uint64_t seed) {
  return family + "-" + std::to_string(seed);
}

GeneratedScene generate_scene(const std::string& family_name, std::uint64_t seed) {
  const SceneFamily& family = scene_family(family_name);
  if (seed < family.first_seed || seed > family.last_seed) {
    throw Error("scene family " + family.name + " takes seeds " + std::to_string(family.first_seed) + " to " +
                std::to_string(family.last_seed) + ", got " + std::to_string(seed));
  }
  std::vector<std::string> refusals;
  for (int draw = 0; draw <= kMaxRedraws; ++draw) {
    const std::uint64_t draw_seed = internal::hash3(name_hash(family.name), seed, static_cast<std::uint64_t>(draw));
    try {
      GeneratedScene out = draw_once(family, seed, draw_seed);
      out.redraws = draw;
      out.refusals = std::move(refusals);
      return out;
    } catch (const Error& e) {
      refusals.push_back("draw " + std::to_string(draw + 1) + ": " + e.what());
    }
  }
  throw Error("no valid scene for family " + family.name + " seed " + std::to_string(seed) + " in " +
              std::to_string(kMaxRedraws + 1) + " draws; the last: " + refusals.back());
}

}  // namespace affmap::robot::sim
