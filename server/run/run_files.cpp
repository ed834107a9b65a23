#include "server/run/run_files.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "engine/perception/affordances_map.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/display.h"

namespace affmap::server {
namespace {

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void write_supervoxels_csv(const std::string& path, const core::Segmentation& segmentation,
                           const Eigen::VectorXf& relevance, const Run& run) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw Error(path + ": cannot create");
  out << "id,points,x,y,z,nx,ny,nz,relevance,truth,object\n";
  out << std::setprecision(5);
  for (const core::Segment& s : segmentation.segments) {
    out << s.id << ',' << s.point_indices.size() << ',' << s.centroid.x() << ',' << s.centroid.y() << ','
        << s.centroid.z() << ',' << s.normal.x() << ',' << s.normal.y() << ',' << s.normal.z() << ','
        << relevance(s.id) << ',';
    if (!run.scene_truth().empty()) out << run.segment_truth(s);
    out << ',' << run.scene_objects().majority(s.point_indices) << '\n';
  }
  out.close();
  if (!out) throw Error(path + ": write failed (disk full?)");
}

}  // namespace

void write_run_json(const std::string& dir, const nlohmann::json& record) {
  const std::filesystem::path final_path = std::filesystem::path(dir) / "run.json";
  const std::filesystem::path temporary = std::filesystem::path(dir) / "run.json.tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) throw Error(temporary.string() + ": cannot create");
    out << record.dump(1) << '\n';
    out.close();
    if (!out) throw Error(temporary.string() + ": write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, final_path, ec);
  if (ec) throw Error(final_path.string() + ": cannot replace: " + ec.message());
}

void write_maps(const std::string& dir, const Run& run) {
  namespace perception = engine::perception;
  const auto& explorer = run.explorer();
  const auto& scene = explorer.scene();
  if (scene.size() == 0) return;
  const Eigen::VectorXf relevance = explorer.relevance().cast<float>();
  const core::Cloud& cloud = scene.observation.cloud;
  const std::filesystem::path base(dir);
  const core::Cloud coloured = perception::colour_by_weight(cloud, scene.segmentation, relevance);
  perception::save_cloud((base / "relevance.ply").string(), coloured);
  const perception::AffordancesMapOptions map_options;
  const perception::AffordancesMap map =
      perception::merge({{explorer.spec().name, relevance, explorer.spec().colour}}, map_options);
  const core::Cloud affords = perception::colour_by_map(cloud, scene.segmentation, map);
  const std::string name = explorer.spec().name;
  if (cloud.organised()) {
    // As the dashboard shows them: the camera's view with the legend.
    const core::Image* rgb = scene.observation.rgb ? &*scene.observation.rgb : nullptr;
    perception::write_png((base / "relevance.png").string(),
                          perception::with_legend(perception::camera_view(coloured, rgb),
                                                  "relevance, P(" + name + " | x)"));
    perception::write_png((base / "affordances.png").string(),
                          perception::with_legend(perception::camera_view(affords, rgb), "affordances map",
                                                  {{explorer.spec().colour, name}, {map_options.none, "none"}}));
  } else {
    perception::write_png((base / "relevance.png").string(),
                          perception::with_legend(perception::top_view(coloured), "relevance, P(" + name + " | x), from above"));
    perception::write_png((base / "affordances.png").string(),
                          perception::with_legend(perception::top_view(affords), "affordances map, from above",
                                                  {{explorer.spec().colour, name}, {map_options.none, "none"}}));
  }
  write_supervoxels_csv((base / "supervoxels.csv").string(), scene.segmentation, relevance, run);
}

bool plot_curves(const std::string& png, const std::vector<std::string>& run_dirs) {
  const std::string script = std::string(AFFMAP_SOURCE_DIR) + "/scripts/plot_run.py";
  std::string command = "/usr/bin/python3 " + quoted(script) + " curves " + quoted(png);
  for (const std::string& d : run_dirs) command += " " + quoted(d);
  command += " 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0) {
    spdlog::warn("plotting {} failed (exit {}): is python3-matplotlib installed?", png, status);
    return false;
  }
  return true;
}

}  // namespace affmap::server
