#pragma once
/// @file
/// Header checks done before a file reaches PCL's readers, which may crash
/// (rather than fail) on a malformed header.

#include <string>

namespace affmap::engine::perception::internal {

/// Checks a PCD header: the FIELDS, SIZE, TYPE (COUNT) lines agree, WIDTH,
/// POINTS and DATA (ascii, binary or binary_compressed) are present, and a
/// binary body is long enough for the declared points.
/// @throw affmap::Error naming the path and the problem
void check_pcd_header(const std::string& path);

/// Checks that a PLY file starts with "ply" and has an end_header line.
/// @throw affmap::Error naming the path and the problem
void check_ply_header(const std::string& path);

}  // namespace affmap::engine::perception::internal
