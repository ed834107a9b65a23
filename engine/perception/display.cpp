#include "engine/perception/display.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.h"
#include "engine/perception/supervoxels.h"

namespace affmap::engine::perception {
namespace {

core::Rgb dimmed(const core::Point& p) {
  return {static_cast<std::uint8_t>(p.r / 3), static_cast<std::uint8_t>(p.g / 3),
          static_cast<std::uint8_t>(p.b / 3)};
}

std::vector<std::int32_t> checked_ids(const core::Cloud& cloud, const core::Segmentation& s) {
  cloud.validate();
  for (const core::Segment& seg : s.segments) {
    for (std::uint32_t i : seg.point_indices) {
      if (i >= cloud.size()) {
        throw Error("segment " + std::to_string(seg.id) + " has point index " + std::to_string(i) +
                    " beyond the cloud's " + std::to_string(cloud.size()) + " points");
      }
    }
  }
  return point_segment_ids(s, cloud.size());
}

template <typename ColourOf>
core::Cloud recolour(const core::Cloud& cloud, const core::Segmentation& s, ColourOf colour_of,
                     bool dim_outside) {
  const std::vector<std::int32_t> ids = checked_ids(cloud, s);
  core::Cloud out = cloud;
  out.labels.assign(cloud.size(), 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    core::Rgb c{0, 0, 0};
    if (ids[i] >= 0) {
      c = colour_of(static_cast<std::uint32_t>(ids[i]));
      out.labels[i] = static_cast<std::uint32_t>(ids[i]) + 1;
    } else if (dim_outside) {
      c = dimmed(cloud.points[i]);
    }
    out.points[i].r = c.r;
    out.points[i].g = c.g;
    out.points[i].b = c.b;
  }
  return out;
}

}  // namespace

core::Rgb weight_colour(float w) {
  w = std::clamp(w, 0.0f, 1.0f);
  // blue (0) → white (0.5) → red (1)
  const float r = std::clamp(2.0f * w - 0.5f, 0.0f, 1.0f) * 2.0f;
  const float g = 1.0f - std::abs(2.0f * w - 1.0f);
  const float b = std::clamp(1.5f - 2.0f * w, 0.0f, 1.0f) * 2.0f;
  auto byte = [](float v) { return static_cast<std::uint8_t>(std::lround(255.0f * std::min(v, 1.0f))); };
  return {byte(r), byte(g), byte(b)};
}

core::Rgb segment_colour(std::uint32_t id) {
  const double hue = std::fmod(0.1 + 0.6180339887 * id, 1.0) * 6.0;
  const double s = 0.75, v = 0.55 + 0.4 * ((id * 7919u) % 5) / 4.0;
  const int sector = static_cast<int>(hue);
  const double f = hue - sector, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    case 5: r = v, g = p, b = q; break;
    default: break;
  }
  auto byte = [](double x) { return static_cast<std::uint8_t>(std::lround(255.0 * x)); };
  return {byte(r), byte(g), byte(b)};
}

core::Cloud colour_by_segment(const core::Cloud& cloud, const core::Segmentation& segmentation) {
  return recolour(cloud, segmentation, segment_colour, false);
}

core::Cloud colour_by_weight(const core::Cloud& cloud, const core::Segmentation& segmentation,
                             const Eigen::VectorXf& weights) {
  if (static_cast<std::size_t>(weights.size()) != segmentation.segments.size()) {
    throw Error("map has " + std::to_string(weights.size()) + " values for " +
                std::to_string(segmentation.segments.size()) + " supervoxels");
  }
  return recolour(cloud, segmentation, [&](std::uint32_t id) { return weight_colour(weights[id]); }, true);
}

core::Cloud colour_by_map(const core::Cloud& cloud, const core::Segmentation& segmentation,
                          const AffordancesMap& map) {
  if (map.colours.size() != segmentation.segments.size()) {
    throw Error("affordances map has " + std::to_string(map.colours.size()) + " colours for " +
                std::to_string(segmentation.segments.size()) + " supervoxels");
  }
  return recolour(cloud, segmentation, [&](std::uint32_t id) { return map.colours[id]; }, true);
}

core::Image top_view(const core::Cloud& cloud, float pixel_size) {
  if (!(pixel_size > 0.0f && pixel_size <= 1.0f)) {
    throw Error("top view pixel size must be in (0, 1] m, got " + std::to_string(pixel_size));
  }
  float x0 = std::numeric_limits<float>::max(), x1 = -x0, z0 = x0, z1 = -x0;
  for (const core::Point& p : cloud.points) {
    if (!p.valid()) continue;
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), z0 = std::min(z0, p.z), z1 = std::max(z1, p.z);
  }
  if (x0 > x1) throw Error("top view of a cloud without valid points");
  const double w = std::floor((x1 - x0) / pixel_size) + 1, h = std::floor((z1 - z0) / pixel_size) + 1;
  if (w > 8192 || h > 8192) throw Error("top view would be larger than 8192 pixels a side; raise the pixel size");
  core::Image image(static_cast<int>(w), static_cast<int>(h));
  std::vector<float> nearest(static_cast<std::size_t>(w * h), std::numeric_limits<float>::max());
  for (const core::Point& p : cloud.points) {
    if (!p.valid()) continue;
    const int u = static_cast<int>((p.x - x0) / pixel_size);
    const int v = image.height - 1 - static_cast<int>((p.z - z0) / pixel_size);
    float& best = nearest[static_cast<std::size_t>(v) * image.width + u];
    if (p.y >= best) continue;
    best = p.y;
    image.set(u, v, {p.r, p.g, p.b});
  }
  return image;
}

