#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/change_detector.h"

namespace affmap::engine::perception {

nlohmann::json to_json(const ChangeOptions& o) {
  return {{"resolution", o.resolution},         {"distance", o.distance},
          {"outlier_radius", o.outlier_radius}, {"min_neighbours", o.min_neighbours},
          {"colour_distance", o.colour_distance}, {"min_fraction", o.min_fraction},
          {"new_surface_distance", o.new_surface_distance},
          {"surface_colour_distance", o.surface_colour_distance},
          {"surface_radius", o.surface_radius},
          {"segment_colour_distance", o.segment_colour_distance}};
}

ChangeOptions change_options_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("change detector options must be a JSON object");
  ChangeOptions o;
  for (const auto& [key, value] : json.items()) {
    float* target = key == "resolution"       ? &o.resolution
                    : key == "distance"       ? &o.distance
                    : key == "outlier_radius" ? &o.outlier_radius
                    : key == "min_fraction"   ? &o.min_fraction
                    : key == "new_surface_distance" ? &o.new_surface_distance
                    : key == "colour_distance" ? &o.colour_distance
                    : key == "surface_colour_distance" ? &o.surface_colour_distance
                    : key == "segment_colour_distance" ? &o.segment_colour_distance
                    : key == "surface_radius" ? &o.surface_radius
                                              : nullptr;
    if (target) {
      if (!value.is_number()) throw Error("change detector option " + key + " must be a number");
      *target = value.get<float>();
    } else if (key == "min_neighbours") {
      if (!value.is_number_integer()) throw Error("change detector option min_neighbours must be an integer");
      o.min_neighbours = static_cast<int>(std::max<long long>(-1, std::min<long long>(value.get<long long>(), 1000)));
    } else {
      throw Error("unknown change detector option \"" + key +
                  "\" (expected resolution, distance, outlier_radius, min_neighbours, colour_distance, min_fraction, "
                  "new_surface_distance, surface_colour_distance, surface_radius, segment_colour_distance)");
    }
  }
  o.validate();
  return o;
}

}  // namespace affmap::engine::perception
