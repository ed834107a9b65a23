// Model state to and from JSON: an exact round trip.

#include <cmath>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "engine/cmm/model.h"
#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

constexpr const char* kFormat = "affmap.cmm.model";
constexpr int kVersion = 1;

[[noreturn]] void fail(const std::string& what) { throw Error("cmm model state: " + what); }

const nlohmann::json& field(const nlohmann::json& object, const char* key, const std::string& at) {
  const auto it = object.find(key);
  if (it == object.end()) fail(at + "missing field \"" + key + "\"");
  return *it;
}

std::size_t as_index(const nlohmann::json& value, const std::string& at) {
  if (!value.is_number_integer() || value.get<long long>() < 0) {
    fail(at + " must be a non-negative integer");
  }
  return value.get<std::size_t>();
}

core::Label as_label(const nlohmann::json& value, const std::string& at) {
  if (!value.is_number_integer()) fail(at + " must be 0 or 1");
  const auto v = value.get<long long>();
  if (v != 0 && v != 1) fail(at + " must be 0 or 1, got " + std::to_string(v));
  return core::label_from_int(v);
}

core::Feature as_feature(const nlohmann::json& value, std::size_t dimension,
                         const std::string& at) {
  if (!value.is_array() || value.size() != dimension) {
    fail(at + " must be an array of " + std::to_string(dimension) + " numbers");
  }
  core::Feature feature(static_cast<Eigen::Index>(dimension));
  for (std::size_t i = 0; i < dimension; ++i) {
    if (!value[i].is_number()) fail(at + "[" + std::to_string(i) + "] is not a number");
    const double v = value[i].get<double>();
    const auto f = static_cast<float>(v);
    if (!std::isfinite(f) || static_cast<double>(f) != v) {
      fail(at + "[" + std::to_string(i) + "] is not a finite float32 value");
    }
    feature[static_cast<Eigen::Index>(i)] = f;
  }
  return feature;
}

}  // namespace

nlohmann::json Model::to_json() const {
  nlohmann::json features = nlohmann::json::array();
  nlohmann::json labels = nlohmann::json::array();
  for (std::size_t i = 0; i < features_.size(); ++i) {
    // float32 widened to double: exact, and printed back exactly.
    nlohmann::json values = nlohmann::json::array();
    for (Eigen::Index d = 0; d < features_[i].size(); ++d) {
      values.push_back(static_cast<double>(features_[i][d]));
    }
    features.push_back(std::move(values));
    labels.push_back(core::to_int(labels_[i]));
  }
  nlohmann::json components = nlohmann::json::array();
  for (const Component& c : components_) {
    components.push_back({{"label", core::to_int(c.label)}, {"members", c.members}});
  }
  return {{"format", kFormat},
          {"version", kVersion},
          {"dimension", dimension_},
          {"options", cmm::to_json(options_)},
          {"labels", std::move(labels)},
          {"features", std::move(features)},
          {"components", std::move(components)},
          {"rng", rng_.state()},
          {"statistics", {{"splits", statistics_.splits}, {"merges", statistics_.merges}}}};
}

Model Model::from_json(const nlohmann::json& json) {
  if (!json.is_object()) fail("must be a JSON object");
  const auto& format = field(json, "format", "");
  if (format != kFormat) fail("format must be \"" + std::string(kFormat) + "\"");
  const auto& version = field(json, "version", "");
  if (!version.is_number_integer()) fail("version must be an integer");
  if (version.get<long long>() > kVersion) {
    fail("version " + std::to_string(version.get<long long>()) +
         " is newer than this program reads (" + std::to_string(kVersion) + "): upgrade affmap");
  }
  if (version.get<long long>() < 1) fail("version must be at least 1");

  const std::size_t dimension = as_index(field(json, "dimension", ""), "dimension");
  Options options;
  try {
    options = options_from_json(field(json, "options", ""));
  } catch (const Error& e) {
    fail(std::string("options: ") + e.what());
  }
  if (dimension == 0) fail("dimension must be at least 1");
  Model model(dimension, options);

  const auto& labels = field(json, "labels", "");
  const auto& features = field(json, "features", "");
  if (!labels.is_array() || !features.is_array() || labels.size() != features.size()) {
    fail("labels and features must be arrays of the same length");
  }
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::string at = "features[" + std::to_string(i) + "]";
    model.features_.push_back(as_feature(features[i], dimension, at));
    model.labels_.push_back(as_label(labels[i], "labels[" + std::to_string(i) + "]"));
  }

  // The moments of the samples in order, and Ψ_c from them, as training left them.
  if (model.keeps_moments()) {
    for (std::size_t i = 0; i < model.features_.size(); ++i) {
      model.moments_.add(model.features_[i], model.labels_[i]);
    }
    // Both classes' Ψ_c are computed: neither has one yet.
    if (!model.features_.empty()) model.update_priors(model.labels_.back());
  }

  const auto& components = field(json, "components", "");
  if (!components.is_array()) fail("components must be an array");
  std::vector<int> owner(model.features_.size(), -1);
  std::size_t per_class[2] = {0, 0};
  for (std::size_t k = 0; k < components.size(); ++k) {
    const std::string at = "components[" + std::to_string(k) + "]";
    if (!components[k].is_object()) fail(at + " must be an object");
    const core::Label label = as_label(field(components[k], "label", at + ": "), at + ".label");
    const auto& members_json = field(components[k], "members", at + ": ");
    if (!members_json.is_array() || members_json.empty()) {
      fail(at + ".members must be a non-empty array");
    }
    std::vector<std::size_t> members;
    for (std::size_t m = 0; m < members_json.size(); ++m) {
      const std::string mat = at + ".members[" + std::to_string(m) + "]";
      const std::size_t index = as_index(members_json[m], mat);
      if (index >= model.features_.size()) {
        fail(mat + " = " + std::to_string(index) + " is out of range (" +
             std::to_string(model.features_.size()) + " samples)");
      }
      if (owner[index] != -1) {
        fail(mat + ": sample " + std::to_string(index) + " is already in components[" +
             std::to_string(owner[index]) + "]");
      }
      if (model.labels_[index] != label) {
        fail(mat + ": sample " + std::to_string(index) + " has the other label");
      }
      owner[index] = static_cast<int>(k);
      members.push_back(index);
    }
    if (++per_class[core::to_int(label)] > static_cast<std::size_t>(options.k_max)) {
      fail("more than k_max = " + std::to_string(options.k_max) + " components of class " +
           std::string(core::to_string(label)));
    }
    model.components_.push_back(
        make_component(label, std::move(members), model.features_, model.rule(label)));
  }
  for (std::size_t i = 0; i < owner.size(); ++i) {
    if (owner[i] == -1) fail("sample " + std::to_string(i) + " belongs to no component");
  }

  const auto& rng = field(json, "rng", "");
  if (!rng.is_string()) fail("rng must be a string");
  try {
    model.rng_.set_state(rng.get<std::string>());
  } catch (const Error& e) {
    fail(std::string("rng: ") + e.what());
  }
  const auto& statistics = field(json, "statistics", "");
  if (!statistics.is_object()) fail("statistics must be an object");
  model.statistics_.splits = as_index(field(statistics, "splits", "statistics: "), "statistics.splits");
  model.statistics_.merges = as_index(field(statistics, "merges", "statistics: "), "statistics.merges");
  return model;
}

std::string Model::to_json_string() const { return to_json().dump(); }

Model Model::from_json_string(const std::string& text) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    fail(std::string("not valid JSON: ") + e.what());
  }
  return from_json(json);
}

}  // namespace affmap::engine::cmm
