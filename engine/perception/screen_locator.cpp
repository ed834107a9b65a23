#include "engine/perception/screen_locator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.h"
#include "engine/perception/internal/screen_pixels.h"

namespace affmap::engine::perception {
namespace {

std::string fixed(double v, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

/// 255 where a pixel may belong to the display: everywhere, or (within the
/// workspace) where the registered point lies in the box.
cv::Mat allowed_pixels(const core::Image& image, const ScreenLocatorOptions& o, const core::Cloud* registered,
                       const WorkspaceBox* workspace) {
  cv::Mat allowed(image.height, image.width, CV_8U, cv::Scalar(255));
  if (!o.within_workspace) return allowed;
  if (!workspace) throw Error("screen locator: locate.within_workspace needs the run's workspace box");
  if (!registered || !registered->organised() || registered->width != static_cast<std::uint32_t>(image.width) ||
      registered->height != static_cast<std::uint32_t>(image.height) ||
      registered->size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    throw Error("screen locator: locate.within_workspace needs an organised cloud registered with the " +
                std::to_string(image.width) + "x" + std::to_string(image.height) + " image, got " +
                (registered ? std::to_string(registered->width) + "x" + std::to_string(registered->height)
                            : std::string("none")));
  }
  for (int v = 0; v < image.height; ++v) {
    std::uint8_t* row = allowed.ptr<std::uint8_t>(v);
    for (int u = 0; u < image.width; ++u) {
      const core::Point& p = registered->points[static_cast<std::size_t>(v) * image.width + u];
      if (!workspace->contains(p)) row[u] = 0;
    }
  }
  return allowed;
}

/// The 4 corners of `hull` (convex, image pixels): Douglas–Peucker with a
/// tolerance grown from 0.5 % to 15 % of the perimeter until at most 4
/// remain; empty when that is not exactly 4.
std::vector<cv::Point> quadrilateral(const std::vector<cv::Point>& hull) {
  std::vector<cv::Point> corners;
  if (hull.size() < 4) return corners;
  const double perimeter = cv::arcLength(hull, true);
  for (int step = 1; step <= 30; ++step) {
    cv::approxPolyDP(hull, corners, 0.005 * step * perimeter, true);
    if (corners.size() <= 4) break;
  }
  if (corners.size() != 4) corners.clear();
  return corners;
}

/// Fraction of the ring around `polygon` (image pixels, convex) that is
/// dark in `rgb` (HSV value, the largest channel, ≤ max_value).
float bezel_fraction(const cv::Mat& rgb, const std::vector<cv::Point>& polygon, const cv::Rect& box, int width,
                     float max_value) {
  const cv::Rect outer = cv::Rect(box.x - width - 1, box.y - width - 1, box.width + 2 * width + 2,
                                  box.height + 2 * width + 2) &
                         cv::Rect(0, 0, rgb.cols, rgb.rows);
  std::vector<cv::Point> shifted;
  for (const cv::Point& p : polygon) shifted.push_back(p - outer.tl());
  cv::Mat inside = cv::Mat::zeros(outer.size(), CV_8U), near, far;
  cv::fillConvexPoly(inside, shifted, cv::Scalar(255));
  // The first pixel outside is the display's own (blurred) edge: skipped.
  cv::dilate(inside, near, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::dilate(inside, far, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * width + 1, 2 * width + 1}));
  std::size_t ring = 0, dark = 0;
  for (int v = 0; v < outer.height; ++v) {
    for (int u = 0; u < outer.width; ++u) {
      if (!far.at<std::uint8_t>(v, u) || near.at<std::uint8_t>(v, u)) continue;
      ++ring;
      const cv::Vec3b& p = rgb.at<cv::Vec3b>(v + outer.y, u + outer.x);
      dark += static_cast<float>(std::max({p[0], p[1], p[2]})) / 255.0f <= max_value;
    }
  }
  return ring ? static_cast<float>(dark) / static_cast<float>(ring) : 0.0f;
}

/// Measures one connected region (pixels of `labels` equal to `label`
/// inside `box`) against the rule and says why it is not the display.
ScreenCandidate examine(const cv::Mat& labels, int label, const cv::Rect& box, int area, ScreenState colour,
                        const cv::Mat& rgb, const ScreenLocatorOptions& o) {
  ScreenCandidate c;
  c.colour = colour;
  c.box = {box.x, box.y, box.width, box.height};
  c.area = area;
  const cv::Mat mask = labels(box) == label;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, box.tl());
  std::vector<cv::Point> points, hull;
  for (const auto& contour : contours) points.insert(points.end(), contour.begin(), contour.end());
  cv::convexHull(points, hull);
  const cv::RotatedRect rect = cv::minAreaRect(hull);
  const float shorter = std::max(1.0f, std::min(rect.size.width, rect.size.height));
  c.aspect = std::max(rect.size.width, rect.size.height) / shorter;
  const std::vector<cv::Point> quad = quadrilateral(hull);
  if (!quad.empty()) {
    cv::Mat filled = cv::Mat::zeros(box.size(), CV_8U);
    std::vector<cv::Point> local;
    for (const cv::Point& p : quad) local.push_back(p - box.tl());
    cv::fillConvexPoly(filled, local, cv::Scalar(255));
    const int both = cv::countNonZero(mask & filled), either = cv::countNonZero(mask | filled);
    c.quad_fill = either ? static_cast<float>(both) / static_cast<float>(either) : 0.0f;
  }
  const int ring = std::max(2, static_cast<int>(std::lround(o.bezel_width * shorter)));
  c.bezel = bezel_fraction(rgb, quad.empty() ? hull : quad, box, ring, o.bezel_max_value);
  if (quad.empty()) {
    c.rejected = "its outline has no four corners";
  } else if (c.quad_fill < o.min_quad_fill) {
    c.rejected = "it fills its quadrilateral " + fixed(c.quad_fill, 2) + " (< " + fixed(o.min_quad_fill, 2) + ")";
  } else if (c.aspect > o.max_aspect) {
    c.rejected = "its aspect " + fixed(c.aspect, 1) + " exceeds " + fixed(o.max_aspect, 1);
  } else if (o.min_bezel_fraction > 0.0f && c.bezel < o.min_bezel_fraction) {
    c.rejected = "no dark bezel around it (" + fixed(c.bezel, 2) + " of its ring dark, < " +
                 fixed(o.min_bezel_fraction, 2) + ")";
  }
  return c;
}

/// `rgb` median-filtered into a new buffer (never the caller's pixels), or
/// `rgb` itself when the aperture is 1.
cv::Mat median_filtered(const cv::Mat& rgb, int aperture) {
  if (aperture <= 1) return rgb;
  cv::Mat filtered;
  cv::medianBlur(rgb, filtered, aperture);
  return filtered;
}

/// 255 where an allowed pixel of `rgb` is red (green), as read_screen()
/// classes pixels. 8-bit all through: a float copy of a whole 512 × 424
/// image costs more than everything else here.
void colour_masks(const cv::Mat& rgb, const cv::Mat& allowed, const ScreenOptions& options, cv::Mat* red,
                  cv::Mat* green) {
  *red = cv::Mat::zeros(rgb.size(), CV_8U);
  *green = cv::Mat::zeros(rgb.size(), CV_8U);
  for (int v = 0; v < rgb.rows; ++v) {
    const std::uint8_t* row = rgb.ptr<std::uint8_t>(v);
    const std::uint8_t* ok = allowed.ptr<std::uint8_t>(v);
    std::uint8_t* r = red->ptr<std::uint8_t>(v);
    std::uint8_t* g = green->ptr<std::uint8_t>(v);
    for (int u = 0; u < rgb.cols; ++u) {
      if (!ok[u]) continue;
      const ScreenState s = internal::pixel_class(internal::hsv_of(row + 3 * u), options);
      r[u] = s == ScreenState::red ? 255 : 0;
      g[u] = s == ScreenState::green ? 255 : 0;
    }
  }
}

/// Why none of `candidates` (largest first) is the display.
std::string why_not(const std::vector<ScreenCandidate>& candidates, int largest, const ScreenLocatorOptions& o) {
  const std::string where = o.within_workspace ? " inside the workspace" : "";
  if (candidates.empty()) {
    return "no red or green region of " + std::to_string(o.min_area) + " pixels or more" + where +
           (largest ? " (the largest has " + std::to_string(largest) + ")" : "");
  }
  std::string out = std::to_string(candidates.size()) + " red or green region" + (candidates.size() > 1 ? "s" : "") +
                    where + ", none a display:";
  constexpr std::size_t kShown = 3;
  for (std::size_t i = 0; i < std::min(kShown, candidates.size()); ++i) {
    out += (i ? "; " : " ") + describe(candidates[i]) + ": " + candidates[i].rejected;
  }
  if (candidates.size() > kShown) out += "; ...";
  return out;
}

}  // namespace

