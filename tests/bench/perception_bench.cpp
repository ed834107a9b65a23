// The perception pipeline's per-frame cost on the real mOSD Kinect frames
// (640×480), for both supervoxel methods side by side (PCL's VCCS and the
// organised one, on the same frames, repetitions interleaved): median time
// of each stage over repetitions, per frame; the naive PCL route (PCL's VCCS,
// then engine/perception/reference_features.h) measured in the same run; and
// each method's segmentation quality against the frames' object labels.
// Prints a table with a digest of each frame's segmentation and features
// (equal digests across two builds: bit-identical results); --json FILE
// writes the figures.
//
//   affmap_perception_bench [--data DIR] [--repetitions N] [--json FILE] [--naive 0|1]
//
// --naive 0 skips the naive route (its columns read 0), e.g. under a profiler.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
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
#include "engine/perception/segmentation_quality.h"
#include "engine/perception/supervoxels.h"
#include "engine/perception/workspace.h"

namespace {

using namespace affmap;
namespace perception = engine::perception;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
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

/// mOSD labels: 0 missing, 1–9 table, 20–29 first object, ... → 0, 1, 20, ...
std::vector<std::uint32_t> object_truth(const core::Cloud& cloud) {
  std::vector<std::uint32_t> truth(cloud.size(), 0);
  for (std::size_t i = 0; i < cloud.size() && i < cloud.labels.size(); ++i) {
    const std::uint32_t l = cloud.labels[i];
    truth[i] = l == 0 ? 0 : l < 10 ? 1 : l / 10 * 10;
  }
  return truth;
}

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

/// One method's figures on one frame.
struct Run {
  std::map<std::string, std::vector<double>> t;  // stage → times
  std::map<std::string, double> ms;              // stage → median
  core::Segmentation s;
  Eigen::MatrixXf f;
  perception::SegmentationQuality quality;
  std::size_t voxels = 0;
  std::uint64_t digest = 0;
};

const char* kMethods[] = {"pcl", "organised"};

perception::SupervoxelOptions options_of(const std::string& method) {
  perception::SupervoxelOptions o;
  o.method = method == "pcl" ? perception::SupervoxelMethod::pcl : perception::SupervoxelMethod::organised;
  return o;
}

struct Frame {
  std::string name;
  std::map<std::string, Run> runs;  // method → figures
  double naive_total = 0;           // PCL's VCCS + naive features, median ms
  double naive_features = 0;        // the naive features alone, median ms
};

Frame bench_frame(const std::string& path, int repetitions, bool with_naive) {
  Frame frame;
  frame.name = std::filesystem::path(path).stem().string();
  const core::Cloud cloud = perception::load_cloud(path);
  const std::vector<std::uint32_t> truth = object_truth(cloud);
  const perception::WorkspaceBox box;
  perception::FeatureOptions fo;
  fo.fpfh_radius = perception::SupervoxelOptions{}.seed_resolution;
  core::Cloud cropped;
  std::vector<double> crop_ms;
  // Repetitions interleave the methods, so that a change of the machine's
  // load weighs on both alike.
  for (int r = 0; r < repetitions; ++r) {
    crop_ms.push_back(time_ms([&] { cropped = perception::crop(cloud, box); }));
    for (const char* m : kMethods) {
      Run& run = frame.runs[m];
      const perception::SupervoxelOptions sv = options_of(m);
      run.t["supervoxels"].push_back(time_ms([&] { run.s = perception::segment(cropped, sv); }));
      run.t["cpu_supervoxels"].push_back(last_cpu_ms);
      run.t["features"].push_back(time_ms([&] { run.f = perception::describe(cropped, run.s, fo); }));
      run.t["cpu_features"].push_back(last_cpu_ms);
    }
  }
  // The naive route after ours, not interleaved: its OpenMP workers keep
  // spinning for a while after each region, which would be counted (CPU) and
  // felt (wall) by the next stage timed.
  std::vector<double> naive_ms;
  Eigen::MatrixXf naive;
  for (int r = 0; r < repetitions && with_naive; ++r) {
    naive_ms.push_back(time_ms([&] { naive = perception::describe_naive(cropped, frame.runs["pcl"].s, fo); }));
  }
  for (auto& [method, run] : frame.runs) {
    const engine::cmm::Model model = train(cloud, run.s, run.f);
    const perception::BatchScorer scorer = [&](const Eigen::MatrixXf& x) { return model.evaluate(x).probability; };
    for (int r = 0; r < repetitions; ++r) {
      run.t["scoring"].push_back(time_ms([&] { perception::relevance_map(run.f, scorer); }));
    }
    for (const auto& [stage, v] : run.t) run.ms[stage] = median(v);
    run.ms["crop"] = median(crop_ms);
    run.ms["total"] = run.ms["crop"] + run.ms["supervoxels"] + run.ms["features"] + run.ms["scoring"];
    run.quality = perception::segmentation_quality(run.s, truth, cloud.width, cloud.height);
    run.voxels = run.s.voxels.size();
    run.digest = digest_of(run.s, run.f);
  }
  const Run& pcl = frame.runs["pcl"];
  frame.naive_features = median(naive_ms);
  frame.naive_total =
      with_naive ? pcl.ms.at("crop") + pcl.ms.at("supervoxels") + median(naive_ms) + pcl.ms.at("scoring") : 0.0;
  return frame;
}

const char* kStages[] = {"crop", "supervoxels", "features", "scoring", "total", "cpu_supervoxels", "cpu_features"};

void print_header() {
  std::printf("%-8s %-9s %5s %6s", "frame", "method", "svx", "voxels");
  for (const char* s : kStages) std::printf(" %s", s);
  std::printf(" %11s %7s %7s %6s %6s %6s %6s %16s\n", "naive_total", "naive/x", "UE", "BR", "purity", "pure",
              "cover", "digest");
}

void print_row(const std::string& frame, const std::string& method, double svx, double voxels,
               const std::map<std::string, double>& ms, double naive_total, const perception::SegmentationQuality& q,
               const std::string& digest) {
  std::printf("%-8s %-9s %5.0f %6.0f", frame.c_str(), method.c_str(), svx, voxels);
  for (const char* s : kStages) std::printf(" %*.1f", static_cast<int>(std::strlen(s)), ms.at(s));
  std::printf(" %11.1f %7.2f %7.4f %6.3f %6.4f %6.3f %6.4f %16s\n", naive_total,
              naive_total > 0 ? naive_total / ms.at("total") : 0.0, q.undersegmentation_error, q.boundary_recall,
              q.purity, q.pure_fraction, q.coverage, digest.c_str());
}

std::string hex(std::uint64_t v) {
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(v));
  return out;
}

