// The perception pipeline's per-frame cost on the real mOSD Kinect frames
// (640×480): median time of each stage over repetitions, per frame, and the
// naive PCL route measured in the same run (see
// engine/perception/reference_features.h). Prints a table with a digest of
// each frame's segmentation and features (equal digests across two builds:
// bit-identical results); --json FILE writes the figures.
//
//   affmap_perception_bench [--data DIR] [--repetitions N] [--json FILE] [--naive 0|1]
//
// --naive 0 skips the naive route (its columns read 0), e.g. under a profiler.

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/cmm/model.h"
#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/features.h"
#include "engine/perception/reference_features.h"
#include "engine/perception/relevance_map.h"
#include "engine/perception/supervoxels.h"
#include "engine/perception/workspace.h"

namespace {

using namespace affmap;
namespace perception = engine::perception;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Process CPU time of the last time_ms() call, all threads, ms: on a shared
/// machine it shows the work a stage needs whatever the other load.
double last_cpu_ms = 0;

template <typename F>
double time_ms(F&& f) {
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  f();
  last_cpu_ms = 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// A CMM trained on this frame's supervoxels: effect = mostly an object
/// (mOSD label >= 10), every third supervoxel a sample.
engine::cmm::Model train(const core::Cloud& cloud, const core::Segmentation& s, const Eigen::MatrixXf& f) {
  engine::cmm::Model model(perception::kFeatureDimension);
  for (const core::Segment& seg : s.segments) {
    if (seg.id % 3) continue;
    std::size_t objects = 0;
    for (std::uint32_t i : seg.point_indices) objects += cloud.labels[i] >= 10;
    model.add(f.col(seg.id), 2 * objects > seg.point_indices.size() ? core::Label::effect : core::Label::no_effect);
  }
  return model;
}

struct Frame {
  std::string name;
  std::map<std::string, double> ms;  // stage → median
  std::size_t supervoxels = 0, voxels = 0;
  std::uint64_t digest = 0;
};

/// FNV-1a over the bytes of a few arrays: equal digests across two builds
/// mean bit-identical segmentations and features.
struct Digest {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* data, std::size_t bytes) {
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ static_cast<const unsigned char*>(data)[i]) * 1099511628211ull;
  }
  template <typename T>
  void add(const std::vector<T>& v) { add(v.data(), v.size() * sizeof(T)); }
};

std::uint64_t digest_of(const core::Segmentation& s, const Eigen::MatrixXf& f) {
  Digest d;
  for (const core::Segment& seg : s.segments) {
    d.add(seg.point_indices);
    d.add(seg.voxel_indices);
    d.add(seg.centroid.data(), 3 * sizeof(float));
    d.add(seg.normal.data(), 3 * sizeof(float));
  }
  for (const auto& list : s.adjacency) d.add(list);
  for (const core::Point& p : s.voxels.points) {
    d.add(&p.x, sizeof(float)), d.add(&p.y, sizeof(float)), d.add(&p.z, sizeof(float));
    d.add(&p.r, 3);
  }
  for (const Eigen::Vector3f& n : s.voxel_normals) d.add(n.data(), 3 * sizeof(float));
  d.add(f.data(), static_cast<std::size_t>(f.size()) * sizeof(float));
  return d.h;
}

