#include <nlohmann/json.hpp>

#include "engine/core/options_json.h"
#include "engine/perception/change_detector.h"

namespace affmap::engine::perception {

nlohmann::json to_json(const ChangeOptions& o) {
  using core::as_written;
  return {{"resolution", as_written(o.resolution)},
          {"distance", as_written(o.distance)},
          {"outlier_radius", as_written(o.outlier_radius)},
          {"min_neighbours", o.min_neighbours},
          {"colour_distance", as_written(o.colour_distance)},
          {"min_fraction", as_written(o.min_fraction)},
          {"new_surface_distance", as_written(o.new_surface_distance)},
          {"surface_colour_distance", as_written(o.surface_colour_distance)},
          {"surface_radius", as_written(o.surface_radius)},
          {"segment_colour_distance", as_written(o.segment_colour_distance)}};
}

ChangeOptions change_options_from_json(const nlohmann::json& json) {
  ChangeOptions o;
  core::read_options(json, "change detector",
                     {{"resolution", &o.resolution},
                      {"distance", &o.distance},
                      {"outlier_radius", &o.outlier_radius},
                      {"min_neighbours", core::OptionField::Integer{&o.min_neighbours, 0, 100}},
                      {"colour_distance", &o.colour_distance},
                      {"min_fraction", &o.min_fraction},
                      {"new_surface_distance", &o.new_surface_distance},
                      {"surface_colour_distance", &o.surface_colour_distance},
                      {"surface_radius", &o.surface_radius},
                      {"segment_colour_distance", &o.segment_colour_distance}});
  o.validate();
  return o;
}

}  // namespace affmap::engine::perception