std::string describe(const ScreenCandidate& c) {
  return std::string(to_string(c.colour)) + " " + std::to_string(c.area) + " px at x " + std::to_string(c.box.x) +
         ", y " + std::to_string(c.box.y) + ", " + std::to_string(c.box.width) + "x" + std::to_string(c.box.height) +
         " (quadrilateral " + fixed(c.quad_fill, 2) + ", aspect " + fixed(c.aspect, 1) + ", bezel " +
         fixed(c.bezel, 2) + ")";
}

ScreenLocation locate_screen(const core::Image& image, const ScreenOptions& options, const core::Cloud* registered,
                             const WorkspaceBox* workspace) {
  options.validate();
  if (image.empty() || image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw Error("screen locator needs an RGB image, got an empty or inconsistent one");
  }
  const ScreenLocatorOptions& o = options.locate;
  const cv::Mat allowed = allowed_pixels(image, o, registered, workspace);
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  const cv::Mat filtered = median_filtered(rgb, options.median_aperture);
  cv::Mat red, green;
  colour_masks(filtered, allowed, options, &red, &green);
  ScreenLocation out;
  int largest = 0;
  for (const auto& [mask, colour] : {std::pair{red, ScreenState::red}, std::pair{green, ScreenState::green}}) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    for (int label = 1; label < n; ++label) {
      const int area = stats.at<int>(label, cv::CC_STAT_AREA);
      largest = std::max(largest, area);
      if (area < o.min_area) continue;
      const cv::Rect box(stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
                         stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT));
      out.candidates.push_back(examine(labels, label, box, area, colour, filtered, o));
    }
  }
  std::sort(out.candidates.begin(), out.candidates.end(), [](const ScreenCandidate& a, const ScreenCandidate& b) {
    return std::make_tuple(-a.area, a.box.y, a.box.x, a.colour) < std::make_tuple(-b.area, b.box.y, b.box.x, b.colour);
  });
  for (const ScreenCandidate& c : out.candidates) {
    if (!c.rejected.empty()) continue;
    out.region = c.box;
    out.colour = c.colour;
    return out;
  }
  out.why_not = why_not(out.candidates, largest, o);
  return out;
}

}  // namespace affmap::engine::perception
