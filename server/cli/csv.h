#pragma once
/// @file
/// Feature streams as CSV files, for `affmap cmm`.
///
/// One row per sample: the label (0 or 1) first when the file is labelled,
/// then the feature values. Blank lines and lines starting with '#' are
/// skipped; a first line that is not numeric is taken as a header.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/feature.h"
#include "engine/core/label.h"

namespace affmap::server::cli {

struct FeatureTable {
  std::size_t dimension = 0;
  std::vector<core::Feature> features;
  /// One per row when the file is labelled, empty otherwise.
  std::vector<core::Label> labels;
};

/// Reads a labelled file; the dimension is that of its first row unless given.
/// @throw affmap::Error naming file, line and column of the first bad value,
///        a row of another width, or a file that cannot be read or is empty
FeatureTable read_labelled_csv(const std::string& path,
                               std::optional<std::size_t> dimension = std::nullopt);

/// Reads rows of `dimension` values, or of a label and `dimension` values
/// (the labels are then returned too).
/// @throw affmap::Error as read_labelled_csv
FeatureTable read_feature_csv(const std::string& path, std::size_t dimension);

}  // namespace affmap::server::cli
