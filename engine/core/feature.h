#pragma once
/// @file
/// The visual feature of one supervoxel.
///
/// Features are float32 vectors (as they are stored in the database and
/// files), of any dimension >= 1. The perception engine produces 48-d
/// features whose layout is declared in engine/perception; the classifier
/// accepts any fixed dimension so it can be compared on other streams.

#include <Eigen/Core>

#include <cstddef>
#include <string_view>

namespace affmap::core {

using Feature = Eigen::VectorXf;

/// Checks a feature before it reaches a model.
/// @param feature the vector to check
/// @param dimension the dimension it must have
/// @param what how to name it in the message (e.g. "sample 12")
/// @throw affmap::Error when the size differs or a value is NaN or infinite,
///        naming the index and value
void validate_feature(const Feature& feature, std::size_t dimension, std::string_view what);

}  // namespace affmap::core
