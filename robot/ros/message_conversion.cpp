#include "robot/ros/message_conversion.h"

#include <cstring>

#include "engine/core/error.h"

namespace affmap::robot::ros {
namespace {

using sensor_msgs::PointField;

struct FieldAt {
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
};

FieldAt find_float_field(const sensor_msgs::PointCloud2& m, const std::string& name) {
  for (const PointField& f : m.fields) {
    if (f.name != name) continue;
    if (f.datatype != PointField::FLOAT32) {
      throw Error("point cloud field " + name + " must be FLOAT32 (7), got datatype " +
                  std::to_string(f.datatype));
    }
    if (f.count != 1) throw Error("point cloud field " + name + " must have count 1");
    if (f.offset + 4 > m.point_step) {
      throw Error("point cloud field " + name + " (offset " + std::to_string(f.offset) +
                  ") lies beyond point_step " + std::to_string(m.point_step));
    }
    return {f.offset, f.datatype};
  }
  throw Error("point cloud has no field " + name + " (fields: " + [&] {
    std::string list;
    for (const PointField& f : m.fields) list += (list.empty() ? "" : ", ") + f.name;
    return list.empty() ? std::string("none") : list;
  }() + ")");
}

FieldAt find_colour_field(const sensor_msgs::PointCloud2& m) {
  for (const PointField& f : m.fields) {
    if (f.name != "rgb" && f.name != "rgba") continue;
    if (f.datatype != PointField::FLOAT32 && f.datatype != PointField::UINT32) {
      throw Error("point cloud field " + f.name + " must be FLOAT32 or UINT32 (packed 0x00RRGGBB), got datatype " +
                  std::to_string(f.datatype));
    }
    if (f.offset + 4 > m.point_step) {
      throw Error("point cloud field " + f.name + " lies beyond point_step " + std::to_string(m.point_step));
    }
    return {f.offset, f.datatype};
  }
  throw Error("point cloud has no colour field rgb or rgba (affmap's features need colour)");
}

void add_field(sensor_msgs::PointCloud2& m, const char* name, std::uint32_t offset) {
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = PointField::FLOAT32;
  f.count = 1;
  m.fields.push_back(f);
}

float packed_rgb(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const std::uint32_t packed = (std::uint32_t(r) << 16) | (std::uint32_t(g) << 8) | b;
  float out;
  std::memcpy(&out, &packed, 4);
  return out;
}

}  // namespace

core::Cloud cloud_from_message(const sensor_msgs::PointCloud2& m) {
  const std::uint64_t n = std::uint64_t(m.width) * m.height;
  if (n == 0) throw Error("point cloud is empty (width " + std::to_string(m.width) + " × height " +
                          std::to_string(m.height) + ")");
  if (m.is_bigendian) throw Error("point cloud is big-endian (is_bigendian = true); affmap reads little-endian");
  if (m.row_step < std::uint64_t(m.width) * m.point_step) {
    throw Error("point cloud row_step " + std::to_string(m.row_step) + " is less than width × point_step " +
                std::to_string(std::uint64_t(m.width) * m.point_step));
  }
  if (m.data.size() < std::uint64_t(m.row_step) * m.height) {
    throw Error("point cloud data has " + std::to_string(m.data.size()) + " bytes, row_step × height = " +
                std::to_string(std::uint64_t(m.row_step) * m.height));
  }
  const FieldAt x = find_float_field(m, "x");
  const FieldAt y = find_float_field(m, "y");
  const FieldAt z = find_float_field(m, "z");
  const FieldAt c = find_colour_field(m);
  core::Cloud cloud;
  cloud.width = m.width;
  cloud.height = m.height;
  cloud.frame_id = m.header.frame_id;
  cloud.points.resize(n);
  std::size_t finite = 0;
  for (std::uint32_t row = 0; row < m.height; ++row) {
    const std::uint8_t* base = m.data.data() + std::size_t(row) * m.row_step;
    for (std::uint32_t col = 0; col < m.width; ++col) {
      const std::uint8_t* p = base + std::size_t(col) * m.point_step;
      core::Point& q = cloud.points[std::size_t(row) * m.width + col];
      std::memcpy(&q.x, p + x.offset, 4);
      std::memcpy(&q.y, p + y.offset, 4);
      std::memcpy(&q.z, p + z.offset, 4);
      std::uint32_t packed;
      std::memcpy(&packed, p + c.offset, 4);
      q.r = (packed >> 16) & 0xff;
      q.g = (packed >> 8) & 0xff;
      q.b = packed & 0xff;
      if (q.valid()) ++finite;
    }
  }
  if (finite == 0) throw Error("point cloud has no point with finite x, y, z (all NaN)");
  return cloud;
}

namespace {

// float32 x, y, z, rgb (and intensity), little-endian, and the buffer for
// width × height points.
void set_layout(sensor_msgs::PointCloud2& m, std::uint32_t width, std::uint32_t height, bool intensity) {
  m.height = height;
  m.width = width;
  add_field(m, "x", 0);
  add_field(m, "y", 4);
  add_field(m, "z", 8);
  add_field(m, "rgb", 12);
  if (intensity) add_field(m, "intensity", 16);
  m.is_bigendian = false;
  m.point_step = intensity ? 20 : 16;
  m.row_step = m.point_step * m.width;
  m.data.resize(std::size_t(m.row_step) * m.height);
}

}  // namespace

sensor_msgs::PointCloud2 cloud_to_message(const core::Cloud& cloud) {
  sensor_msgs::PointCloud2 m;
  m.header.frame_id = cloud.frame_id;
  set_layout(m, static_cast<std::uint32_t>(cloud.size() / std::max<std::uint32_t>(cloud.height, 1)),
             cloud.height, false);
  m.is_dense = false;
  std::uint8_t* out = m.data.data();
  for (const core::Point& p : cloud.points) {
    const float v[4] = {p.x, p.y, p.z, packed_rgb(p.r, p.g, p.b)};
    std::memcpy(out, v, 16);
    out += 16;
  }
  return m;
}

sensor_msgs::PointCloud2 map_to_message(const std::vector<Eigen::Vector3f>& positions,
                                        const std::vector<core::Rgb>& colours,
                                        const std::vector<float>& weights) {
  if (colours.size() != positions.size() || weights.size() != positions.size()) {
    throw Error("map: " + std::to_string(positions.size()) + " positions, " +
                std::to_string(colours.size()) + " colours and " + std::to_string(weights.size()) +
                " weights; one of each per point");
  }
  sensor_msgs::PointCloud2 m;
  set_layout(m, static_cast<std::uint32_t>(positions.size()), 1, true);
  m.is_dense = true;
  std::uint8_t* out = m.data.data();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const float v[5] = {positions[i].x(), positions[i].y(), positions[i].z(),
                        packed_rgb(colours[i].r, colours[i].g, colours[i].b), weights[i]};
    std::memcpy(out, v, 20);
    out += 20;
  }
  return m;
}