core::Image camera_view(const core::Cloud& coloured, const core::Image* background) {
  if (!coloured.organised()) throw Error("a camera view needs an organised cloud (width × height)");
  const int w = static_cast<int>(coloured.width), h = static_cast<int>(coloured.height);
  const bool behind = background && background->width == w && background->height == h;
  core::Image image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const core::Point& p = coloured.points[static_cast<std::size_t>(y) * w + x];
      if (p.valid()) {
        image.set(x, y, {p.r, p.g, p.b});
      } else if (behind) {
        const core::Rgb c = background->at(x, y);
        image.set(x, y, {static_cast<std::uint8_t>(c.r / 3), static_cast<std::uint8_t>(c.g / 3),
                         static_cast<std::uint8_t>(c.b / 3)});
      }
    }
  }
  return image;
}

core::Image with_legend(const core::Image& view, const std::string& title, const std::vector<LegendEntry>& entries) {
  if (view.empty()) throw Error("a legend needs an image to go under");
  const int strip = 52;
  core::Image out(view.width, view.height + strip);
  std::copy(view.rgb.begin(), view.rgb.end(), out.rgb.begin());
  cv::Mat mat(out.height, out.width, CV_8UC3, out.rgb.data());
  const cv::Scalar text(235, 235, 235);
  const int top = view.height;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double scale = 0.45;
  int baseline = 0;
  const cv::Size title_size = cv::getTextSize(title, font, scale, 1, &baseline);
  cv::putText(mat, title, {8, top + 18}, font, scale, text, 1, cv::LINE_AA);
  const int left = std::min(8 + title_size.width + 16, view.width / 2);
  if (entries.empty()) {
    const int right = view.width - 12, y0 = top + 8, y1 = top + 24;
    for (int x = left; x <= right && right > left; ++x) {
      const core::Rgb c = weight_colour(static_cast<float>(x - left) / static_cast<float>(right - left));
      cv::line(mat, {x, y0}, {x, y1}, cv::Scalar(c.r, c.g, c.b));
    }
    for (const auto& [at, label] : {std::pair<double, const char*>{0.0, "0"}, {0.5, "0.5"}, {1.0, "1"}}) {
      const int x = left + static_cast<int>(at * (right - left));
      const cv::Size size = cv::getTextSize(label, font, scale, 1, &baseline);
      const int tx = std::clamp(x - size.width / 2, 0, view.width - size.width);
      cv::line(mat, {x, y1}, {x, y1 + 4}, text);
      cv::putText(mat, label, {tx, top + 44}, font, scale, text, 1, cv::LINE_AA);
    }
  } else {
    int x = left;
    for (const LegendEntry& e : entries) {
      cv::rectangle(mat, {x, top + 7}, {x + 16, top + 21}, cv::Scalar(e.colour.r, e.colour.g, e.colour.b), cv::FILLED);
      cv::putText(mat, e.name, {x + 22, top + 19}, font, scale, text, 1, cv::LINE_AA);
      x += 22 + cv::getTextSize(e.name, font, scale, 1, &baseline).width + 18;
    }
  }
  return out;
}

void write_png(const std::string& path, const core::Image& image) {
  if (image.empty()) throw Error("cannot write \"" + path + "\": the image is empty");
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  bool ok = false;
  try {
    ok = cv::imwrite(path, bgr);
  } catch (const cv::Exception& e) {
    throw Error("cannot write \"" + path + "\": " + e.what());
  }
  if (!ok) throw Error("cannot write \"" + path + "\" (is the folder writable and the extension .png?)");
}

core::Image read_image(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error("cannot read \"" + path + "\": no such file");
  cv::Mat bgr;
  try {
    bgr = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw Error("cannot read \"" + path + "\": " + e.what());
  }
  if (bgr.empty()) throw Error("cannot read \"" + path + "\" as an image (missing, unreadable or not an image)");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  core::Image image(rgb.cols, rgb.rows);
  for (int y = 0; y < rgb.rows; ++y) {
    std::copy_n(rgb.ptr<std::uint8_t>(y), 3 * rgb.cols, image.rgb.begin() + 3 * static_cast<std::ptrdiff_t>(y) * rgb.cols);
  }
  return image;
}

}  // namespace affmap::engine::perception
