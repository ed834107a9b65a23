#pragma once
/// @file
/// Sorting (key, index) pairs by key: LSD radix sort, 11 bits a pass, stable.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace affmap::engine::perception::internal {

using KeyedIndex = std::pair<std::uint64_t, std::uint32_t>;

/// Sorts items by .first, of which only the low key_bits bits may be set;
/// equal keys keep their order. scratch is working storage.
inline void radix_sort(std::vector<KeyedIndex>& items, int key_bits, std::vector<KeyedIndex>& scratch) {
  constexpr int kDigit = 11;
  constexpr std::uint64_t kMask = (1u << kDigit) - 1;
  scratch.resize(items.size());
  for (int shift = 0; shift < key_bits; shift += kDigit) {
    std::array<std::uint32_t, (1u << kDigit) + 1> start{};
    for (const KeyedIndex& item : items) ++start[((item.first >> shift) & kMask) + 1];
    for (std::size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (const KeyedIndex& item : items) scratch[start[(item.first >> shift) & kMask]++] = item;
    items.swap(scratch);
  }
}

/// Bits of x, y, z interleaved from the most significant down, x first in
/// each triple: ascending codes are an octree's depth-first leaf order.
/// Coordinates below 2^21.
inline std::uint64_t morton(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  auto spread = [](std::uint64_t v) {
    v &= 0x1FFFFF;
    v = (v | v << 32) & 0x1F00000000FFFFull;
    v = (v | v << 16) & 0x1F0000FF0000FFull;
    v = (v | v << 8) & 0x100F00F00F00F00Full;
    v = (v | v << 4) & 0x10C30C30C30C30C3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
  };
  return spread(x) << 2 | spread(y) << 1 | spread(z);
}

}  // namespace affmap::engine::perception::internal
