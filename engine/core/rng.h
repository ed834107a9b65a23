#pragma once
/// @file
/// The seeded random generator every random choice goes through (the
/// classifier's, the exploration's), with portable draws and a textual state
/// for exact save/restore.

#include <cstdint>
#include <random>
#include <string>

namespace affmap::core {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform integer in [0, bound), by rejection (no modulo bias), identical
  /// on every standard library (std::uniform_int_distribution is not).
  /// @param bound > 0
  std::uint64_t uniform_index(std::uint64_t bound);

  /// Uniform double in [0, 1) with 53 random bits, identical everywhere.
  double uniform_real();

  /// The engine's full state as text (std::mt19937_64's stream format).
  std::string state() const;

  /// @throw affmap::Error when the text is not a state of this engine
  void set_state(const std::string& state);

  bool operator==(const Rng& other) const { return engine_ == other.engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace affmap::core
