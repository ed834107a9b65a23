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
/// order after dropping the supervoxels of fewer than min_voxels voxels
/// (held ones count, as in PCL's voxel lists).
std::vector<std::int32_t> segment_of_voxels(const Flow& flowed, std::uint32_t min_voxels, std::size_t& segments,
                                            std::vector<std::int32_t>& id) {
  const std::size_t supervoxels = flowed.held.size();
  std::vector<std::uint32_t> size(supervoxels, 0);
  for (std::int32_t s : flowed.owner) {
    if (s >= 0) ++size[s];
  }
  for (std::size_t s = 0; s < supervoxels; ++s) size[s] += static_cast<std::uint32_t>(flowed.held[s].size());
  id.assign(supervoxels, -1);
  std::int32_t next = 0;
  for (std::size_t s = 0; s < supervoxels; ++s) {
    if (size[s] > 0 && size[s] >= min_voxels) id[s] = next++;
  }
  segments = static_cast<std::size_t>(next);
  std::vector<std::int32_t> segment(flowed.owner.size(), -1);
  for (std::size_t v = 0; v < flowed.owner.size(); ++v) {
    if (flowed.owner[v] >= 0) segment[v] = id[flowed.owner[v]];
  }
  return segment;
}

/// Each segment's voxels (indices of OrganisedVoxels), ascending: those it
/// owns and those it holds.
void group_voxels(const std::vector<std::int32_t>& segment_of, const Flow& flowed, const std::vector<std::int32_t>& id,
                  core::Segmentation& out) {
  std::vector<std::uint32_t> count(out.segments.size(), 0);
  for (std::int32_t s : segment_of) {
    if (s >= 0) ++count[s];
  }
  for (std::size_t s = 0; s < out.segments.size(); ++s) out.segments[s].voxel_indices.reserve(count[s]);
  for (std::size_t v = 0; v < segment_of.size(); ++v) {
    if (segment_of[v] >= 0) out.segments[segment_of[v]].voxel_indices.push_back(static_cast<std::uint32_t>(v));
  }
  for (std::size_t s = 0; s < flowed.held.size(); ++s) {
    if (flowed.held[s].empty() || id[s] < 0) continue;
    auto& list = out.segments[static_cast<std::size_t>(id[s])].voxel_indices;
    list.insert(list.end(), flowed.held[s].begin(), flowed.held[s].end());
    std::sort(list.begin(), list.end());
  }
}

/// adjacency[a]: the segments owning a neighbour of one of a's voxels (or,
/// for a voxel a holds, that voxel), made symmetric as the PCL route makes
/// PCL's adjacency. Needs voxel_indices still in OrganisedVoxels' numbering.
void add_adjacency(const OrganisedVoxels& v, const std::vector<std::int32_t>& segment_of,
                   core::Segmentation& out) {
  const std::size_t n = out.segments.size();
  out.adjacency.assign(n, {});
  std::vector<std::int32_t> seen(n, -1);
  bool held = false;
  for (std::size_t a = 0; a < n; ++a) {
    auto& list = out.adjacency[a];
    const auto self = static_cast<std::int32_t>(a);
    seen[a] = self;
    const auto meet = [&](std::uint32_t u) {
      const std::int32_t b = segment_of[u];
      if (b < 0 || seen[b] == self) return;
      seen[b] = self;
      list.push_back(static_cast<std::uint32_t>(b));
    };
    for (std::uint32_t i : out.segments[a].voxel_indices) {
      if (segment_of[i] != self) held = true, meet(i);
      for (std::uint32_t e = v.neighbour_begin[i]; e < v.neighbour_begin[i + 1]; ++e) meet(v.neighbours[e]);
    }
    std::sort(list.begin(), list.end());
  }
  if (!held) return;  // owned voxels only: already symmetric
  for (std::size_t a = 0; a < n; ++a) {
    for (const std::uint32_t b : std::vector<std::uint32_t>(out.adjacency[a])) {
      auto& back = out.adjacency[b];
      if (!std::binary_search(back.begin(), back.end(), static_cast<std::uint32_t>(a))) {
        back.insert(std::upper_bound(back.begin(), back.end(), static_cast<std::uint32_t>(a)), static_cast<std::uint32_t>(a));
      }
    }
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
      // As the PCL route turns PCL's voxel normals (supervoxels.cpp).
      out.voxel_normals.push_back(facing_camera(v.normal[index], v.xyz[index]));
      sum += v.xyz[index];
      normal += v.normal[index];
      index = next++;
    }
    s.centroid = sum / static_cast<float>(s.voxel_indices.size());
    // PCL's supervoxel normal (its voxels' normals summed in their order,
    // normalised as a 4-vector), turned as the PCL route turns it.
    s.normal = facing_camera(normalised_as_pcl(normal), s.centroid);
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
  const Flow flowed = flow(voxels, seeds, options);
  std::size_t segments = 0;
  std::vector<std::int32_t> id;
  const std::vector<std::int32_t> segment_of = segment_of_voxels(flowed, options.min_voxels, segments, id);
  out.segments.resize(segments);
  for (std::size_t s = 0; s < segments; ++s) out.segments[s].id = static_cast<std::uint32_t>(s);
  group_voxels(segment_of, flowed, id, out);
  add_adjacency(voxels, segment_of, out);
  add_voxels(voxels, out);
  add_points(voxels, segment_of, out);
  return out;
}

}  // namespace affmap::engine::perception::internal
