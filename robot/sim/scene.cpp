#include "robot/sim/scene.h"

#include "engine/core/error.h"

namespace affmap::robot::sim {

std::string_view to_string(ResetPolicy policy) {
  switch (policy) {
    case ResetPolicy::random_free: return "random_free";
    case ResetPolicy::leave: return "leave";
  }
  return "random_free";
}

int Scene::find(std::string_view object_name) const {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].name == object_name) return static_cast<int>(i);
  }
  return -1;
}

bool Scene::rests_on(int above, int below) const {
  for (int s = objects[above].support, hops = 0; s >= 0 && hops < 64;
       s = objects[s].support, ++hops) {
    if (s == below) return true;
  }
  return false;
}

std::vector<int> Scene::riders(int i) const {
  std::vector<int> out;
  for (std::size_t j = 0; j < objects.size(); ++j) {
    if (static_cast<int>(j) != i && !objects[j].fixed && rests_on(static_cast<int>(j), i)) {
      out.push_back(static_cast<int>(j));
    }
  }
  return out;
}

void Scene::check_no_overlap(float tolerance) const {
  for (std::size_t a = 0; a < objects.size(); ++a) {
    for (std::size_t b = a + 1; b < objects.size(); ++b) {
      const auto ia = static_cast<int>(a);
      const auto ib = static_cast<int>(b);
      if (rests_on(ia, ib) || rests_on(ib, ia)) continue;
      if (!objects[a].world_box().intersects(objects[b].world_box())) continue;
      for (std::size_t pa = 0; pa < objects[a].parts.size(); ++pa) {
        for (std::size_t pb = 0; pb < objects[b].parts.size(); ++pb) {
          const auto common =
              objects[a].part_world_box(pa).intersection(objects[b].part_world_box(pb));
          if (!common.isEmpty() && (common.sizes().array() > tolerance).all()) {
            throw Error("objects \"" + objects[a].name + "\" and \"" + objects[b].name +
                        "\" overlap (part " + std::to_string(pa) + " of \"" + objects[a].name +
                        "\" and part " + std::to_string(pb) + " of \"" + objects[b].name +
                        "\"); move one of them or declare \"on\"");
          }
        }
      }
    }
  }
}

}  // namespace affmap::robot::sim
