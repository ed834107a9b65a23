#include "engine/perception/reference_features.h"

#include <algorithm>
#include <cmath>

#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include "engine/core/error.h"

namespace affmap::engine::perception {

Eigen::MatrixXf describe_naive(const core::Cloud& cloud, const core::Segmentation& segmentation,
                               const FeatureOptions& options, float normal_radius) {
  options.validate();
  if (!(normal_radius > 0.0f)) throw Error("normal radius must be positive");
  const auto n = static_cast<Eigen::Index>(segmentation.segments.size());
  Eigen::MatrixXf features = Eigen::MatrixXf::Zero(kFeatureDimension, n);
  for (const core::Segment& s : segmentation.segments) {
    for (std::uint32_t i : s.point_indices) {
      if (i >= cloud.size()) throw Error("segment " + std::to_string(s.id) + " has a point index out of range");
    }
    features.col(s.id).segment(kLabOffset, 3 * kLabBins) =
        s.point_indices.empty() ? lab_histogram(segmentation.voxels, s.voxel_indices)
                                : lab_histogram(cloud, s.point_indices);
  }
  if (n == 0) return features;
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxels(new pcl::PointCloud<pcl::PointXYZ>);
  for (const core::Point& p : segmentation.voxels.points) voxels->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);

  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(static_cast<unsigned>(options.threads));
  ne.setInputCloud(voxels);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(normal_radius);
  ne.setViewPoint(0, 0, 0);
  ne.compute(*normals);

  pcl::PointCloud<pcl::PointXYZ>::Ptr centroids(new pcl::PointCloud<pcl::PointXYZ>);
  for (const core::Segment& s : segmentation.segments) {
    centroids->push_back(pcl::PointXYZ(s.centroid.x(), s.centroid.y(), s.centroid.z()));
  }
  pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh(
      static_cast<unsigned>(options.threads));
  fpfh.setInputCloud(centroids);
  fpfh.setSearchSurface(voxels);
  fpfh.setInputNormals(normals);
  fpfh.setSearchMethod(tree);
  fpfh.setRadiusSearch(options.fpfh_radius);
  pcl::PointCloud<pcl::FPFHSignature33> out;
  fpfh.compute(out);
  for (Eigen::Index i = 0; i < n && i < static_cast<Eigen::Index>(out.size()); ++i) {
    for (int k = 0; k < 33; ++k) {
      const float v = out[static_cast<std::size_t>(i)].histogram[k];
      features(static_cast<Eigen::Index>(kFpfhOffset) + k, i) = std::isfinite(v) ? std::min(v / 100.0f, 1.0f) : 0.0f;
    }
  }
  return features;
}

}  // namespace affmap::engine::perception
