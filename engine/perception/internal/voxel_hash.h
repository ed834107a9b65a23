#pragma once
/// @file
/// An open-addressing hash map from packed integer voxel coordinates to dense
/// indices: two flat arrays (keys, values), linear probing, power-of-two
/// capacity kept at most half full. A 640×480 frame's ~25,000 voxels fit in
/// 64 Ki slots (768 KiB), against PCL's octree of pointer-linked nodes.

#include <cstdint>
#include <vector>

namespace affmap::engine::perception::internal {

class VoxelHash {
 public:
  /// Keys are < 2^63; this one marks an empty slot.
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};

  /// Empties the map, keeping at least `expected` / 0.5 slots (storage reused).
  void reset(std::size_t expected) {
    std::size_t capacity = 1024;
    while (capacity < 2 * expected) capacity *= 2;
    keys_.assign(capacity, kEmpty);
    values_.resize(capacity);
    mask_ = capacity - 1;
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c /= 2) --shift_;
    size_ = 0;
  }

  /// The value of `key`; inserts `value` for it when absent (then `inserted`).
  std::uint32_t find_or_insert(std::uint64_t key, std::uint32_t value, bool& inserted) {
    std::size_t slot = slot_of(key);
    while (keys_[slot] != kEmpty) {
      if (keys_[slot] == key) {
        inserted = false;
        return values_[slot];
      }
      slot = (slot + 1) & mask_;
    }
    inserted = true;
    keys_[slot] = key;
    values_[slot] = value;
    if (2 * ++size_ > keys_.size()) grow();
    return value;
  }

  /// The value of `key`, or −1 when absent.
  std::int64_t find(std::uint64_t key) const {
    for (std::size_t slot = slot_of(key); keys_[slot] != kEmpty; slot = (slot + 1) & mask_) {
      if (keys_[slot] == key) return values_[slot];
    }
    return -1;
  }

  std::size_t size() const { return size_; }

 private:
  std::size_t slot_of(std::uint64_t key) const {
    // Fibonacci hashing: the high bits of key × 2^64/φ.
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }

  void grow() {
    std::vector<std::uint64_t> keys;
    std::vector<std::uint32_t> values;
    keys.swap(keys_);
    values.swap(values_);
    const std::size_t size = size_;
    reset(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == kEmpty) continue;
      std::size_t slot = slot_of(keys[i]);
      while (keys_[slot] != kEmpty) slot = (slot + 1) & mask_;
      keys_[slot] = keys[i];
      values_[slot] = values[i];
    }
    size_ = size;
  }

  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> values_;
  std::size_t mask_ = 0;
  int shift_ = 64;
  std::size_t size_ = 0;
};

}  // namespace affmap::engine::perception::internal
