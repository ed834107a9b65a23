#pragma once
/// @file
/// Reading and writing point cloud files (PCD and PLY, through pcl::io).
///
/// No PCL type appears here: clouds are core::Cloud values. Colours are 8-bit
/// sRGB; the alpha byte of an `rgba` field is ignored (mOSD stores alpha 0 on
/// every point, which must not make a point invalid). Missing returns (NaN
/// coordinates) are kept, so an organised cloud stays a width × height grid.

#include <string>
#include <vector>

#include "engine/core/cloud.h"

namespace affmap::engine::perception {

/// A cloud with the field names its file declared (e.g. {"label", "x", "y",
/// "z", "rgba"}), in file order.
struct CloudFile {
  core::Cloud cloud;
  std::vector<std::string> fields;
};

/// Loads a PCD (ascii, binary or binary_compressed) or PLY file, chosen by the
/// extension (case-insensitive). Needs float x, y, z and a colour: a packed
/// `rgb`/`rgba` field or `r`/`g`/`b` (`red`/`green`/`blue`) fields. An
/// unsigned or signed integer `label` field, when present, fills
/// Cloud::labels. frame_id is "camera".
/// @param path file to read
/// @throw affmap::Error when the file is missing, unreadable, malformed or
///        truncated, has no points, no x/y/z, or no colour; the message names
///        the path and the problem
CloudFile load_cloud_file(const std::string& path);

/// load_cloud_file(path).cloud.
/// @throw affmap::Error as load_cloud_file
core::Cloud load_cloud(const std::string& path);

/// Writes a cloud as binary PCD (`.pcd`, binary_compressed) or binary PLY
/// (`.ply`), with fields x y z rgba (alpha 255), plus a uint32 `label` field when
/// cloud.has_labels(). Organised clouds keep their width and height (in PLY as
/// PCL's obj_info), NaN points included, so indices match the input.
/// @param path file to write (the extension chooses the format)
/// @param cloud cloud to write; validated first
/// @throw affmap::Error on an unknown extension, an inconsistent cloud or a
///        write failure, naming the path
void save_cloud(const std::string& path, const core::Cloud& cloud);

}  // namespace affmap::engine::perception
