#pragma once
/// @file
/// The experiment presets a server offers (every configs/experiments/*.json,
/// each with its defaults explicit): what GET /api/presets lists and what
/// POST /api/runs names. Read once when the server starts; immutable after.
/// Not for use outside server/live.

#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace affmap::server::live {

class Presets {
 public:
  /// No presets (an empty folder name reads none).
  Presets() = default;
  /// Every *.json of `folder`, named by its file name without the extension,
  /// in the order of the file names.
  /// @throw affmap::Error naming the folder when it cannot be read, or the
  /// file that is not a valid experiment config
  explicit Presets(const std::string& folder);

  /// {"presets": [{"name", "affordance", "requires", "config"}, ...]}
  const nlohmann::json& listing() const { return listing_; }
  /// The config of preset `name`, defaults explicit.
  /// @throw CommandError 400 on field "preset", naming the presets there are
  const nlohmann::json& config(const std::string& name) const;
  /// Every preset's config, by name.
  const std::map<std::string, nlohmann::json>& configs() const { return configs_; }

 private:
  nlohmann::json listing_ = {{"presets", nlohmann::json::array()}};
  std::map<std::string, nlohmann::json> configs_;
};

}  // namespace affmap::server::live
