#include "engine/scene.hpp"

#include <cmath>

namespace bc {

int Scene::ticks() const { return static_cast<int>(std::lround(duration / dt)); }

Scene paper_scene() {
  Scene s;
  s.name = "paper";
  for (const Vec2& c : {Vec2(2.0, 2.0), Vec2(4.0, 2.0), Vec2(2.0, 4.0), Vec2(4.0, 4.0)}) {
    s.obstacles.push_back(Rect{c, Vec2(0.4, 0.4)});
  }
  return s;
}

WindField make_wind_field(const Scene& scene) {
  WindField f;
  f.center = scene.wind.center;
  f.w_circular = scene.wind.w_circular;
  f.w_central = scene.wind.w_central;
  f.w_obstacles = scene.wind.w_obstacles;
  f.friction = scene.wind.friction;
  f.friction_law = scene.wind.friction_law;
  f.softening = scene.wind.softening;
  return f;
}

BalloonMap make_balloon_map(const Scene& scene) {
  BalloonMap m;
  m.world_size = scene.world_size;
  m.obstacles = scene.obstacles;
  m.balloon_radius = scene.balloon.radius;
  m.restitution = scene.balloon.restitution;
  m.collide_obstacles = scene.contacts.balloon_obstacle;
  m.collide_walls = scene.contacts.balloon_wall;
  return m;
}

}  // namespace bc
