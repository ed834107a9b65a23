#include "engine/core/rng.h"

#include <limits>
#include <sstream>

#include "engine/core/error.h"

namespace affmap::core {

std::uint64_t Rng::uniform_index(std::uint64_t bound) {
  AFFMAP_CHECK(bound > 0);
  constexpr auto kMax = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit = kMax - (kMax % bound + 1) % bound;  // largest multiple of bound, minus 1
  std::uint64_t value = engine_();
  while (value > limit) value = engine_();
  return value % bound;
}

double Rng::uniform_real() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

std::string Rng::state() const {
  std::ostringstream out;
  out << engine_;
  return out.str();
}

void Rng::set_state(const std::string& state) {
  std::istringstream in(state);
  std::mt19937_64 restored;
  in >> restored;
  if (in.fail()) throw Error("random generator state is not a valid mt19937_64 state");
  in >> std::ws;
  if (!in.eof()) throw Error("random generator state has trailing data");
  engine_ = restored;
}

}  // namespace affmap::core
