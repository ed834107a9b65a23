#include "engine/perception/internal/organised_supervoxels.h"

#include <algorithm>

#include "engine/perception/internal/facing_camera.h"
#include "engine/perception/internal/organised_voxels.h"
#include "engine/perception/internal/vccs_flow.h"
#include "engine/perception/internal/vccs_seeds.h"
#include "engine/perception/internal/voxel_normals.h"

namespace affmap::engine::perception::internal {
namespace {

/// The segment of every voxel (−1: none), segments numbered densely in label
/// order after dropping the supervoxels of fewer than min_voxels voxels.
std::vector<std::int32_t> segment_of_voxels(const std::vector<std::int32_t>& owner, std::size_t supervoxels,
                                            std::uint32_t min_voxels, std::size_t& segments) {
  std::vector<std::uint32_t> size(supervoxels, 0);
  for (std::int32_t s : owner) {
    if (s >= 0) ++size[s];
  }
  std::vector<std::int32_t> id(supervoxels, -1);
  std::int32_t next = 0;
  for (std::size_t s = 0; s < supervoxels; ++s) {
    if (size[s] > 0 && size[s] >= min_voxels) id[s] = next++;
  }
  segments = static_cast<std::size_t>(next);
  std::vector<std::int32_t> segment(owner.size(), -1);
  for (std::size_t v = 0; v < owner.size(); ++v) {
    if (owner[v] >= 0) segment[v] = id[owner[v]];
  }
  return segment;
}

/// Each segment's voxels (indices of OrganisedVoxels), ascending.
void group_voxels(const std::vector<std::int32_t>& segment_of, core::Segmentation& out) {
  std::vector<std::uint32_t> count(out.segments.size(), 0);
  for (std::int32_t s : segment_of) {
    if (s >= 0) ++count[s];
  }
  for (std::size_t s = 0; s < out.segments.size(); ++s) out.segments[s].voxel_indices.reserve(count[s]);
  for (std::size_t v = 0; v < segment_of.size(); ++v) {
    if (segment_of[v] >= 0) out.segments[segment_of[v]].voxel_indices.push_back(static_cast<std::uint32_t>(v));
  }
}

/// adjacency[a]: the segments owning a neighbour of one of a's voxels.
/// Needs voxel_indices still in OrganisedVoxels' numbering.
void add_adjacency(const OrganisedVoxels& v, const std::vector<std::int32_t>& segment_of,
                   core::Segmentation& out) {
  const std::size_t n = out.segments.size();
  out.adjacency.assign(n, {});
  std::vector<std::int32_t> seen(n, -1);
  for (std::size_t a = 0; a < n; ++a) {
    auto& list = out.adjacency[a];
    const auto self = static_cast<std::int32_t>(a);
    seen[a] = self;
    for (std::uint32_t i : out.segments[a].voxel_indices) {
      for (std::uint32_t e = v.neighbour_begin[i]; e < v.neighbour_begin[i + 1]; ++e) {
        const std::int32_t b = segment_of[v.neighbours[e]];
        if (b < 0 || seen[b] == self) continue;
        seen[b] = self;
        list.push_back(static_cast<std::uint32_t>(b));
      }
    }
    std::sort(list.begin(), list.end());
  }
}

/// The voxels of the segments, segment by segment, with their normals; each
/// segment's centroid (mean of its voxels) and normal (their normals'
/// normalised sum); voxel_indices renumbered into out.voxels.
void add_voxels(const OrganisedVoxels& v, core::Segmentation& out) {
  std::size_t total = 0;
  for (const core::Segment& s : out.segments) total += s.voxel_indices.size();
  out.voxels.points.reserve(total);
  out.voxel_normals.reserve(total);
  std::uint32_t next = 0;
  for (core::Segment& s : out.segments) {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero(), normal = Eigen::Vector3f::Zero();
    for (std::uint32_t& index : s.voxel_indices) {
      core::Point p;
      p.x = v.xyz[index].x(), p.y = v.xyz[index].y(), p.z = v.xyz[index].z();
      // As PCL's voxel points: the mean colour truncated to 8 bits.
      p.r = static_cast<std::uint8_t>(v.rgb[index].x());
      p.g = static_cast<std::uint8_t>(v.rgb[index].y());
      p.b = static_cast<std::uint8_t>(v.rgb[index].z());
      out.voxels.points.push_back(p);
      out.voxel_normals.push_back(v.normal[index]);
      sum += v.xyz[index];
      normal += v.normal[index];
      index = next++;
    }
    s.centroid = sum / static_cast<float>(s.voxel_indices.size());
    s.normal = facing_camera(normal, s.centroid);
  }
  out.voxels.width = next;
  out.voxels.height = 1;
}

/// Each segment's points, ascending.
void add_points(const OrganisedVoxels& v, const std::vector<std::int32_t>& segment_of, core::Segmentation& out) {
  std::vector<std::uint32_t> count(out.segments.size(), 0);
  for (std::int32_t voxel : v.voxel_of_point) {
    if (voxel >= 0 && segment_of[voxel] >= 0) ++count[segment_of[voxel]];
  }
  for (std::size_t s = 0; s < out.segments.size(); ++s) out.segments[s].point_indices.reserve(count[s]);
  for (std::size_t i = 0; i < v.voxel_of_point.size(); ++i) {
    const std::int32_t voxel = v.voxel_of_point[i];
    if (voxel >= 0 && segment_of[voxel] >= 0) {
      out.segments[segment_of[voxel]].point_indices.push_back(static_cast<std::uint32_t>(i));
    }
  }
}

}  // namespace

std::optional<core::Segmentation> organised_supervoxels(const core::Cloud& cloud,
                                                        const SupervoxelOptions& options) {
  thread_local OrganisedVoxels voxels;
  if (!voxelise(cloud, options.voxel_resolution, options.single_camera_transform, voxels)) return std::nullopt;
  core::Segmentation out;
  out.voxels.frame_id = cloud.frame_id;
  if (voxels.size() == 0) return out;
  voxel_normals(voxels, options.threads);
  const std::vector<std::uint32_t> seeds = select_seeds(voxels, options.voxel_resolution, options.seed_resolution);
  const std::vector<std::int32_t> owner = flow(voxels, seeds, options);
  std::size_t segments = 0;
  const std::vector<std::int32_t> segment_of = segment_of_voxels(owner, seeds.size(), options.min_voxels, segments);
  out.segments.resize(segments);
  for (std::size_t s = 0; s < segments; ++s) out.segments[s].id = static_cast<std::uint32_t>(s);
  group_voxels(segment_of, out);
  add_adjacency(voxels, segment_of, out);
  add_voxels(voxels, out);
  add_points(voxels, segment_of, out);
  return out;
}

}  // namespace affmap::engine::perception::internal
