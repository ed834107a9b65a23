#include "server/live/presets.h"

#include <algorithm>
#include <filesystem>
#include <vector>

#include "engine/core/error.h"
#include "engine/explore/experiment_config.h"
#include "server/live/command_error.h"

namespace affmap::server::live {

Presets::Presets(const std::string& folder) {
  std::vector<std::filesystem::path> files;
  if (!folder.empty()) {
    std::error_code ec;
    for (const auto& f : std::filesystem::directory_iterator(folder, ec)) {
      if (f.path().extension() == ".json") files.push_back(f.path());
    }
    if (ec) throw Error("cannot read the presets folder " + folder + ": " + ec.message());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    const engine::explore::ExperimentConfig config = engine::explore::load_experiment(file.string());
    const std::string name = file.stem().string();
    nlohmann::json json = engine::explore::to_json(config);
    configs_[name] = json;
    listing_["presets"].push_back({{"name", name},
                                   {"affordance", config.affordance.name},
                                   {"requires", config.affordance.requires_},
                                   {"config", std::move(json)}});
  }
}

const nlohmann::json& Presets::config(const std::string& name) const {
  auto it = configs_.find(name);
  if (it != configs_.end()) return it->second;
  std::string names;
  for (const auto& [n, c] : configs_) names += (names.empty() ? "" : ", ") + n;
  throw invalid_field("preset", "no preset \"" + name + "\" (there are: " + names + ")");
}

}  // namespace affmap::server::live
