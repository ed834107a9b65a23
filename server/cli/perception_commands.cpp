#include "server/cli/perception_commands.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "engine/core/error.h"
#include "engine/perception/change_detector.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/display.h"
#include "engine/perception/features.h"
#include "engine/perception/screen_locator.h"
#include "engine/perception/supervoxels.h"
#include "engine/perception/workspace.h"

namespace affmap::server::cli {
namespace {

namespace perception = engine::perception;

/// Milliseconds since the last call (or construction).
class Lap {
 public:
  double next() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

struct CommonArgs {
  std::vector<float> crop;  // empty or min x y z, max x y z
  perception::SupervoxelOptions supervoxels;
};

void add_common(CLI::App* cmd, CommonArgs& args) {
  cmd->add_option("--crop", args.crop,
                  "workspace box in the camera frame, metres: MINX MINY MINZ MAXX MAXY MAXZ")
      ->expected(6);
  cmd->add_option("--voxel", args.supervoxels.voxel_resolution, "voxel edge, m")->capture_default_str();
  cmd->add_option("--seed", args.supervoxels.seed_resolution, "seed spacing (and FPFH radius), m")
      ->capture_default_str();
}

perception::WorkspaceBox box_of(const CommonArgs& args) {
  perception::WorkspaceBox box;
  if (args.crop.size() == 6) {
    box.min = Eigen::Vector3f(args.crop[0], args.crop[1], args.crop[2]);
    box.max = Eigen::Vector3f(args.crop[3], args.crop[4], args.crop[5]);
  }
  box.validate();
  return box;
}

struct SegmentArgs {
  std::string in, out, png;
  CommonArgs common;
};

void run_segment(const SegmentArgs& a) {
  Lap lap;
  a.common.supervoxels.validate();
  const perception::WorkspaceBox box = box_of(a.common);
  const core::Cloud cloud = perception::load_cloud(a.in);
  const double t_load = lap.next();
  const core::Cloud cropped = perception::crop(cloud, box);
  const double t_crop = lap.next();
  const core::Segmentation s = perception::segment(cropped, a.common.supervoxels);
  const double t_segment = lap.next();
  perception::FeatureOptions features;
  features.fpfh_radius = a.common.supervoxels.seed_resolution;
  const Eigen::MatrixXf f = perception::describe(cropped, s, features);
  const double t_features = lap.next();
  std::size_t labelled = 0;
  for (const core::Segment& seg : s.segments) labelled += seg.point_indices.size();
  std::printf("points %zu  valid %zu  in workspace %zu  in a supervoxel %zu\n", cloud.size(),
              cloud.valid_count(), cropped.valid_count(), labelled);
  std::printf("supervoxels %zu  voxels %zu  features %ldx%ld\n", s.segments.size(), s.voxels.size(),
              static_cast<long>(f.rows()), static_cast<long>(f.cols()));
  std::printf("time ms: load %.1f  crop %.1f  supervoxels %.1f  features %.1f\n", t_load, t_crop,
              t_segment, t_features);
  if (!a.out.empty() || !a.png.empty()) {
    const core::Cloud coloured = perception::colour_by_segment(cloud, s);
    if (!a.out.empty()) perception::save_cloud(a.out, coloured);
    if (!a.png.empty()) perception::write_png(a.png, perception::top_view(coloured));
    std::printf("time ms: write %.1f\n", lap.next());
  }
}

struct ChangeArgs {
  std::string before, after;
  std::vector<float> at;
  CommonArgs common;
  perception::ChangeOptions change;
};

/// The segment holding the before point nearest to `at`.
std::optional<std::uint32_t> segment_at(const core::Segmentation& s, const core::Cloud& cloud,
                                        const Eigen::Vector3f& at) {
  std::optional<std::uint32_t> best;
  float best_d = std::numeric_limits<float>::max();
  for (const core::Segment& seg : s.segments) {
    for (std::uint32_t i : seg.point_indices) {
      const core::Point& p = cloud.points[i];
      const float d = (Eigen::Vector3f(p.x, p.y, p.z) - at).squaredNorm();
      if (d < best_d) best_d = d, best = seg.id;
    }
  }
  return best;
}

void run_change(const ChangeArgs& a) {
  Lap lap;
  a.common.supervoxels.validate();
  const perception::ChangeDetector detector(a.change);
  const perception::WorkspaceBox box = box_of(a.common);
  const core::Cloud before = perception::crop(perception::load_cloud(a.before), box);
  const core::Cloud after = detector.crop_after(perception::load_cloud(a.after), before, box);
  const double t_load = lap.next();
  const core::Segmentation s = perception::segment(before, a.common.supervoxels);
  const double t_segment = lap.next();
  const Eigen::Vector3f at(a.at[0], a.at[1], a.at[2]);
  const auto target = segment_at(s, before, at);
  if (!target) throw Error("no supervoxel in " + a.before + " (inside the workspace) to test");
  const perception::ChangeResult r = detector.detect(before, after, s.segments[*target]);
  const double t_detect = lap.next();
  const Eigen::Vector3f c = s.segments[*target].centroid;
  std::printf("supervoxel %u at (%.3f, %.3f, %.3f), %.3f m from the query\n", *target, c.x(), c.y(),
              c.z(), (c - at).norm());
  std::printf("changed: %s  (%zu gone and %zu covered of %zu points with evidence, %.1f%%; %zu occluded, "
              "%zu unseen; threshold %.0f%%)\n",
              !r.decided ? "undecided" : r.changed ? "yes" : "no", r.gone_points, r.covered_points, r.evidence(),
              100.0 * r.fraction, r.occluded_points, r.unseen_points, 100.0 * detector.options().min_fraction);
  std::printf("time ms: load+crop %.1f  supervoxels %.1f  change %.1f\n", t_load, t_segment, t_detect);
}

struct ScreenArgs {
  std::string image;
  std::vector<int> region;  // empty, or x y width height
  int repetitions = 1;
};

void run_screen(const ScreenArgs& a) {
  if (a.repetitions < 1 || a.repetitions > 1000) {
    throw Error("--repetitions must be in [1, 1000], got " + std::to_string(a.repetitions));
  }
  const core::Image image = perception::read_image(a.image);
  perception::ScreenOptions options;
  if (a.region.size() == 4) options.region = {a.region[0], a.region[1], a.region[2], a.region[3]};
  options.validate();
  if (!options.region.is_set()) {
    std::vector<double> ms;
    perception::ScreenLocation where;
    for (int k = 0; k < a.repetitions; ++k) {
      Lap lap;
      where = perception::locate_screen(image, options);
      ms.push_back(lap.next());
    }
    std::sort(ms.begin(), ms.end());
    for (const perception::ScreenCandidate& c : where.candidates) {
      std::printf("candidate %s%s%s\n", perception::describe(c).c_str(), c.rejected.empty() ? ": the display" : ": ",
                  c.rejected.c_str());
    }
    std::printf("time ms: locate %.2f (median of %d, %dx%d image)\n", ms[ms.size() / 2], a.repetitions, image.width,
                image.height);
    if (!where.region) {
      std::printf("no status display found: %s\n", where.why_not.c_str());
      return;
    }
    options.region = *where.region;
  }
  const perception::ScreenReading r = perception::read_screen(image, options);
  std::printf("region x %d, y %d, %dx%d reads %s (red %.0f%%, green %.0f%%)\n", options.region.x, options.region.y,
              options.region.width, options.region.height, std::string(perception::to_string(r.state)).c_str(),
              100.0 * r.red, 100.0 * r.green);
}

}  // namespace

void add_screen_command(CLI::App& app) {
  auto args = std::make_shared<ScreenArgs>();
  CLI::App* cmd = app.add_subcommand("screen", "find the status display in a camera image and read its colour");
  cmd->add_option("image", args->image, "RGB image (.png, e.g. from affmap sim snapshot --png)")->required();
  cmd->add_option("--region", args->region, "read this rectangle instead: X,Y,WIDTH,HEIGHT in pixels")
      ->delimiter(',')
      ->expected(4);
  cmd->add_option("--repetitions", args->repetitions, "locate this many times, print the median time")
      ->capture_default_str();
  cmd->callback([args] { run_screen(*args); });
}

void add_segment_command(CLI::App& app) {
  auto args = std::make_shared<SegmentArgs>();
  CLI::App* cmd = app.add_subcommand("segment", "VCCS supervoxels and features of a PCD/PLY cloud");
  cmd->add_option("in", args->in, "input cloud (.pcd or .ply)")->required();
  cmd->add_option("--out", args->out, "write the cloud coloured by supervoxel (.pcd or .ply)");
  cmd->add_option("--png", args->png, "write a top view coloured by supervoxel (.png)");
  add_common(cmd, args->common);
  cmd->callback([args] { run_segment(*args); });
}

void add_change_command(CLI::App& app) {
  auto args = std::make_shared<ChangeArgs>();
  CLI::App* cmd = app.add_subcommand("change", "did the supervoxel at a point change between two clouds?");
  cmd->add_option("before", args->before, "cloud before the action (.pcd or .ply)")->required();
  cmd->add_option("after", args->after, "cloud after the action, same camera")->required();
  cmd->add_option("--at", args->at, "camera-frame point X,Y,Z in metres")
      ->required()
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--min-fraction", args->change.min_fraction, "fraction of points gone for a change")
      ->capture_default_str();
  cmd->add_option("--resolution", args->change.resolution, "octree leaf, m")->capture_default_str();
  add_common(cmd, args->common);
  cmd->callback([args] { run_change(*args); });
}

void add_perception_commands(CLI::App& app) {
  add_segment_command(app);
  add_change_command(app);
  add_screen_command(app);
}

}  // namespace affmap::server::cli
