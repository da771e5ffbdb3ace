#pragma once
// Inputs shared by the benchmarks: the paper's scene, the robot's balloon model of it, and a belief
// of the kind the ekf-pf planner holds at its first tick, all deterministic (fixed seeds), so that
// two runs time the same work.
#include <cmath>
#include <cstdint>

#include "engine/scene.hpp"
#include "engine/world.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/model/balloon_model.hpp"
#include "planning/model/rng.hpp"

namespace bc::bench {

inline BalloonModel paper_model(const Scene& scene) {
  return BalloonModel(make_wind_field(scene), make_balloon_map(scene), scene.dt);
}

// The EKF settings the filtering planners use for a scene (planning/planners/planners.cpp).
inline EkfSettings planner_ekf_settings(const Scene& scene) {
  EkfSettings s;
  s.turbulence = scene.wind.turbulence;
  s.observation_noise = scene.observation_noise;
  s.phi_noise = scene.wind.phi_noise;
  return s;
}

// o = z + N(0, sigma^2 I4), sigma = noise * |p_base - p|: the world's observation model.
inline Vec4 observe(const Vec4& z, const Vec2& p_base, double noise, Rng& rng) {
  const double sigma = noise * (z.head<2>() - p_base).norm();
  Vec4 o;
  for (int k = 0; k < 4; ++k) o[k] = z[k] + sigma * rng.normal();
  return o;
}

// The joint belief [z, phi] after the first observation of episode `seed` of the scene: the belief
// the ekf-pf planner predicts the goal from at tick 0, T ticks ahead.
struct Belief {
  Vec5 mean;
  Mat5 cov;
};
inline Belief first_belief(const Scene& scene, std::uint64_t seed) {
  const Vec2 p_base = scene.robot.base;
  Rng rng(seed, Stream::kObservation);
  BalloonEkf ekf(paper_model(scene), planner_ekf_settings(scene));
  ekf.reset(scene.wind.phi);
  ekf.step(observe(draw_balloon_start(scene, seed), p_base, scene.observation_noise, rng), p_base);
  return Belief{ekf.mean5(), ekf.cov5()};
}

}  // namespace bc::bench
