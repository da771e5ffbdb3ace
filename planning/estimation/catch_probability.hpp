#pragma once
// The planner's forecast of its own outcome: the probability that the episode ends in a catch,
// d(T) = |FK_E(x(T)) - p_balloon(T)| <= catch_radius (the paper's success rule), from the predictor's
// particles at T against the end effector's planned position at T (docs/method.md, "How likely is
// a catch").
//
// The miss at T is modelled as m = s (p_i - e_T) + sqrt(1 - s^2) sigma_T w, for a particle p_i of the
// balloon's predicted position at T, e_T the planned end effector at T and w ~ N(0, I2):
//   s = exp(-tau / follow_time), tau the time left: the share of today's predicted offset that is
//     still missed at T. The robot plans again every tick and follows the goal as the prediction
//     sharpens, so an offset seen seconds before T is corrected, one seen in the last tenths is not.
//   sigma_T = miss_scale * noise * e_T: the terminal miss once the goal is known, as large as one
//     observation's noise at the arm's extension at T (the observation noise grows with the base's
//     distance to the balloon, and at the catch that distance is the arm's extension). e_T is the
//     plan's extension at T, e, where it will hold: e_T = s e + (1 - s) max(e, reach_bound). A plan
//     ending with the arm folded far from T is no promise (the last second's corrections end it at
//     the cost's bound on the extension, reach_max), one ending beyond the bound is (the base cannot
//     get closer: a wall, an obstacle, no time).
// The particles' own spread carries the rest of the terminal uncertainty, so the fresh part shrinks
// to sqrt(1 - s^2) sigma_T as s -> 1. Then
//   p_catch = (1/N) sum_i P(|s (p_i - e_T) + sqrt(1 - s^2) sigma_T w| <= r),
// each term a Rice (noncentral chi, 2 dof) distribution function. Eigen only, no allocation.
#include <vector>

#include "planning/model/types.hpp"

namespace bc {

struct CatchProbabilitySettings {
  double follow_time = 0.5;   // s: time constant of the share of a predicted offset still missed at T
  double miss_scale = 1.0;    // sigma_T in units of one observation's noise at the planned extension at T
  double min_sigma = 0.01;    // m: floor on sigma_T (a sensor without noise still misses by the tracking)
};

// P(|m + e| <= radius) for |m| = offset and e ~ N(0, sigma^2 I2): the Rice distribution function at
// `radius`, by its Poisson mixture of chi-square distribution functions (exact to about 1e-12), and
// a normal approximation where the mixture would need thousands of terms (radius / sigma > 20).
// sigma = 0 gives the indicator offset <= radius.
double disc_probability(double offset, double radius, double sigma);

class CatchProbability {
 public:
  explicit CatchProbability(const CatchProbabilitySettings& settings = {}) : settings_(settings) {}
  const CatchProbabilitySettings& settings() const { return settings_; }

  // The share s of a predicted offset still missed at T with `seconds_left` to go.
  double persistence(double seconds_left) const;
  // p_catch for the particles' positions at T, the planned end effector e_T at T, the catch radius,
  // the time left and sigma_T (terminal_sigma). NaN if an input is not finite or there are no
  // particles.
  double operator()(const std::vector<Vec2>& particles, const Vec2& ee_T, double radius, double seconds_left,
                    double sigma_T) const;
  // sigma_T for the scene's observation noise (a fraction of the distance), the plan's arm extension
  // at T, the cost's bound on it (0: none) and the time left.
  double terminal_sigma(double observation_noise, double extension, double reach_bound, double seconds_left) const;

 private:
  static constexpr int kTable = 64;  // intervals of the per-call table of disc_probability over the offset
  CatchProbabilitySettings settings_;
};

}  // namespace bc