Frame bench_frame(const std::string& path, int repetitions, bool with_naive) {
  Frame frame;
  frame.name = std::filesystem::path(path).stem().string();
  const core::Cloud cloud = perception::load_cloud(path);
  const perception::WorkspaceBox box;
  const perception::SupervoxelOptions sv;
  perception::FeatureOptions fo;
  fo.fpfh_radius = sv.seed_resolution;
  std::map<std::string, std::vector<double>> t;
  core::Cloud cropped;
  core::Segmentation s;
  Eigen::MatrixXf f, naive;
  for (int r = 0; r < repetitions; ++r) {
    t["crop"].push_back(time_ms([&] { cropped = perception::crop(cloud, box); }));
    t["supervoxels"].push_back(time_ms([&] { s = perception::segment(cropped, sv); }));
    t["cpu_supervoxels"].push_back(last_cpu_ms);
    t["features"].push_back(time_ms([&] { f = perception::describe(cropped, s, fo); }));
    t["cpu_features"].push_back(last_cpu_ms);
  }
  // The naive route after ours, not interleaved: its OpenMP workers keep
  // spinning for a while after each region, which would be counted (CPU) and
  // felt (wall) by the next stage timed.
  for (int r = 0; r < repetitions; ++r) {
    t["naive_features"].push_back(
        with_naive ? time_ms([&] { naive = perception::describe_naive(cropped, s, fo); }) : 0.0);
    t["cpu_naive_features"].push_back(with_naive ? last_cpu_ms : 0.0);
  }
  const engine::cmm::Model model = train(cloud, s, f);
  const perception::BatchScorer scorer = [&](const Eigen::MatrixXf& x) { return model.evaluate(x).probability; };
  for (int r = 0; r < repetitions; ++r) {
    t["scoring"].push_back(time_ms([&] { perception::relevance_map(f, scorer); }));
  }
  for (const auto& [stage, v] : t) frame.ms[stage] = median(v);
  frame.ms["total"] = frame.ms["crop"] + frame.ms["supervoxels"] + frame.ms["features"] + frame.ms["scoring"];
  frame.ms["naive_total"] = frame.ms["crop"] + frame.ms["supervoxels"] + frame.ms["naive_features"] + frame.ms["scoring"];
  frame.supervoxels = s.segments.size();
  frame.voxels = s.voxels.size();
  frame.digest = digest_of(s, f);
  return frame;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = AFFMAP_SHARED_DATA_DIR "/mosd", json_out;
  int repetitions = 5;
  bool with_naive = true;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--data")) data = argv[i + 1];
    else if (!std::strcmp(argv[i], "--repetitions")) repetitions = std::max(1, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--json")) json_out = argv[i + 1];
    else if (!std::strcmp(argv[i], "--naive")) with_naive = std::strcmp(argv[i + 1], "0") != 0;
    else {
      std::fprintf(stderr, "usage: %s [--data DIR] [--repetitions N] [--json FILE] [--naive 0|1]\n", argv[0]);
      return 2;
    }
  }
  if (!std::filesystem::is_directory(data)) {
    std::fprintf(stderr, "perception bench: no mOSD frames at %s (the shared real data is absent)\n", data.c_str());
    return 1;
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(data)) {
    if (e.path().extension() == ".pcd") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  const char* stages[] = {"crop", "supervoxels", "features", "scoring", "total", "naive_features",
                          "naive_total", "cpu_supervoxels", "cpu_features", "cpu_naive_features"};
  std::printf("median wall-clock ms over %d repetitions per frame (2 feature threads);\n"
              "cpu_*: process CPU ms of the stage, all threads\n", repetitions);
  std::printf("%-8s %5s %6s", "frame", "svx", "voxels");
  for (const char* s : stages) std::printf(" %s", s);
  std::printf(" %8s %16s\n", "naive/x", "digest");
  nlohmann::json out = nlohmann::json::array();
  std::map<std::string, std::vector<double>> all;
  try {
    for (const std::string& path : files) {
      const Frame f = bench_frame(path, repetitions, with_naive);
      std::printf("%-8s %5zu %6zu", f.name.c_str(), f.supervoxels, f.voxels);
      for (const char* s : stages) {
        std::printf(" %*.1f", static_cast<int>(std::strlen(s)), f.ms.at(s));
        all[s].push_back(f.ms.at(s));
      }
      std::printf(" %8.2f %016llx\n", f.ms.at("naive_total") / f.ms.at("total"),
                  static_cast<unsigned long long>(f.digest));
      std::fflush(stdout);
      char hex[17];
      std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(f.digest));
      out.push_back({{"frame", f.name}, {"supervoxels", f.supervoxels}, {"voxels", f.voxels},
                     {"median_ms", f.ms}, {"digest", hex}});
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "perception bench: %s\n", e.what());
    return 1;
  }
  std::printf("%-8s %5s %6s", "median", "", "");
  for (const char* s : stages) std::printf(" %*.1f", static_cast<int>(std::strlen(s)), median(all[s]));
  std::printf(" %8.2f\n", median(all["naive_total"]) / median(all["total"]));
  std::printf("features alone: naive / ours = %.2f wall, %.2f CPU\n",
              median(all["naive_features"]) / median(all["features"]),
              median(all["cpu_naive_features"]) / median(all["cpu_features"]));
  if (!json_out.empty()) std::ofstream(json_out) << out.dump(2) << "\n";
  return 0;
}
