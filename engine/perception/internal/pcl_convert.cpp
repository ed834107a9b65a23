#include "engine/perception/internal/pcl_convert.h"

namespace affmap::engine::perception::internal {

pcl::PointCloud<pcl::PointXYZRGBA>::Ptr to_pcl_rgba_valid(const core::Cloud& cloud,
                                                          std::vector<std::uint32_t>& source,
                                                          pcl::PointCloud<pcl::PointXYZRGBA>::Ptr& reuse) {
  if (!reuse || reuse.use_count() != 1) reuse.reset(new pcl::PointCloud<pcl::PointXYZRGBA>);
  pcl::PointCloud<pcl::PointXYZRGBA>::Ptr out = reuse;
  out->clear();
  source.clear();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].valid()) source.push_back(static_cast<std::uint32_t>(i));
  }
  out->reserve(source.size());
  for (std::uint32_t i : source) {
    const core::Point& p = cloud.points[i];
    pcl::PointXYZRGBA q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.r = p.r;
    q.g = p.g;
    q.b = p.b;
    q.a = 255;
    out->push_back(q);
  }
  out->width = static_cast<std::uint32_t>(out->size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl_xyz_valid(const core::Cloud& cloud,
                                                     std::vector<int>* indices) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->reserve(cloud.size());
  if (indices) indices->clear();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& p = cloud.points[i];
    if (!p.valid()) continue;
    out->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    if (indices) indices->push_back(static_cast<int>(i));
  }
  out->width = static_cast<std::uint32_t>(out->size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

}  // namespace affmap::engine::perception::internal
