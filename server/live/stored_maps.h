#pragma once
/// @file
/// The maps of a stored run that has not iterated in this server's life: its
/// last kept scene, scored by the classifier of its last iteration, with its
/// requirements' layers, as a live run's maps are (MapSource).

#include <cstdint>
#include <memory>
#include <string>

#include "server/live/map_frame.h"

namespace affmap::server::live {

/// The maps of run `run` after `iterations` iterations, from the store at
/// `db_path` (opened read-only): the scene of the latest of its last 1000
/// iterations that kept one. nullptr when none kept a scene or the run has
/// no model yet.
/// @throw Error when the run cannot be opened from its record
std::shared_ptr<const MapSource> stored_run_maps(const std::string& db_path, std::int64_t run,
                                                 std::int64_t iterations);

}  // namespace affmap::server::live
