#pragma once
// What the robot knows of the map (the paper's M) for its model of the balloon: the world rectangle
// with walls on its borders and the obstacle rectangles the balloon bounces off, whose centres are
// also the wind's dispersion sources (planning/model/wind_field.hpp).
#include <vector>

#include "planning/model/types.hpp"

namespace bc {

struct BalloonMap {
  Vec2 world_size = Vec2(6.0, 6.0);  // m; origin at the bottom-left corner, walls around
  std::vector<Rect> obstacles;       // axis-aligned rectangles; the wind disperses from their centres
  double balloon_radius = 0.125;     // m
  double restitution = 0.5;          // of the balloon's contacts with obstacles and walls; no friction
  bool collide_obstacles = true;     // whether the balloon meets the obstacles at all (they disperse anyway)
  bool collide_walls = true;         // whether the balloon meets the walls at all
};

}  // namespace bc
