#pragma once
// Shared helpers of the consistency tests: seeded episodes of the balloon model with process noise,
// observed from a fixed base, and the NEES of a filter over them.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/scene.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/model/rng.hpp"

namespace bc::testing {

// The 95 % two-sided band of the mean of `runs` NEES values of `dof` degrees of freedom: chi^2 of
// runs * dof degrees divided by runs, its quantiles by Wilson and Hilferty's cube-root normal
// approximation (accurate to about 1e-3 relative at these sizes).
struct Band {
  double lo, hi;
};
inline Band nees_band(int dof, int runs) {
  const double k = static_cast<double>(dof) * runs;
  const double c = 2.0 / (9.0 * k);
  auto q = [&](double zq) { return k * std::pow(1.0 - c + zq * std::sqrt(c), 3.0) / runs; };
  return {q(-1.959964), q(1.959964)};
}

// A start as the engine draws it (`start: random`): position uniform in [0.5, size - 0.5],
// rejecting points within 0.6 m of an obstacle centre or 1.0 m of the base; velocity N(0, 0.2^2).
inline Vec4 random_start(const Scene& s, Rng& rng) {
  for (;;) {
    const Vec2 p(rng.uniform(0.5, s.world_size.x() - 0.5), rng.uniform(0.5, s.world_size.y() - 0.5));
    bool ok = (p - s.robot.base).norm() >= 1.0;
    for (const Rect& o : s.obstacles) ok = ok && (p - o.center).norm() >= 0.6;
    if (ok) return Vec4(p.x(), p.y(), rng.normal(0.0, 0.2), rng.normal(0.0, 0.2));
  }
}

struct NeesSummary {
  double mean = 0.0;              // over all runs and ticks
  double mean_contact_runs = 0.0; // over the runs in which the truth touched something
  double mean_free_runs = 0.0;    // over the others
  int runs = 0, contact_runs = 0;
  double ticks_in_band = 0.0;     // share of ticks whose mean over the runs lies in the 95 % band
  std::vector<double> per_tick;   // mean over the runs at each tick
  int rejected = 0, repairs = 0, reinits = 0;
  // The NIS of every update of an initialised filter (accepted or gated), averaged: of a consistent
  // filter it has the measurement's dof as mean (4 for the whole state, 2 for the position).
  double nis_mean = 0.0;
  int nis_count = 0;
};

// Whether the filter computed an NIS in this tick's update: it was initialised before the tick and
// did not re-initialise in it, and the observation was finite.
inline bool nis_computed(const UpdateResult& r, bool was_initialized, int reinits_before,
                         const BalloonEkf& ekf) {
  return was_initialized && ekf.stats().reinits == reinits_before &&
         (r.outcome == UpdateOutcome::kAccepted || r.outcome == UpdateOutcome::kRejectedGate);
}

// NEES of z (4 dims) or of [z, phi] (5 dims, augmented filter) for one episode.
inline double nees(const BalloonEkf& ekf, const Vec4& z, double phi) {
  if (ekf.settings().augment_phi) {
    Vec5 e;
    e << z - ekf.z(), phi - ekf.phi();
    return e.dot(ekf.cov5().ldlt().solve(e));
  }
  const Vec4 e = z - ekf.z();
  return e.dot(ekf.Sigma().ldlt().solve(e));
}

// How the 5-dim (augmented) runs pair the true phi with the told one.
enum class PhiDraw {
  kFromPrior,  // told = the scene's phi, truth ~ N(told, (phi_noise told)^2): the filter's own prior
  kAsWorld,    // truth = the scene's phi, told ~ N(truth, (phi_noise truth)^2), as the World draws it
};

// `runs` episodes of the model itself at the true phi, plus process noise N(0, Q) each tick,
// observed from the scene's base with sigma = noise |p_base - p| at the truth (for
// settings.measurement kPosition, the velocities NaN as a position-only sensor gives them). With
// settings.turbulence > 0 the truth also gets the engine's gusts: a velocity kick
// N(0, turbulence^2 dt) per axis before each step (engine/world.cpp), which the step carries into the
// position. A 4-dim filter is
// told the true phi (the model is exact); an augmented one gets phi as `draw` says.
inline NeesSummary model_truth_nees(const Scene& scene, const WindField& field, EkfSettings settings,
                                    int runs, std::uint64_t seed0 = 1000,
                                    PhiDraw draw = PhiDraw::kFromPrior) {
  const BalloonModel g(field, make_balloon_map(scene), scene.dt);
  const int T = scene.ticks();
  const Vec2 base = scene.robot.base;
  settings.observation_noise = scene.observation_noise;
  settings.phi_noise = scene.wind.phi_noise;
  BalloonEkf ekf(g, settings);
  NeesSummary out;
  out.per_tick.assign(T, 0.0);
  double sum_c = 0.0, sum_f = 0.0, sum_nis = 0.0;
  int n_c = 0, n_f = 0;
  for (int run = 0; run < runs; ++run) {
    const std::uint64_t seed = seed0 + run;
    Rng start(seed, Stream::kStart), obs(seed, Stream::kObservation), proc(seed, Stream::kTurbulence),
        told(seed, Stream::kPhiTold);
    const double phi0 = scene.wind.phi, sd = scene.wind.phi_noise * std::abs(phi0);
    double phi = phi0, phi_told = phi0;
    if (settings.augment_phi) (draw == PhiDraw::kFromPrior ? phi : phi_told) = phi0 + told.normal(0.0, sd);
    ekf.reset(phi_told);
    Vec4 z = random_start(scene, start);
    bool touched = false;
    std::vector<double> e(T);
    for (int t = 0; t < T; ++t) {
      if (t > 0) {
        if (settings.turbulence > 0.0) {
          const double kick = settings.turbulence * std::sqrt(scene.dt);
          z[2] += kick * proc.normal();
          z[3] += kick * proc.normal();
        }
        BalloonContacts c;
        z = g.step(z, phi, &c);
        touched = touched || c.any();
        z += Vec4(std::sqrt(settings.q_pos) * proc.normal(), std::sqrt(settings.q_pos) * proc.normal(),
                  std::sqrt(settings.q_vel) * proc.normal(), std::sqrt(settings.q_vel) * proc.normal());
      }
      const double s = scene.observation_noise * (base - z.head<2>()).norm();
      Vec4 o = z;
      for (int k = 0; k < 4; ++k) o[k] += s * obs.normal();  // four draws either way: same positions
      if (settings.measurement == Measurement::kPosition) {
        o.tail<2>().setConstant(std::numeric_limits<double>::quiet_NaN());
      }
      const bool was_initialized = ekf.initialized();
      const int reinits_before = ekf.stats().reinits;
      const UpdateResult r = ekf.step(o, base);
      if (nis_computed(r, was_initialized, reinits_before, ekf)) {
        sum_nis += r.nis;
        ++out.nis_count;
      }
      e[t] = nees(ekf, z, phi);
      out.per_tick[t] += e[t] / runs;
    }
    double m = 0.0;
    for (double v : e) m += v / T;
    out.mean += m / runs;
    (touched ? sum_c : sum_f) += m;
    (touched ? n_c : n_f) += 1;
    const EkfStats st = ekf.stats();
    out.rejected += st.kalman.rejected();
    out.repairs += st.kalman.repairs;
    out.reinits += st.reinits;
  }
  out.runs = runs;
  out.nis_mean = out.nis_count ? sum_nis / out.nis_count : 0.0;
  out.contact_runs = n_c;
  out.mean_contact_runs = n_c ? sum_c / n_c : 0.0;
  out.mean_free_runs = n_f ? sum_f / n_f : 0.0;
  const Band b = nees_band(settings.augment_phi ? 5 : 4, runs);
  int in = 0;
  for (double v : out.per_tick) in += (v >= b.lo && v <= b.hi) ? 1 : 0;
  out.ticks_in_band = static_cast<double>(in) / T;
  return out;
}

}  // namespace bc::testing
