#include "robot/sim/internal/fixtures.h"

#include <algorithm>
#include <cmath>

#include "robot/sim/internal/draws.h"
#include "robot/sim/internal/palette.h"
#include "robot/sim/internal/visibility.h"

namespace affmap::robot::sim::internal {
namespace {

using V = Eigen::Vector3f;

constexpr float kPi = 3.14159265358979f;
const core::Rgb kIdle{210, 30, 30};  // ScreenSpec's default idle colour

struct Table {
  float front = 0.4f, depth = 0.5f, width = 1.2f;
  core::Rgb colour;
};

Placed floor(Rng& rng) {
  Thing t("floor");
  t.fix();
  const Finish f = draw_floor_finish(rng);
  t.box(V(8, 8, 0.02f), V(3, 0, -0.01f), {f.colour, f.texture});
  return Placed("floor", std::move(t), V::Zero(), 0.0f);
}

Placed table(Rng& rng, Table* out) {
  Table& s = *out;
  s.depth = uniform(rng, 0.46, 0.62);
  s.front = uniform(rng, 0.38, 0.41);
  s.width = uniform(rng, 1.10, 1.40);
  const float thickness = uniform(rng, 0.025, 0.04);
  const Finish top = draw_table_finish(rng);
  s.colour = top.colour;
  Thing t("table");
  t.fix();
  t.box(V(s.depth, s.width, thickness), V(0, 0, kTableTop - 0.5f * thickness), {top.colour, top.texture});
  const int style = integer(rng, 0, 2);
  const auto grey = static_cast<std::uint8_t>(integer(rng, 40, 150));
  const core::Rgb metal{grey, grey, static_cast<std::uint8_t>(grey + 4)};
  const core::Rgb leg = chance(rng, 0.5) ? core::Rgb{static_cast<std::uint8_t>(top.colour.r * 0.6),
                                                     static_cast<std::uint8_t>(top.colour.g * 0.6),
                                                     static_cast<std::uint8_t>(top.colour.b * 0.6)}
                                         : metal;
  const float inset = uniform(rng, 0.03, 0.06), legs = kTableTop - thickness;
  const float lx = 0.5f * s.depth - inset, ly = 0.5f * s.width - inset;
  if (style == 2) {  // trestles: a slab at each end
    for (float sy : {-1.0f, 1.0f}) t.box(V(2 * lx, 0.04f, legs), V(0, sy * ly, 0.5f * legs), {leg});
  } else {
    const float size = uniform(rng, 0.04, 0.06);
    for (float sx : {-1.0f, 1.0f}) {
      for (float sy : {-1.0f, 1.0f}) {
        if (style == 0) t.box(V(size, size, legs), V(sx * lx, sy * ly, 0.5f * legs), {leg});
        else t.cylinder(0.5f * size, legs, V(sx * lx, sy * ly, 0.5f * legs), {leg});
      }
    }
  }
  return Placed("table", std::move(t), V(s.front + 0.5f * s.depth, 0, 0), 0.0f);
}

/// The panel in its own frame (front −x), its caps' centres appended to `caps`.
Thing panel(Rng& rng, int n, std::vector<V>* caps, std::vector<core::Rgb>* colours) {
  Thing t("button_panel");
  t.fix();
  const int rows = n >= 5 ? 2 : (n == 4 && chance(rng, 0.4) ? 2 : 1);
  const int cols = (n + rows - 1) / rows;
  const float pitch = uniform(rng, 0.08, 0.095);
  const float width = static_cast<float>(cols) * pitch + uniform(rng, 0.03, 0.06);
  const float height = rows == 1 ? uniform(rng, 0.20, 0.24) : uniform(rng, 0.22, 0.25);
  static const std::vector<core::Rgb> boards = {{150, 154, 165}, {120, 125, 135}, {180, 180, 175}, {90, 110, 140},
                                                {200, 190, 170}, {70, 72, 78}};
  const core::Rgb board = jitter(rng, one_of(rng, boards), 8);
  const core::Rgb housing = jitter(rng, {238, 238, 234}, 4);
  colours->assign({board, housing});
  t.box(V(0.03f, width, height), V(0, 0, 0.5f * height), {board});
  for (int k = 0; k < n; ++k) {
    const int row = k / cols, col = k % cols;
    const int in_row = row == rows - 1 ? n - row * cols : cols;
    const float y = (static_cast<float>(col) - 0.5f * static_cast<float>(in_row - 1)) * pitch;
    const float z = rows == 1 ? 0.13f : (row == 0 ? 0.17f : 0.09f);
    t.box(V(0.03f, 0.07f, 0.07f), V(-0.03f, y, z), {housing});
    // A cap of a toy colour (never white: it would vanish in its housing).
    std::vector<core::Rgb> choice = toy_colours();
    choice.erase(std::remove_if(choice.begin(), choice.end(), [](core::Rgb c) { return c.r > 200 && c.b > 200; }),
                 choice.end());
    Look cap{jitter(rng, one_of(rng, choice), 10)};
    cap.role = PartRole::cap;
    colours->push_back(cap.colour);
    const V at(-0.051f, y, z);
    switch (integer(rng, 0, 3)) {
      case 0:
      case 1: t.cylinder(uniform(rng, 0.016, 0.022), 0.012f, at, cap, V(0, 90, 0)); break;
      case 2: {
        const float side = uniform(rng, 0.03, 0.04);
        t.box(V(0.012f, side, side), at, cap);
        break;
      }
      default: t.box(chance(rng, 0.5) ? V(0.012f, 0.044f, 0.026f) : V(0.012f, 0.026f, 0.044f), at, cap); break;
    }
    caps->push_back(at);
  }
  return t;
}

Thing screen(Rng& rng) {
  Thing t("screen");
  t.fix();
  const core::Rgb dark = jitter(rng, {34, 34, 37}, 10);
  const float stand = uniform(rng, 0.06, 0.12);
  const float w = uniform(rng, 0.26, 0.36), h = uniform(rng, 0.18, 0.24);
  const float fw = uniform(rng, 0.6, 0.7), fh = uniform(rng, 0.5, 0.6);
  const float centre = 0.01f + stand + 0.5f * h;
  t.box(V(0.08f, 0.12f, 0.01f), V(0, 0, 0.005f), {dark});
  t.box(V(0.02f, 0.04f, stand), V(0, 0, 0.01f + 0.5f * stand), {dark});
  t.box(V(0.03f, w, h), V(0, 0, centre), {dark});
  Look status{kIdle};
  status.role = PartRole::status;
  t.box(V(0.004f, fw * w, fh * h), V(-0.017f, 0, centre), status);
  return t;
}

struct Slot {
  Eigen::Vector2f xy;
  float yaw;
  std::string place;
};

/// A place along the back or a side of the table for `thing`, facing the
/// robot; along the back, as far back as the table lets it stand.
Slot draw_slot(Rng& rng, const Table& table, const Thing& thing) {
  Slot s;
  if (chance(rng, 0.6)) {
    const float y = uniform(rng, -0.45, 0.45);
    s.yaw = std::atan2(y, 0.8f) * 180.0f / kPi * uniform(rng, 0.5, 1.0) + uniform(rng, -5, 5);
    const float reach = footprint(thing.box(), Eigen::Vector2f::Zero(), s.yaw).max().x();
    s.xy = {std::min(0.80f + uniform(rng, 0.0, 0.02), table.front + table.depth - 0.015f - reach), y};
    s.place = y > 0.12f ? "back left" : (y < -0.12f ? "back right" : "back centre");
  } else {
    const float side = chance(rng, 0.5) ? 1.0f : -1.0f;
    s.xy = {uniform(rng, 0.64, 0.78), side * uniform(rng, 0.30, 0.48)};
    s.place = side > 0 ? "left side" : "right side";
    s.yaw = std::atan2(s.xy.y(), s.xy.x()) * 180.0f / kPi + uniform(rng, -8, 8);
  }
  return s;
}

Eigen::AlignedBox2f grown(Eigen::AlignedBox2f box, float margin) {
  box.min().array() -= margin;
  box.max().array() += margin;
  return box;
}

/// A slot for `thing` on the table top (1 cm in) and clear of `taken` by
/// 4 cm; after 50 draws, `fallback` (the kitchen's places).
Slot place_on_table(Rng& rng, const Table& table, const Thing& thing, const std::vector<Eigen::AlignedBox2f>& taken,
                    const Slot& fallback) {
  const Eigen::AlignedBox2f top(Eigen::Vector2f(table.front + 0.01f, -0.5f * table.width + 0.01f),
                                Eigen::Vector2f(table.front + table.depth - 0.01f, 0.5f * table.width - 0.01f));
  for (int attempt = 0; attempt < 50; ++attempt) {
    const Slot s = draw_slot(rng, table, thing);
    const Eigen::AlignedBox2f box = footprint(thing.box(), s.xy, s.yaw);
    const Eigen::AlignedBox3f seen(Eigen::Vector3f(box.min().x(), box.min().y(), kTableTop),
                                   Eigen::Vector3f(box.max().x(), box.max().y(), kTableTop + thing.box().max().z()));
    // Not before the arms' region's back half (x 0.57 m) and wholly in view.
    bool free = top.contains(box) && box.min().x() > 0.57f && in_view(seen, 12);
    for (const auto& other : taken) free = free && !grown(box, 0.04f).intersects(other);
    if (free) return s;
  }
  return fallback;
}

/// The strip a press travels before a cap, and the line of sight of tall objects.
void cap_strips(const Placed& panel, const std::vector<V>& caps, Fixtures* out) {
  const Eigen::Isometry3f pose = panel.pose();
  for (const V& cap : caps) {
    const V at = pose * cap;
    const V front = pose.linear() * V(-1, 0, 0);
    for (float depth : {0.10f, 0.25f}) {
      Eigen::AlignedBox2f strip(at.head<2>());
      strip.extend((at + depth * front).head<2>());
      (depth < 0.2f ? out->keep_out : out->keep_out_tall).push_back(grown(strip, 0.03f));
    }
  }
}

}  // namespace

Fixtures draw_fixtures(Rng& rng, bool with_panel) {
  Fixtures out;
  out.objects.push_back(floor(rng));
  Table table_shape;
  out.objects.push_back(table(rng, &table_shape));
  out.table_colour = table_shape.colour;
  const float half = std::min(0.55f, 0.5f * table_shape.width - 0.04f);
  out.region = Eigen::AlignedBox2f(Eigen::Vector2f(std::max(0.43f, table_shape.front + 0.03f), -half),
                                   Eigen::Vector2f(0.71f, half));
  if (!with_panel) return out;
  out.caps = integer(rng, 2, 6);
  std::vector<V> caps;
  Thing board = panel(rng, out.caps, &caps, &out.panel_colours);
  Thing display = screen(rng);
  const Slot panel_slot =
      place_on_table(rng, table_shape, board, {}, Slot{{0.80f, -0.27f}, 0.0f, "back right"});
  const Eigen::AlignedBox2f panel_box = footprint(board.box(), panel_slot.xy, panel_slot.yaw);
  const float away = panel_slot.xy.y() > 0.0f ? -1.0f : 1.0f;
  const Slot screen_slot = place_on_table(rng, table_shape, display, {panel_box},
                                          Slot{{0.81f, away * 0.3f}, 0.0f, away > 0 ? "back left" : "back right"});
  out.panel_place = panel_slot.place;
  out.screen_place = screen_slot.place;
  out.objects.emplace_back("button_panel", std::move(board), V(panel_slot.xy.x(), panel_slot.xy.y(), kTableTop),
                           panel_slot.yaw);
  cap_strips(out.objects.back(), caps, &out);
  out.objects.emplace_back("screen", std::move(display), V(screen_slot.xy.x(), screen_slot.xy.y(), kTableTop),
                           screen_slot.yaw);
  for (std::size_t i = 2; i < out.objects.size(); ++i) {
    const Eigen::AlignedBox3f box = out.objects[i].world_box();
    const Eigen::AlignedBox2f flat(box.min().head<2>(), box.max().head<2>());
    out.keep_out.push_back(grown(flat, 0.03f));
    // The screen's status rectangle is seen over what stands before it.
    if (out.objects[i].name == "screen") {
      const V front = out.objects[i].pose().linear() * V(-1, 0, 0);
      Eigen::AlignedBox2f sight = flat;
      sight.extend((box.center() + 0.25f * front).head<2>());
      out.keep_out_tall.push_back(grown(sight, 0.03f));
    }
  }
  return out;
}

}  // namespace affmap::robot::sim::internal
