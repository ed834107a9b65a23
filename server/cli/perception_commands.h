#pragma once
/// @file
/// `affmap segment`, `affmap change` and `affmap screen`: the perception
/// pipeline on cloud and image files, printing counts and per-stage times.

#include <CLI/App.hpp>

namespace affmap::server::cli {

/// Adds `segment IN [--out OUT.ply|.pcd] [--png OUT.png] [--crop ...]
/// [--voxel M] [--seed M]`: supervoxels of a cloud, written as the input's
/// points (same order, organised if the input was) coloured by supervoxel,
/// with a `label` field = supervoxel id + 1 (0: in none), and a top-view PNG.
void add_segment_command(CLI::App& app);

/// Adds `change BEFORE AFTER --at X,Y,Z [--crop ...]`: segments BEFORE and
/// prints whether the supervoxel at (nearest to) that camera-frame point
/// changed in AFTER.
void add_change_command(CLI::App& app);

/// Adds `screen IMAGE [--region X,Y,W,H] [--repetitions N]`: locates the
/// status display (screen_locator.h), printing every candidate and why it
/// was or was not taken, the time to locate, and the colour read there.
void add_screen_command(CLI::App& app);

/// All of the above.
void add_perception_commands(CLI::App& app);

}  // namespace affmap::server::cli
