#include "engine/perception/supervoxels.h"

#include <map>

#include <pcl/segmentation/supervoxel_clustering.h>

#include "engine/core/error.h"
#include "engine/perception/internal/facing_camera.h"
#include "engine/perception/internal/organised_supervoxels.h"
#include "engine/perception/internal/pcl_convert.h"

namespace affmap::engine::perception {
namespace {

using PointT = pcl::PointXYZRGBA;
using Clusters = std::map<std::uint32_t, pcl::Supervoxel<PointT>::Ptr>;
using internal::facing_camera;

/// PCL label → dense id (or absent when dropped), ascending PCL labels.
std::map<std::uint32_t, std::uint32_t> dense_ids(const Clusters& clusters, std::uint32_t min_voxels) {
  std::map<std::uint32_t, std::uint32_t> ids;
  for (const auto& [label, sv] : clusters) {
    if (sv->voxels_->size() >= min_voxels) {
      const auto next = static_cast<std::uint32_t>(ids.size());
      ids.emplace(label, next);
    }
  }
  return ids;
}

void add_segment(const pcl::Supervoxel<PointT>& sv, std::uint32_t id, core::Segmentation& out) {
  core::Segment s;
  s.id = id;
  s.centroid = Eigen::Vector3f(sv.centroid_.x, sv.centroid_.y, sv.centroid_.z);
  s.normal = facing_camera(sv.normal_.getNormalVector3fMap(), s.centroid);
  for (std::size_t v = 0; v < sv.voxels_->size(); ++v) {
    const PointT& p = (*sv.voxels_)[v];
    s.voxel_indices.push_back(static_cast<std::uint32_t>(out.voxels.points.size()));
    core::Point q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.r = p.r;
    q.g = p.g;
    q.b = p.b;
    out.voxels.points.push_back(q);
    const Eigen::Vector3f at(p.x, p.y, p.z);
    Eigen::Vector3f n = s.normal;
    if (v < sv.normals_->size()) n = facing_camera((*sv.normals_)[v].getNormalVector3fMap(), at);
    out.voxel_normals.push_back(n);
  }
  out.segments.push_back(std::move(s));
}

core::Segmentation pcl_supervoxels(const core::Cloud& cloud, const SupervoxelOptions& options) {
  core::Segmentation out;
  out.voxels.frame_id = cloud.frame_id;
  if (cloud.valid_count() == 0) return out;

  pcl::SupervoxelClustering<PointT> vccs(options.voxel_resolution, options.seed_resolution);
  vccs.setUseSingleCameraTransform(options.single_camera_transform);
  vccs.setColorImportance(options.colour_importance);
  vccs.setSpatialImportance(options.spatial_importance);
  vccs.setNormalImportance(options.normal_importance);
  // Only the valid points: PCL skips the others anyway, and the clustering
  // sees the valid ones in the same order, so the result is the same; the
  // conversion and PCL's labelled copy are a third smaller on a Kinect frame.
  // The converted cloud's storage is kept per thread: a Kinect frame is ~7 MB
  // of PCL points, and fresh pages cost a fault each on every frame.
  thread_local pcl::PointCloud<PointT>::Ptr buffer;
  thread_local std::vector<std::uint32_t> source;
  vccs.setInputCloud(internal::to_pcl_rgba_valid(cloud, source, buffer));
  Clusters clusters;
  vccs.extract(clusters);

  const auto ids = dense_ids(clusters, options.min_voxels);
  for (const auto& [label, id] : ids) add_segment(*clusters.at(label), id, out);
  out.voxels.width = static_cast<std::uint32_t>(out.voxels.points.size());
  out.voxels.height = 1;

  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  vccs.getSupervoxelAdjacency(adjacency);
  out.adjacency.assign(out.segments.size(), {});
  for (const auto& [a, b] : adjacency) {
    const auto ia = ids.find(a), ib = ids.find(b);
    if (ia == ids.end() || ib == ids.end() || a == b) continue;
    out.adjacency[ia->second].push_back(ib->second);
    out.adjacency[ib->second].push_back(ia->second);
  }
  for (auto& list : out.adjacency) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }

  const auto labelled = vccs.getLabeledCloud();
  AFFMAP_CHECK(labelled->size() == source.size());
  // PCL label → dense id + 1 (0: no kept segment), a table rather than a map
  // lookup per point.
  std::vector<std::uint32_t> id_of(ids.empty() ? 1 : ids.rbegin()->first + 1, 0);
  for (const auto& [label, id] : ids) id_of[label] = id + 1;
  for (std::size_t i = 0; i < labelled->size(); ++i) {
    const std::uint32_t label = (*labelled)[i].label;
    if (label == 0 || label >= id_of.size() || id_of[label] == 0) continue;
    out.segments[id_of[label] - 1].point_indices.push_back(source[i]);
  }
  return out;
}

}  // namespace

core::Segmentation segment(const core::Cloud& cloud, const SupervoxelOptions& options) {
  options.validate();
  cloud.validate();
  if (options.method == SupervoxelMethod::organised && cloud.organised()) {
    if (auto out = internal::organised_supervoxels(cloud, options)) return std::move(*out);
  }
  return pcl_supervoxels(cloud, options);
}

std::vector<std::int32_t> point_segment_ids(const core::Segmentation& segmentation,
                                            std::size_t point_count) {
  std::vector<std::int32_t> ids(point_count, -1);
  for (const core::Segment& s : segmentation.segments) {
    for (std::uint32_t i : s.point_indices) {
      AFFMAP_CHECK(i < point_count);
      ids[i] = static_cast<std::int32_t>(s.id);
    }
  }
  return ids;
}

}  // namespace affmap::engine::perception
