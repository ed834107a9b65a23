#include "engine/explore/metrics.h"

#include "engine/core/error.h"

namespace affmap::engine::explore {

Quality soft_quality(const Eigen::VectorXd& probability, const std::vector<bool>& truth) {
  AFFMAP_CHECK(static_cast<std::size_t>(probability.size()) == truth.size());
  Quality q;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double p = probability[static_cast<Eigen::Index>(i)];
    if (truth[i]) {
      q.counts.tp += p;
      q.counts.fn += 1.0 - p;
    } else {
      q.counts.fp += p;
      q.counts.tn += 1.0 - p;
    }
  }
  const SoftCounts& c = q.counts;
  if (c.tp + c.fp > 0) q.precision = c.tp / (c.tp + c.fp);
  const bool has_positives = c.tp + c.fn > 0, has_negatives = c.tn + c.fp > 0;
  if (has_positives) q.recall = c.tp / (c.tp + c.fn);
  if (has_positives && has_negatives) {
    q.balanced_accuracy = 0.5 * (c.tp / (c.tp + c.fn) + c.tn / (c.tn + c.fp));
  }
  return q;
}

std::vector<bool> segment_truth(const core::Segmentation& segmentation,
                                const std::vector<std::uint8_t>& point_truth) {
  std::vector<bool> truth;
  truth.reserve(segmentation.segments.size());
  for (const core::Segment& s : segmentation.segments) {
    std::size_t yes = 0;
    for (std::uint32_t i : s.point_indices) {
      if (i >= point_truth.size()) {
        throw Error("ground truth has " + std::to_string(point_truth.size()) +
                    " points but segment " + std::to_string(s.id) + " uses point " +
                    std::to_string(i));
      }
      yes += point_truth[i] != 0 ? 1 : 0;
    }
    truth.push_back(2 * yes > s.point_indices.size());
  }
  return truth;
}

}  // namespace affmap::engine::explore
