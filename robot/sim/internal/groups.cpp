#include "robot/sim/internal/groups.h"

#include <algorithm>
#include <cmath>

#include "robot/sim/internal/catalogue.h"
#include "robot/sim/internal/draws.h"

namespace affmap::robot::sim::internal {
namespace {

using V = Eigen::Vector3f;

Group single(std::string recipe, Thing thing) {
  Group g;
  g.recipe = std::move(recipe);
  g.members.push_back({std::move(thing)});
  return g;
}

/// Things small enough to stand on a plate, a tray, a book or a block.
Thing rider(Rng& rng, const Palette& palette) {
  static const std::vector<Thing (*)(Rng&, const Palette&)> makers = {&cube, &brick, &can, &mug, &ball, &flat_box};
  return one_of(rng, makers)(rng, palette);
}

/// Puts up to `count` riders wholly on `top` of member `on` (each a few
/// tries at a random place and yaw; those that do not fit are left out).
/// `top` is taken by value: it usually lies in g.members, which adding a
/// rider may reallocate.
void arrange_on(Group& g, int on, const Top top, int count, Rng& rng, const Palette& palette) {
  const V base = g.members[static_cast<std::size_t>(on)].offset;
  std::vector<Eigen::AlignedBox2f> taken;
  for (int k = 0; k < count; ++k) {
    Thing thing = rider(rng, palette);
    for (int attempt = 0; attempt < 20; ++attempt) {
      const Eigen::Vector2f xy(uniform(rng, top.area.min().x(), top.area.max().x()),
                               uniform(rng, top.area.min().y(), top.area.max().y()));
      const float yaw = uniform(rng, -180, 180);
      const Eigen::AlignedBox2f box = footprint(thing.box(), xy, yaw);
      bool fits = top.area.contains(box);
      for (const auto& other : taken) {
        Eigen::AlignedBox2f apart = other;
        apart.min().array() -= 0.005f;
        apart.max().array() += 0.005f;
        fits = fits && !apart.intersects(box);
      }
      if (!fits) continue;
      taken.push_back(box);
      g.members.push_back({std::move(thing), V(base.x() + xy.x(), base.y() + xy.y(), base.z() + top.z), yaw, on});
      break;
    }
  }
}

Group nested_bowls(Rng& rng, const Palette& palette) {
  Group g;
  g.recipe = "nested_bowls";
  BowlSpec spec = draw_bowl(rng, palette);
  const int n = spec.rim >= 0.07f ? integer(rng, 2, 3) : 2;
  // Each inner bowl is the outer one less d on its rim and base (same height
  // and slope): it stands on the outer's floor, its walls 2–5 mm clear of
  // the outer's (their contacts are what nesting costs).
  const float d = uniform(rng, 0.007, 0.010);
  for (int k = 0; k < n; ++k) {
    g.members.push_back({build_bowl(spec), V(0, 0, static_cast<float>(k) * spec.wall), uniform(rng, -180, 180), k - 1});
    spec.rim -= d;
    spec.base -= d;
    spec.colour = palette.draw(rng);
  }
  return g;
}

Group mug_stack(Rng& rng, const Palette& palette) {
  Group g;
  g.recipe = "mug_stack";
  MugSpec spec = draw_mug(rng, palette);
  const int n = integer(rng, 2, 3);
  float z = 0.0f;
  for (int k = 0; k < n; ++k) {
    // A mug on a mug of its size stands on its rim: centred within 2 mm.
    Thing t = build_mug(spec);
    const float height = t.felt_box().max().z();
    const float dx = k == 0 ? 0.0f : uniform(rng, -0.002, 0.002), dy = k == 0 ? 0.0f : uniform(rng, -0.002, 0.002);
    g.members.push_back({std::move(t), V(dx, dy, z), uniform(rng, -180, 180), k - 1});
    z += height;
    spec.colour = palette.draw(rng);
  }
  return g;
}

Group brick_stack(Rng& rng, const Palette& palette) {
  Group g;
  g.recipe = "brick_stack";
  BrickSpec spec = draw_brick(rng, palette);
  spec.studs = std::max(spec.studs, 3);
  const int n = integer(rng, 2, 3);
  float z = 0.0f, x = 0.0f;
  int below = spec.studs;
  for (int k = 0; k < n; ++k) {
    Thing t = build_brick(spec);
    const float height = t.felt_box().max().z();
    // Edges of equal bricks never coincide: MuJoCo's box-box contact is
    // degenerate there (a brick aligned on one of its size flips over).
    const float dx = k == 0 ? 0.0f : (chance(rng, 0.5) ? 1.0f : -1.0f) * uniform(rng, 0.001, 0.0025);
    const float dy = k == 0 ? 0.0f : (chance(rng, 0.5) ? 1.0f : -1.0f) * uniform(rng, 0.001, 0.0025);
    g.members.push_back({std::move(t), V(x + dx, dy, z), chance(rng, 0.5) ? 0.0f : 180.0f, k - 1});
    z += height;
    // The next one: no longer than this one, shifted by whole studs within it.
    const int studs = integer(rng, 2, below);
    const int shift = integer(rng, 0, below - studs);
    x += (static_cast<float>(shift) - 0.5f * static_cast<float>(below - studs)) * kStudPitch;
    below = studs;
    spec = draw_brick(rng, palette);
    spec.studs = studs;
  }
  return g;
}

Group book_stack(Rng& rng, const Palette& palette) {
  Group g;
  g.recipe = "book_stack";
  BookSpec spec = draw_book(rng, palette);
  const int n = integer(rng, 2, 3);
  float z = 0.0f;
  for (int k = 0; k < n; ++k) {
    Thing t = build_book(spec);
    const float height = t.felt_box().max().z();
    const V at = k == 0 ? V::Zero() : V(uniform(rng, -0.01, 0.01), uniform(rng, -0.01, 0.01), z);
    g.members.push_back({std::move(t), at, k == 0 ? 0.0f : uniform(rng, -8, 8), k - 1});
    z += height;
    // Smaller on larger: the next book is at most this one less 2 cm a side.
    const V next = spec.size;
    spec = draw_book(rng, palette);
    spec.size.x() = std::min(spec.size.x(), next.x() - 0.02f);
    spec.size.y() = std::min(spec.size.y(), next.y() - 0.02f);
    if (spec.size.y() < 0.06f) break;
  }
  return g;
}

Group plate_with(Rng& rng, const Palette& palette) {
  Group g = single("plate_with", plate(rng, palette));
  arrange_on(g, 0, *g.members[0].thing.top, integer(rng, 1, 2), rng, palette);
  return g;
}

Group tray_with(Rng& rng, const Palette& palette) {
  Group g = single("tray_with", tray(rng, palette));
  // Long across the table: the reach region is 28 cm deep at most.
  g.yaw_centre = 90.0f;
  g.yaw_spread = 4.0f;
  arrange_on(g, 0, *g.members[0].thing.top, integer(rng, 0, 2), rng, palette);
  return g;
}

Group small_on_large(Rng& rng, const Palette& palette) {
  static const std::vector<Thing (*)(Rng&, const Palette&)> bases = {&book, &flat_box, &cube};
  Group g;
  for (int attempt = 0; attempt < 10 && g.members.size() < 2; ++attempt) {
    g = single("small_on_large", one_of(rng, bases)(rng, palette));
    arrange_on(g, 0, *g.members[0].thing.top, 1, rng, palette);
  }
  return g;
}

template <Thing (*make)(Rng&, const Palette&)>
Group just(Rng& rng, const Palette& palette) {
  Thing t = make(rng, palette);
  std::string name = t.kind();
  return single(name, std::move(t));
}

}  // namespace

Eigen::AlignedBox3f Group::box() const {
  Eigen::AlignedBox3f out;
  for (const Member& m : members) {
    const Eigen::AlignedBox2f flat = footprint(m.thing.box(), m.offset.head<2>(), m.yaw);
    out.extend(V(flat.min().x(), flat.min().y(), m.offset.z() + m.thing.box().min().z()));
    out.extend(V(flat.max().x(), flat.max().y(), m.offset.z() + m.thing.box().max().z()));
  }
  return out;
}

const std::vector<Recipe>& recipes() {
  static const std::vector<Recipe> list = {
      {"cube", 1.0, 99, &just<cube>},
      {"flat_box", 0.7, 99, &just<flat_box>},
      {"tall_box", 0.6, 99, &just<tall_box>},
      {"can", 0.6, 99, &just<can>},
      {"ball", 0.35, 3, &just<ball>},
      {"bowl", 0.4, 2, &just<bowl>},
      {"mug", 0.6, 99, &just<mug>},
      {"plate", 0.1, 1, &just<plate>},
      {"brick", 1.0, 99, &just<brick>},
      {"toy_car", 0.45, 99, &just<toy_car>},
      {"locomotive", 0.35, 99, &just<locomotive>},
      {"book", 0.4, 99, &just<book>},
      {"coaster", 0.35, 99, &just<coaster>},
      {"nested_bowls", 0.3, 1, &nested_bowls},
      {"mug_stack", 0.3, 1, &mug_stack},
      {"plate_with", 0.35, 2, &plate_with},
      {"tray_with", 0.2, 1, &tray_with},
      {"brick_stack", 0.35, 99, &brick_stack},
      {"book_stack", 0.25, 1, &book_stack},
      {"small_on_large", 0.35, 99, &small_on_large},
  };
  return list;
}

Group held_out_single(Rng& rng, const Palette& palette) {
  static const std::vector<Thing (*)(Rng&, const Palette&)> makers = {&bottle, &dumbbell, &toy_duck, &teapot,
                                                                      &l_bracket};
  Thing t = one_of(rng, makers)(rng, palette);
  std::string name = t.kind();
  return single(name, std::move(t));
}

Group heavy(Rng& rng, const Palette& palette) {
  if (chance(rng, 0.5)) return single("cast_iron_pot", cast_iron_pot(rng, palette));
  Group g = single("stone_block", stone_block(rng, palette));
  if (chance(rng, 0.3)) arrange_on(g, 0, *g.members[0].thing.top, 1, rng, palette);
  return g;
}

Group small_single(Rng& rng, const Palette& palette) {
  static const std::vector<Thing (*)(Rng&, const Palette&)> makers = {&brick, &brick, &cube, &can, &ball, &coaster};
  Thing t = one_of(rng, makers)(rng, palette);
  std::string name = t.kind();
  return single(name, std::move(t));
}

}  // namespace affmap::robot::sim::internal
