#include "engine/perception/cloud_io.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <optional>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "engine/core/error.h"
#include "engine/perception/internal/file_check.h"

namespace affmap::engine::perception {
namespace {

std::string extension_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& blob,
                                     std::initializer_list<const char*> names) {
  for (const char* name : names) {
    for (const auto& f : blob.fields) {
      if (f.name == name) return &f;
    }
  }
  return nullptr;
}

std::size_t type_size(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32: return 4;
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 0;
  }
}

/// Reads an integer-typed field as uint32 (negative values clamp to 0).
std::uint32_t read_unsigned(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT8: return static_cast<std::uint32_t>(std::max<int>(0, static_cast<std::int8_t>(*p)));
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return static_cast<std::uint32_t>(std::max<int>(0, v)); }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return static_cast<std::uint32_t>(std::max(0, v)); }
    default: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
  }
}

pcl::PCLPointCloud2 read_blob(const std::string& path, const std::string& ext) {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int rc = -1;
  if (ext == ".pcd") {
    pcl::PCDReader reader;
    rc = reader.read(path, blob, origin, orientation, version);
  } else {
    pcl::PLYReader reader;
    rc = reader.read(path, blob, origin, orientation, version);
  }
  if (rc < 0) {
    throw Error("cannot read cloud file \"" + path +
                "\": malformed or truncated " + ext.substr(1) + " data (PCL reader code " +
                std::to_string(rc) + ")");
  }
  return blob;
}

void check_layout(const std::string& path, const pcl::PCLPointCloud2& blob) {
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) throw Error("cloud file \"" + path + "\" has no points");
  if (blob.data.size() < n * blob.point_step) {
    throw Error("cloud file \"" + path + "\" is truncated: " + std::to_string(n) +
                " points declared, data for " +
                std::to_string(blob.point_step ? blob.data.size() / blob.point_step : 0));
  }
  for (const auto& f : blob.fields) {
    if (f.offset + type_size(f.datatype) * std::max<std::uint32_t>(f.count, 1) > blob.point_step) {
      throw Error("cloud file \"" + path + "\" has a field \"" + f.name +
                  "\" that does not fit in its point");
    }
  }
}

std::string field_list(const pcl::PCLPointCloud2& blob) {
  std::string s;
  for (const auto& f : blob.fields) s += (s.empty() ? "" : " ") + f.name;
  return s;
}

struct ColourFields {
  const pcl::PCLPointField* packed = nullptr;
  const pcl::PCLPointField* r = nullptr;
  const pcl::PCLPointField* g = nullptr;
  const pcl::PCLPointField* b = nullptr;
};

ColourFields colour_fields(const std::string& path, const pcl::PCLPointCloud2& blob) {
  ColourFields c;
  c.packed = find_field(blob, {"rgba", "rgb"});
  if (c.packed && type_size(c.packed->datatype) == 4) return c;
  c.packed = nullptr;
  c.r = find_field(blob, {"r", "red"});
  c.g = find_field(blob, {"g", "green"});
  c.b = find_field(blob, {"b", "blue"});
  if (c.r && c.g && c.b) return c;
  throw Error("cloud file \"" + path + "\" has no colour (fields: " + field_list(blob) +
              "); affmap needs an rgb or rgba field");
}

