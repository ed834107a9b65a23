#include "robot/sim/internal/palette.h"

#include "robot/sim/internal/draws.h"

namespace affmap::robot::sim::internal {

const std::vector<core::Rgb>& object_colours() {
  static const std::vector<core::Rgb> colours = {
      {200, 30, 30},   {140, 20, 25},   {235, 120, 20},  {240, 170, 30},  {245, 210, 20},  {150, 200, 40},
      {30, 150, 60},   {20, 90, 45},    {20, 140, 140},  {40, 180, 210},  {110, 170, 230}, {30, 70, 190},
      {25, 35, 100},   {110, 50, 160},  {160, 90, 200},  {200, 40, 140},  {240, 150, 180}, {120, 75, 40},
      {200, 165, 115}, {225, 210, 180}, {240, 232, 210}, {240, 240, 236}, {190, 190, 190}, {128, 128, 128},
      {64, 64, 66},    {34, 34, 36},    {120, 120, 40},  {110, 30, 45},   {240, 130, 110}, {160, 220, 180},
      {190, 170, 230}, {200, 160, 50},  {180, 185, 190}, {190, 180, 120}, {240, 100, 80},  {60, 200, 180}};
  return colours;
}

const std::vector<core::Rgb>& wood_colours() {
  static const std::vector<core::Rgb> colours = {{222, 196, 150}, {205, 170, 120}, {186, 160, 122},
                                                 {182, 140, 92},  {150, 100, 62},  {115, 82, 58}};
  return colours;
}

const std::vector<core::Rgb>& toy_colours() {
  static const std::vector<core::Rgb> colours = {{200, 20, 20}, {240, 120, 20}, {250, 200, 0},  {20, 150, 60},
                                                 {30, 60, 200}, {120, 50, 160}, {240, 240, 236}, {40, 40, 42},
                                                 {90, 180, 230}, {240, 130, 170}, {150, 200, 40}};
  return colours;
}

Finish draw_table_finish(Rng& rng) {
  switch (integer(rng, 0, 3)) {
    case 0: return {jitter(rng, one_of(rng, wood_colours()), 8), Texture::wood};
    case 1: {  // painted
      static const std::vector<core::Rgb> paints = {{232, 232, 228}, {190, 192, 195}, {80, 82, 86},
                                                    {70, 100, 150},  {90, 130, 95},   {160, 70, 55},
                                                    {225, 215, 185}, {120, 140, 160}};
      return {jitter(rng, one_of(rng, paints), 8), chance(rng, 0.3) ? Texture::speckle : Texture::none};
    }
    case 2: {  // laminate
      static const std::vector<core::Rgb> laminates = {{210, 205, 195}, {170, 160, 150}, {140, 150, 150},
                                                       {200, 190, 160}};
      return {jitter(rng, one_of(rng, laminates), 8), Texture::speckle};
    }
    default: {  // stone-like
      static const std::vector<core::Rgb> stones = {{150, 150, 150}, {110, 105, 100}, {200, 195, 185}};
      return {jitter(rng, one_of(rng, stones), 8), Texture::speckle};
    }
  }
}

Finish draw_floor_finish(Rng& rng) {
  static const std::vector<Finish> floors = {
      {{118, 112, 104}, Texture::speckle}, {{170, 160, 140}, Texture::speckle}, {{80, 95, 120}, Texture::speckle},
      {{140, 105, 70}, Texture::wood},     {{70, 70, 72}, Texture::speckle},    {{200, 200, 195}, Texture::none},
      {{100, 120, 90}, Texture::speckle},  {{160, 120, 90}, Texture::wood}};
  const Finish& f = one_of(rng, floors);
  return {jitter(rng, f.colour, 10), f.texture};
}

core::Rgb Palette::draw(Rng& rng, const std::vector<core::Rgb>& colours) const {
  const double u = rng.uniform(0.0, 1.0);
  if (u < 0.15) return jitter(rng, table_, 14);
  if (u < 0.25 && !panel_.empty()) return jitter(rng, one_of(rng, panel_), 12);
  return jitter(rng, one_of(rng, colours), 12);
}

}  // namespace affmap::robot::sim::internal
