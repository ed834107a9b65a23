#include "engine/cmm/split.h"

#include <limits>
#include <numeric>

#include <Eigen/Core>

#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

Eigen::MatrixXd pairwise_squared_distances(const std::vector<const core::Feature*>& points) {
  const auto n = static_cast<Eigen::Index>(points.size());
  const Eigen::Index p = points.front()->size();
  Eigen::MatrixXd x(p, n);
  for (Eigen::Index i = 0; i < n; ++i) x.col(i) = points[static_cast<std::size_t>(i)]->cast<double>();
  Eigen::MatrixXd d(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) d(i, j) = (x.col(i) - x.col(j)).squaredNorm();
  }
  return d;
}

}  // namespace

std::optional<Groups> split_by_nearest_neighbours(const std::vector<const core::Feature*>& points) {
  AFFMAP_CHECK(points.size() >= 2);
  const std::size_t n = points.size();
  const Eigen::MatrixXd d = pairwise_squared_distances(points);

  DisjointSets sets(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t nearest = i;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) {
      const double dij = d(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      if (j != i && dij < best) {
        best = dij;
        nearest = j;
      }
    }
    sets.unite(i, nearest);
  }

  // Groups in order of their lowest position (the root is the lowest).
  std::vector<std::vector<std::size_t>> groups;
  std::vector<std::size_t> group_of_root(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t root = sets.find(i);
    if (group_of_root[root] == n) {
      group_of_root[root] = groups.size();
      groups.emplace_back();
    }
    groups[group_of_root[root]].push_back(i);
  }
  if (groups.size() < 2) return std::nullopt;

  // Single-linkage distances between groups, merged down to two.
  const std::size_t g = groups.size();
  Eigen::MatrixXd link = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(g),
                                                   static_cast<Eigen::Index>(g),
                                                   std::numeric_limits<double>::infinity());
  for (std::size_t a = 0; a < g; ++a) {
    for (std::size_t b = a + 1; b < g; ++b) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i : groups[a]) {
        for (std::size_t j : groups[b]) {
          best = std::min(best, d(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
        }
      }
      link(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) = best;
      link(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(a)) = best;
    }
  }
  std::vector<bool> alive(g, true);
  std::vector<std::size_t> merged_into(g);
  std::iota(merged_into.begin(), merged_into.end(), 0);
  for (std::size_t remaining = g; remaining > 2; --remaining) {
    std::size_t best_a = 0, best_b = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < g; ++a) {
      if (!alive[a]) continue;
      for (std::size_t b = a + 1; b < g; ++b) {
        const double l = link(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
        if (alive[b] && l < best) {
          best = l;
          best_a = a;
          best_b = b;
        }
      }
    }
    // b joins a (a < b keeps the lowest position first).
    alive[best_b] = false;
    merged_into[best_b] = best_a;
    for (std::size_t c = 0; c < g; ++c) {
      const auto ia = static_cast<Eigen::Index>(best_a), ib = static_cast<Eigen::Index>(best_b),
                 ic = static_cast<Eigen::Index>(c);
      link(ia, ic) = link(ic, ia) = std::min(link(ia, ic), link(ib, ic));
    }
    link(static_cast<Eigen::Index>(best_a), static_cast<Eigen::Index>(best_a)) =
        std::numeric_limits<double>::infinity();
  }

  auto resolve = [&](std::size_t group) {
    while (merged_into[group] != group) group = merged_into[group];
    return group;
  };
  const std::size_t first = resolve(group_of_root[sets.find(0)]);
  Groups result;
  for (std::size_t i = 0; i < n; ++i) {
    (resolve(group_of_root[sets.find(i)]) == first ? result.first : result.second).push_back(i);
  }
  AFFMAP_CHECK(!result.first.empty() && !result.second.empty());
  return result;
}

}  // namespace affmap::engine::cmm
