#include "db/internal/codec.h"

#include <cstring>

#include <zlib.h>

#include "db/store_error.h"

namespace affmap::db::internal {
namespace {

void put_u32(std::uint8_t* out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint32_t get_u32(const std::uint8_t* in) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(in[i]) << (8 * i);
  return v;
}

void put_float(std::uint8_t* out, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(out, bits);
}

float get_float(const std::uint8_t* in) {
  const std::uint32_t bits = get_u32(in);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

[[noreturn]] void corrupt(const std::string& what, const std::string& why) {
  throw StoreError(StoreErrorKind::corrupt, what + ": " + why + " (the store is damaged)");
}

}  // namespace

Bytes encode_feature(const core::Feature& feature) {
  Bytes out(static_cast<std::size_t>(feature.size()) * 4);
  for (Eigen::Index i = 0; i < feature.size(); ++i) put_float(&out[static_cast<std::size_t>(i) * 4], feature[i]);
  return out;
}

core::Feature decode_feature(const Bytes& bytes, const std::string& what) {
  if (bytes.empty() || bytes.size() % 4 != 0) {
    corrupt(what, "feature blob of " + std::to_string(bytes.size()) + " bytes");
  }
  core::Feature f(static_cast<Eigen::Index>(bytes.size() / 4));
  for (Eigen::Index i = 0; i < f.size(); ++i) f[i] = get_float(&bytes[static_cast<std::size_t>(i) * 4]);
  return f;
}

Bytes pack(const std::string& bytes, std::size_t compress_above) {
  const auto* begin = reinterpret_cast<const std::uint8_t*>(bytes.data());
  if (bytes.size() > compress_above) {
    uLongf length = compressBound(static_cast<uLong>(bytes.size()));
    Bytes out(length);
    // Level 1: most of the gain for a fraction of the time (numbers as text).
    if (compress2(out.data(), &length, begin, static_cast<uLong>(bytes.size()), 1) == Z_OK &&
        length < bytes.size()) {
      out.resize(length);
      return out;
    }
  }
  return Bytes(begin, begin + bytes.size());
}

std::string unpack(const Bytes& blob, std::size_t size, const std::string& what) {
  if (blob.size() == size) return std::string(blob.begin(), blob.end());
  std::string out(size, '\0');
  uLongf length = static_cast<uLongf>(size);
  const int rc = uncompress(reinterpret_cast<Bytef*>(out.data()), &length, blob.data(),
                            static_cast<uLong>(blob.size()));
  if (rc != Z_OK || length != size) {
    corrupt(what, "compressed blob does not inflate to its " + std::to_string(size) + " bytes");
  }
  return out;
}

std::string encode_points(const core::Cloud& cloud, std::size_t stride) {
  std::string out;
  std::size_t valid = 0;
  std::uint8_t record[15];
  for (const core::Point& p : cloud.points) {
    if (!p.valid()) continue;
    if (valid++ % stride != 0) continue;
    put_float(record, p.x);
    put_float(record + 4, p.y);
    put_float(record + 8, p.z);
    record[12] = p.r;
    record[13] = p.g;
    record[14] = p.b;
    out.append(reinterpret_cast<const char*>(record), 15);
  }
  return out;
}

core::Cloud decode_points(const std::string& bytes, const std::string& frame_id,
                          const std::string& what) {
  if (bytes.size() % 15 != 0) corrupt(what, "point blob of " + std::to_string(bytes.size()) + " bytes");
  core::Cloud cloud;
  cloud.frame_id = frame_id;
  const auto* in = reinterpret_cast<const std::uint8_t*>(bytes.data());
  for (std::size_t i = 0; i < bytes.size(); i += 15) {
    core::Point p;
    p.x = get_float(in + i);
    p.y = get_float(in + i + 4);
    p.z = get_float(in + i + 8);
    p.r = in[i + 12];
    p.g = in[i + 13];
    p.b = in[i + 14];
    cloud.points.push_back(p);
  }
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  return cloud;
}

}  // namespace affmap::db::internal
