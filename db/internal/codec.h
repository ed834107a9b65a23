#pragma once
/// @file
/// Byte layouts of the store's blobs: float32 features, optionally
/// zlib-compressed text (the format sqlite3's sqlar_uncompress() reads) and
/// downsampled clouds.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/cloud.h"
#include "engine/core/feature.h"

namespace affmap::db::internal {

using Bytes = std::vector<std::uint8_t>;

/// dimension float32 values, little-endian, bit for bit (NaN payloads too).
Bytes encode_feature(const core::Feature& feature);
/// @throw StoreError (corrupt) when the length is not a multiple of 4
core::Feature decode_feature(const Bytes& bytes, const std::string& what);

/// The bytes as stored: zlib-compressed when longer than `compress_above`
/// and compression saves space, else the bytes themselves. The
/// uncompressed length is stored beside (the blob is compressed exactly when
/// its length differs from it).
Bytes pack(const std::string& bytes, std::size_t compress_above);
/// Inverse of pack().
/// @throw StoreError (corrupt) naming `what` when the blob does not inflate
///        to exactly `size` bytes
std::string unpack(const Bytes& blob, std::size_t size, const std::string& what);

/// Every `stride`-th valid point of the cloud, 15 bytes each: x, y, z
/// float32 little-endian, then r, g, b.
std::string encode_points(const core::Cloud& cloud, std::size_t stride);
/// @throw StoreError (corrupt) when the length is not a multiple of 15
core::Cloud decode_points(const std::string& bytes, const std::string& frame_id,
                          const std::string& what);

}  // namespace affmap::db::internal