core::Cloud convert(const std::string& path, const pcl::PCLPointCloud2& blob) {
  const pcl::PCLPointField* fx = find_field(blob, {"x"});
  const pcl::PCLPointField* fy = find_field(blob, {"y"});
  const pcl::PCLPointField* fz = find_field(blob, {"z"});
  for (const auto* f : {fx, fy, fz}) {
    if (!f || f->datatype != pcl::PCLPointField::FLOAT32) {
      throw Error("cloud file \"" + path + "\" needs float32 x, y, z fields (fields: " +
                  field_list(blob) + ")");
    }
  }
  const ColourFields colour = colour_fields(path, blob);
  const pcl::PCLPointField* fl = find_field(blob, {"label"});
  if (fl && (fl->datatype == pcl::PCLPointField::FLOAT32 ||
             fl->datatype == pcl::PCLPointField::FLOAT64)) {
    fl = nullptr;  // a float "label" is not an id
  }
  core::Cloud cloud;
  cloud.width = blob.width;
  cloud.height = blob.height;
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  cloud.points.resize(n);
  if (fl) cloud.labels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* base = blob.data.data() + i * blob.point_step;
    core::Point& p = cloud.points[i];
    std::memcpy(&p.x, base + fx->offset, 4);
    std::memcpy(&p.y, base + fy->offset, 4);
    std::memcpy(&p.z, base + fz->offset, 4);
    if (colour.packed) {
      std::uint32_t rgb;
      std::memcpy(&rgb, base + colour.packed->offset, 4);
      p.r = static_cast<std::uint8_t>((rgb >> 16) & 0xff);
      p.g = static_cast<std::uint8_t>((rgb >> 8) & 0xff);
      p.b = static_cast<std::uint8_t>(rgb & 0xff);
    } else {
      p.r = static_cast<std::uint8_t>(read_unsigned(base + colour.r->offset, colour.r->datatype));
      p.g = static_cast<std::uint8_t>(read_unsigned(base + colour.g->offset, colour.g->datatype));
      p.b = static_cast<std::uint8_t>(read_unsigned(base + colour.b->offset, colour.b->datatype));
    }
    if (fl) cloud.labels[i] = read_unsigned(base + fl->offset, fl->datatype);
  }
  return cloud;
}

}  // namespace

CloudFile load_cloud_file(const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext != ".pcd" && ext != ".ply") {
    throw Error("cannot read cloud file \"" + path + "\": extension must be .pcd or .ply");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("cannot read cloud file \"" + path + "\": no such file");
  }
  if (std::filesystem::file_size(path, ec) == 0) {
    throw Error("cannot read cloud file \"" + path + "\": the file is empty");
  }
  if (ext == ".pcd") {
    internal::check_pcd_header(path);
  } else {
    internal::check_ply_header(path);
  }
  const pcl::PCLPointCloud2 blob = read_blob(path, ext);
  check_layout(path, blob);
  CloudFile out;
  out.cloud = convert(path, blob);
  for (const auto& f : blob.fields) out.fields.push_back(f.name);
  return out;
}

core::Cloud load_cloud(const std::string& path) { return load_cloud_file(path).cloud; }

namespace {

template <typename PointT>
void fill_common(const core::Cloud& cloud, pcl::PointCloud<PointT>& out) {
  out.resize(cloud.size());
  out.width = cloud.width;
  out.height = cloud.height;
  out.is_dense = cloud.valid_count() == cloud.size();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& p = cloud.points[i];
    PointT& q = out[i];
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.r = p.r;
    q.g = p.g;
    q.b = p.b;
    q.a = 255;
  }
}

template <typename PointT>
int write(const std::string& path, const std::string& ext, const pcl::PointCloud<PointT>& c) {
  if (ext == ".pcd") return pcl::io::savePCDFileBinaryCompressed(path, c);
  return pcl::io::savePLYFileBinary(path, c);
}

}  // namespace

void save_cloud(const std::string& path, const core::Cloud& cloud) {
  const std::string ext = extension_of(path);
  if (ext != ".pcd" && ext != ".ply") {
    throw Error("cannot write cloud file \"" + path + "\": extension must be .pcd or .ply");
  }
  cloud.validate();
  if (cloud.empty()) throw Error("cannot write cloud file \"" + path + "\": the cloud is empty");
  int rc = 0;
  try {
    if (cloud.has_labels()) {
      pcl::PointCloud<pcl::PointXYZRGBL> out;
      fill_common(cloud, out);
      for (std::size_t i = 0; i < cloud.size(); ++i) out[i].label = cloud.labels[i];
      rc = write(path, ext, out);
    } else {
      pcl::PointCloud<pcl::PointXYZRGBA> out;
      fill_common(cloud, out);
      rc = write(path, ext, out);
    }
  } catch (const std::exception& e) {
    throw Error("cannot write cloud file \"" + path + "\": " + e.what());
  }
  if (rc < 0) throw Error("cannot write cloud file \"" + path + "\" (PCL writer code " + std::to_string(rc) + ")");
}

}  // namespace affmap::engine::perception