nlohmann::json to_json(const perception::SegmentationQuality& q) {
  return {{"segments", q.segments},         {"undersegmentation_error", q.undersegmentation_error},
          {"boundary_recall", q.boundary_recall}, {"purity", q.purity},
          {"pure_fraction", q.pure_fraction}, {"coverage", q.coverage}};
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
  std::printf("median wall-clock ms over %d repetitions per frame (2 threads in each stage);\n"
              "cpu_*: process CPU ms of the stage, all threads; naive_total: PCL's VCCS + the naive\n"
              "features; naive/x = naive_total / total; quality against the mOSD object labels\n"
              "(UE under-segmentation error, BR boundary recall at 2 px, purity = achievable\n"
              "segmentation accuracy, pure = fraction of segments >= 90%% one object, cover =\n"
              "fraction of labelled points in a segment)\n", repetitions);
  print_header();
  nlohmann::json out = nlohmann::json::array();
  std::map<std::string, std::map<std::string, std::vector<double>>> all;  // method → figure → per frame
  std::vector<double> naive_totals, naive_features;
  try {
    for (const std::string& path : files) {
      const Frame f = bench_frame(path, repetitions, with_naive);
      naive_totals.push_back(f.naive_total);
      naive_features.push_back(f.naive_features);
      nlohmann::json methods = nlohmann::json::object();
      for (const char* m : kMethods) {
        const Run& run = f.runs.at(m);
        print_row(f.name, m, static_cast<double>(run.s.segments.size()), static_cast<double>(run.voxels), run.ms,
                  f.naive_total, run.quality, hex(run.digest));
        auto& fig = all[m];
        for (const auto& [stage, v] : run.ms) fig[stage].push_back(v);
        fig["svx"].push_back(static_cast<double>(run.s.segments.size()));
        fig["voxels"].push_back(static_cast<double>(run.voxels));
        fig["ue"].push_back(run.quality.undersegmentation_error);
        fig["br"].push_back(run.quality.boundary_recall);
        fig["purity"].push_back(run.quality.purity);
        fig["pure"].push_back(run.quality.pure_fraction);
        fig["cover"].push_back(run.quality.coverage);
        methods[m] = {{"supervoxels", run.s.segments.size()}, {"voxels", run.voxels}, {"median_ms", run.ms},
                      {"quality", to_json(run.quality)}, {"digest", hex(run.digest)}};
      }
      std::fflush(stdout);
      out.push_back({{"frame", f.name}, {"naive_total_ms", f.naive_total}, {"naive_features_ms", f.naive_features},
                     {"methods", methods}});
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "perception bench: %s\n", e.what());
    return 1;
  }
  const double naive = median(naive_totals);
  for (const char* m : kMethods) {
    auto& fig = all[m];
    std::map<std::string, double> ms;
    for (const char* s : kStages) ms[s] = median(fig[s]);
    perception::SegmentationQuality q;
    q.undersegmentation_error = median(fig["ue"]);
    q.boundary_recall = median(fig["br"]);
    q.purity = median(fig["purity"]);
    q.pure_fraction = median(fig["pure"]);
    q.coverage = median(fig["cover"]);
    print_row("median", m, median(fig["svx"]), median(fig["voxels"]), ms, naive, q, "");
  }
  const auto& pcl = all["pcl"];
  const auto& org = all["organised"];
  std::printf("organised / pcl, medians: supervoxels %.2fx faster, features %.2fx, total %.2fx; "
              "naive route / organised total %.2fx, / pcl total %.2fx\n",
              median(pcl.at("supervoxels")) / median(org.at("supervoxels")),
              median(pcl.at("features")) / median(org.at("features")),
              median(pcl.at("total")) / median(org.at("total")),
              naive > 0 ? naive / median(org.at("total")) : 0.0, naive > 0 ? naive / median(pcl.at("total")) : 0.0);
  std::printf("features alone: naive %.1f ms, naive / ours %.2fx (on PCL's supervoxels)\n", median(naive_features),
              median(naive_features) / median(pcl.at("features")));
  if (!json_out.empty()) std::ofstream(json_out) << out.dump(2) << "\n";
  return 0;
}
