#pragma once
/// @file
/// Settings of a Store (the "store" object of the server's JSON config).

#include <cstddef>
#include <cstdint>

#include <nlohmann/json_fwd.hpp>

namespace affmap::db {

struct StoreOptions {
  /// How long a connection waits for another one's write lock before it
  /// fails with a `locked` error, milliseconds. A commit takes a few ms;
  /// several runs of one server share the lock. Range [0, 600000].
  int busy_timeout_ms = 5000;
  /// A full classifier snapshot every this many iterations (and at the
  /// first one, and after each relabel); between snapshots the state is
  /// rebuilt exactly from the last one plus the samples since. Smaller: a
  /// bigger file and slower commits; larger: a slower resume. Range [1, 100000].
  int snapshot_every = 10;
  /// JSON and point blobs longer than this many bytes are zlib-compressed.
  /// Range [0, 1e9].
  std::int64_t compress_above = 4096;
  /// Keep the observed cloud of iterations 1, 1 + n, 1 + 2n, ... for n =
  /// scene_every (0: never). A Kinect v2 frame (~180k valid points) at
  /// stride 16 is ~11k points, 170 kB before compression: every 5th
  /// iteration of a 400-iteration run adds ~14 MB at most.
  /// Range [0, 100000].
  int scene_every = 5;
  /// In a kept scene, keep every this-many-th valid point. Range [1, 1000000].
  int scene_point_stride = 16;
  /// Cap of the file's size in pages of 4096 bytes (0: no cap); a write
  /// past it fails as on a full disk. Range [0, 2^31).
  std::int64_t max_page_count = 0;
  /// At open, mark `interrupted` the runs left running or paused by a
  /// process that is gone (a reader never marks anything).
  bool mark_interrupted = true;

  /// @throw affmap::Error naming the field and its value when out of range
  void validate() const;
};

nlohmann::json to_json(const StoreOptions& options);
/// Reads the keys present over the defaults, then validates.
/// @throw affmap::Error on an unknown key, a wrong type or an out-of-range
///        value, naming the key
StoreOptions store_options_from_json(const nlohmann::json& json);

}  // namespace affmap::db
