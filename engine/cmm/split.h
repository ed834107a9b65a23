#pragma once
/// @file
/// How SPLIT shares a component's samples between two new components.

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "engine/core/feature.h"

namespace affmap::engine::cmm {

/// Two groups of positions into the input list.
using Groups = std::pair<std::vector<std::size_t>, std::vector<std::size_t>>;

/// Splits points in two by the graph of minimal distances: each point is
/// linked to its nearest neighbour (Euclidean; ties to the lower position),
/// the connected parts of that graph are the groups, and while more than two
/// remain the two closest (single linkage: the least distance between their
/// points) are merged.
///
/// @param points at least two features of one dimension
/// @return the two groups, each in input order, the one holding position 0
///         first; nullopt when the graph is connected (one group: no split)
std::optional<Groups> split_by_nearest_neighbours(const std::vector<const core::Feature*>& points);

}  // namespace affmap::engine::cmm