sensor_msgs::PointCloud2 truth_to_message(std::uint32_t width, std::uint32_t height, const TruthFields& fields) {
  const std::size_t n = std::size_t(width) * height;
  if (fields.empty()) throw Error("truth: no affordance to publish");
  for (const auto& [name, values] : fields) {
    if (values.size() != n) {
      throw Error("truth: " + std::to_string(n) + " points but " + std::to_string(values.size()) + " values of " + name);
    }
  }
  sensor_msgs::PointCloud2 m;
  m.width = width;
  m.height = height;
  const auto k = static_cast<std::uint32_t>(fields.size());
  for (std::uint32_t f = 0; f < k; ++f) {
    PointField field;
    field.name = fields[f].first;
    field.offset = f;
    field.datatype = PointField::UINT8;
    field.count = 1;
    m.fields.push_back(field);
  }
  m.point_step = k;
  m.row_step = k * width;
  m.is_dense = true;
  m.data.resize(k * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t f = 0; f < k; ++f) m.data[k * i + f] = fields[f].second[i] ? 1 : 0;
  }
  return m;
}

std::vector<std::uint8_t> truth_from_message(const sensor_msgs::PointCloud2& m, const std::string& affordance) {
  const std::size_t n = std::size_t(m.width) * m.height;
  if (m.data.size() < std::size_t(m.row_step) * m.height || m.row_step < m.width * m.point_step) {
    throw Error("truth message data is too small for " + std::to_string(n) + " points");
  }
  for (const PointField& f : m.fields) {
    if (f.name != affordance) continue;
    if (f.datatype != PointField::UINT8 || f.offset >= m.point_step) {
      throw Error("truth field " + affordance + " must be UINT8 within the point");
    }
    std::vector<std::uint8_t> out(n);
    for (std::uint32_t row = 0; row < m.height; ++row) {
      for (std::uint32_t col = 0; col < m.width; ++col) {
        out[std::size_t(row) * m.width + col] =
            m.data[std::size_t(row) * m.row_step + std::size_t(col) * m.point_step + f.offset] ? 1 : 0;
      }
    }
    return out;
  }
  throw Error("truth message has no field " + affordance);
}

core::Image image_from_message(const sensor_msgs::Image& m) {
  int channels = 0;
  bool bgr = false;
  if (m.encoding == "rgb8") channels = 3;
  else if (m.encoding == "bgr8") channels = 3, bgr = true;
  else if (m.encoding == "rgba8") channels = 4;
  else if (m.encoding == "bgra8") channels = 4, bgr = true;
  else throw Error("image encoding \"" + m.encoding + "\" is not rgb8, bgr8, rgba8 or bgra8");
  if (m.width == 0 || m.height == 0) throw Error("image is empty");
  if (m.step < m.width * channels || m.data.size() < std::size_t(m.step) * m.height) {
    throw Error("image data (" + std::to_string(m.data.size()) + " bytes, step " + std::to_string(m.step) +
                ") is too small for " + std::to_string(m.width) + " × " + std::to_string(m.height) +
                " " + m.encoding);
  }
  core::Image image(static_cast<int>(m.width), static_cast<int>(m.height));
  for (std::uint32_t y = 0; y < m.height; ++y) {
    const std::uint8_t* row = m.data.data() + std::size_t(y) * m.step;
    for (std::uint32_t x = 0; x < m.width; ++x) {
      const std::uint8_t* p = row + std::size_t(x) * channels;
      image.set(int(x), int(y), bgr ? core::Rgb{p[2], p[1], p[0]} : core::Rgb{p[0], p[1], p[2]});
    }
  }
  return image;
}

sensor_msgs::Image image_to_message(const core::Image& image) {
  sensor_msgs::Image m;
  m.width = image.width;
  m.height = image.height;
  m.encoding = "rgb8";
  m.is_bigendian = 0;
  m.step = image.width * 3;
  m.data = image.rgb;
  return m;
}

std::optional<double> joint_position(const sensor_msgs::JointState& m, const std::string& joint) {
  for (std::size_t i = 0; i < m.name.size(); ++i) {
    if (m.name[i] != joint) continue;
    if (i >= m.position.size()) {
      throw Error("joint state names " + joint + " but has " + std::to_string(m.position.size()) +
                  " positions");
    }
    return m.position[i];
  }
  return std::nullopt;
}

}  // namespace affmap::robot::ros
