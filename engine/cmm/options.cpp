#include "engine/cmm/options.h"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

std::string show(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

void Options::validate() const {
  if (!(alpha > 0.0 && alpha < 1.0)) {
    throw Error("cmm option alpha must be in (0, 1), got " + show(alpha));
  }
  if (k_max < 1 || k_max > 64) {
    throw Error("cmm option k_max must be in [1, 64], got " + std::to_string(k_max));
  }
  if (!(initial_variance > 0.0 && initial_variance <= 1e6) || !std::isfinite(initial_variance)) {
    throw Error("cmm option initial_variance must be in (0, 1e6], got " + show(initial_variance));
  }
}

nlohmann::json to_json(const Options& options) {
  return {{"alpha", options.alpha},
          {"k_max", options.k_max},
          {"initial_variance", options.initial_variance},
          {"seed", options.seed}};
}

Options options_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("cmm options must be a JSON object");
  Options options;
  for (const auto& [key, value] : json.items()) {
    if (key == "alpha" || key == "initial_variance") {
      if (!value.is_number()) throw Error("cmm option " + key + " must be a number");
      (key == "alpha" ? options.alpha : options.initial_variance) = value.get<double>();
    } else if (key == "k_max") {
      if (!value.is_number_integer()) throw Error("cmm option k_max must be an integer");
      const auto k = value.get<long long>();
      if (k < 1 || k > 64) {
        throw Error("cmm option k_max must be in [1, 64], got " + std::to_string(k));
      }
      options.k_max = static_cast<int>(k);
    } else if (key == "seed") {
      if (!value.is_number_unsigned()) {
        throw Error("cmm option seed must be a non-negative integer");
      }
      options.seed = value.get<std::uint64_t>();
    } else {
      throw Error("unknown cmm option \"" + key +
                  "\" (expected alpha, k_max, initial_variance, seed)");
    }
  }
  options.validate();
  return options;
}

}  // namespace affmap::engine::cmm
