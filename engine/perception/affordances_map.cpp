#include "engine/perception/affordances_map.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::engine::perception {
namespace {

std::uint8_t to_byte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::min(255.0f, std::max(0.0f, v))));
}

void check_layers(const std::vector<AffordanceLayer>& layers) {
  if (layers.empty()) throw Error("an affordances map needs at least one relevance map");
  for (const AffordanceLayer& l : layers) {
    if (l.weights.size() != layers.front().weights.size()) {
      throw Error("relevance map \"" + l.name + "\" has " + std::to_string(l.weights.size()) +
                  " supervoxels, \"" + layers.front().name + "\" has " +
                  std::to_string(layers.front().weights.size()));
    }
    for (Eigen::Index i = 0; i < l.weights.size(); ++i) {
      if (!(l.weights[i] >= 0.0f && l.weights[i] <= 1.0f)) {
        std::ostringstream out;
        out << "relevance map \"" << l.name << "\" has weight " << l.weights[i]
            << " at supervoxel " << i << "; weights must be in [0, 1]";
        throw Error(out.str());
      }
    }
  }
}

}  // namespace

void AffordancesMapOptions::validate() const {
  if (!(threshold >= 0.0f && threshold <= 1.0f)) {
    std::ostringstream out;
    out << "affordances map option threshold must be in [0, 1], got " << threshold;
    throw Error(out.str());
  }
}

nlohmann::json to_json(const AffordancesMapOptions& o) {
  return {{"threshold", core::as_written(o.threshold)}, {"none", to_string(o.none)}};
}

AffordancesMapOptions affordances_map_options_from_json(const nlohmann::json& json) {
  AffordancesMapOptions o;
  core::read_options(json, "affordances map",
                     {{"threshold", &o.threshold},
                      {"none", core::OptionField::Named{[&o](const std::string& text) { o.none = parse_colour(text); }}}});
  o.validate();
  return o;
}

AffordancesMap merge(const std::vector<AffordanceLayer>& layers, const AffordancesMapOptions& options) {
  options.validate();
  check_layers(layers);
  const Eigen::Index n = layers.front().weights.size();
  AffordancesMap map;
  map.weights.resize(static_cast<Eigen::Index>(layers.size()), n);
  for (std::size_t k = 0; k < layers.size(); ++k) {
    map.names.push_back(layers[k].name);
    const Eigen::VectorXf& w = layers[k].weights;
    map.weights.row(static_cast<Eigen::Index>(k)) =
        (w.array() < options.threshold).select(0.0f, w).transpose();
  }
  map.colours.assign(static_cast<std::size_t>(n), options.none);
  for (Eigen::Index i = 0; i < n; ++i) {
    float total = 0, r = 0, g = 0, b = 0;
    for (std::size_t k = 0; k < layers.size(); ++k) {
      const float w = map.weights(static_cast<Eigen::Index>(k), i);
      total += w;
      r += w * layers[k].colour.r;
      g += w * layers[k].colour.g;
      b += w * layers[k].colour.b;
    }
    if (total > 0.0f) {
      map.colours[static_cast<std::size_t>(i)] = {to_byte(r / total), to_byte(g / total), to_byte(b / total)};
    }
  }
  return map;
}

core::Rgb parse_colour(const std::string& text) {
  bool ok = text.size() == 7 && text[0] == '#';
  for (std::size_t i = 1; ok && i < 7; ++i) ok = std::isxdigit(static_cast<unsigned char>(text[i])) != 0;
  if (!ok) throw Error("colour \"" + text + "\" must be \"#rrggbb\" (6 hex digits)");
  const auto v = static_cast<unsigned>(std::stoul(text.substr(1), nullptr, 16));
  return {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>((v >> 8) & 0xff),
          static_cast<std::uint8_t>(v & 0xff)};
}

std::string to_string(core::Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

}  // namespace affmap::engine::perception
