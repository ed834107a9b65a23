#include "engine/cmm/component.h"

#include <utility>

#include "engine/core/error.h"

namespace affmap::engine::cmm {

Component make_component(core::Label label, std::vector<std::size_t> members,
                         const std::vector<core::Feature>& features, const CovarianceRule& rule) {
  AFFMAP_CHECK(!members.empty());
  std::vector<const core::Feature*> points;
  points.reserve(members.size());
  for (std::size_t index : members) {
    AFFMAP_CHECK(index < features.size());
    points.push_back(&features[index]);
  }
  Component component;
  component.label = label;
  component.gaussian = Gaussian::estimate(points, rule);
  component.members = std::move(members);
  return component;
}

Component make_component(core::Label label, std::vector<std::size_t> members,
                         const std::vector<core::Feature>& features, double initial_variance) {
  return make_component(label, std::move(members), features,
                        CovarianceRule::paper(initial_variance));
}

}  // namespace affmap::engine::cmm
