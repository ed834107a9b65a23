#pragma once
/// @file
/// The files a headless run leaves in its output folder besides the CSVs:
/// run.json, the maps of the last scene and the plots.

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "server/run/run.h"

namespace affmap::server {

/// Writes `record` as DIR/run.json (atomically: a temporary file renamed).
/// @throw affmap::Error when it cannot be written
void write_run_json(const std::string& dir, const nlohmann::json& record);

/// The relevance map of the run's last scene: DIR/relevance.ply (every input
/// point, coloured blue → red by P(affordance), label = supervoxel id + 1)
/// and DIR/relevance.png (a top view), plus DIR/affordances.png with the
/// affordance's colour where its relevance reaches the threshold, and
/// DIR/supervoxels.csv: per supervoxel of that scene its id, points,
/// centroid and normal (camera frame, metres), relevance, and the fraction of
/// its points that afford the affordance in truth (empty without a truth
/// source) and the object most of its points lie on (the simulator's
/// objects; empty elsewhere) — where the map is wrong, and on what.
/// @throw affmap::Error when a file cannot be written
void write_maps(const std::string& dir, const Run& run);

/// DIR/metrics.png: precision, recall and balanced accuracy against
/// interactions (scripts/plot_run.py, matplotlib), one panel per run folder.
/// @return false (with a warning logged) when the plotting tool is missing or fails
bool plot_curves(const std::string& png, const std::vector<std::string>& run_dirs);

}  // namespace affmap::server
