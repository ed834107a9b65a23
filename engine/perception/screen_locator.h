#pragma once
/// @file
/// Finds a button panel's status display in the camera's RGB image, so that
/// the screen detector needs no pixel rectangle per scene.
///
/// The rule. Pixels are classed red, green or neither exactly as
/// read_screen() classes them (median filter, HSV bands). Each connected
/// region (8-connected) of one colour with at least `min_area` pixels is a
/// candidate, and it is the display when
/// 1. it is a quadrilateral: its convex hull is simplified to 4 corners
///    (Douglas–Peucker, the tolerance grown until 4 remain) and the region's
///    pixels fill that quadrilateral — intersection over union ≥
///    `min_quad_fill`. A rectangle seen in any perspective is a
///    quadrilateral (IoU ≈ 1); a round button cap is not (a disc against its
///    inscribed square: 0.64); nor is a box showing two or three faces of
///    the same colour (a hexagonal outline: ≈ 0.67);
/// 2. it is not a strip: its minimum-area rectangle is at most `max_aspect`
///    times longer than wide;
/// 3. it sits in a dark bezel: of the ring just outside the quadrilateral,
///    at least `min_bezel_fraction` is darker than `bezel_max_value`. A red
///    box or toy on the table has the table around it, a cap its housing.
/// Of the displays, the largest (most pixels) is taken; ties go to the
/// topmost, then leftmost. A red object that passes all three — a single
/// flat red face larger than the display, on a dark floor — would be taken
/// for it: there, give the region, or restrict the search to the workspace
/// (`within_workspace`, the pixels whose registered cloud point lies in the
/// run's workspace box).
///
/// It is a pure function of one image (and its registered cloud): the press
/// detector locates the display on each "before" image, so nothing is kept
/// between interactions and a resumed run behaves as an uninterrupted one.

#include <optional>
#include <string>
#include <vector>

#include "engine/core/cloud.h"
#include "engine/core/image.h"
#include "engine/perception/screen_detector.h"
#include "engine/perception/workspace.h"

namespace affmap::engine::perception {

/// One red or green region of `min_area` pixels or more, and how it fared.
struct ScreenCandidate {
  ScreenState colour = ScreenState::unknown;
  /// Bounding box of its pixels.
  ScreenRegion box;
  /// Its pixels.
  int area = 0;
  /// IoU with its quadrilateral (0 when its outline has no 4 corners), the
  /// aspect of its minimum-area rectangle, the dark fraction of its bezel ring.
  float quad_fill = 0, aspect = 0, bezel = 0;
  /// Why it is not the display; empty when it passes every test.
  std::string rejected;
};

struct ScreenLocation {
  /// The display's bounding box (read it with read_screen()); absent when
  /// no candidate passes.
  std::optional<ScreenRegion> region;
  /// Its colour when found.
  ScreenState colour = ScreenState::unknown;
  /// Every candidate, largest first.
  std::vector<ScreenCandidate> candidates;
  /// When not found: why, for a person ("no red or green region of 300
  /// pixels or more (the largest has 41)", or each candidate's rejection).
  std::string why_not;
};

/// Locates the status display in `image` (options.locate's rule; the colour
/// classes of `options`).
/// @param registered the cloud registered with the image (same width ×
///        height, row-major), needed when options.locate.within_workspace
/// @param workspace the box the registered points must lie in (with
///        within_workspace)
/// @throw affmap::Error when the options are invalid, the image is empty or
///        inconsistent, or within_workspace is asked for without an organised
///        cloud of the image's size or without a box
ScreenLocation locate_screen(const core::Image& image, const ScreenOptions& options,
                             const core::Cloud* registered = nullptr, const WorkspaceBox* workspace = nullptr);

/// "red 3421 px at x 92, y 80, 99x46 (quadrilateral 0.97, aspect 2.1, bezel 0.99)".
std::string describe(const ScreenCandidate& candidate);

}  // namespace affmap::engine::perception
