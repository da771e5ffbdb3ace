// EKF consistency: the average NEES over 100 seeded runs lies in the 95 % chi-square band, on the
// balloon model itself (truth at the true phi plus process noise matching Q, observations with the
// distance-dependent noise from a fixed base); the contact remedy keeps it near there on a scene
// with frequent contacts where the push-out Jacobian does not; both measurement models (the whole
// state, the position alone) are consistent, NEES and NIS; and the NEES on the engine's World.
// The measured values are printed ("[ nees ]" lines) and quoted in docs/estimation.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/world.hpp"
#include "estimation/nees.hpp"

namespace bc {
namespace {

using testing::Band;
using testing::model_truth_nees;
using testing::nees_band;
using testing::NeesSummary;
using testing::PhiDraw;

constexpr int kRuns = 100;

void print(const char* what, const NeesSummary& s) {
  std::printf("[ nees     ] %-42s %.3f (contact runs %d: %.3f, others %.3f; ticks in band %.2f;"
              " rejected %d, repairs %d, reinits %d; NIS %.3f over %d updates)\n",
              what, s.mean, s.contact_runs, s.mean_contact_runs, s.mean_free_runs, s.ticks_in_band,
              s.rejected, s.repairs, s.reinits, s.nis_mean, s.nis_count);
}

// Whether a mean NEES lies in the 95 % band of the mean of kRuns runs of `dof` degrees of freedom.
::testing::AssertionResult mean_in_band(double mean, int dof) {
  const Band b = nees_band(dof, kRuns);
  if (mean >= b.lo && mean <= b.hi) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "mean NEES " << mean << " outside [" << b.lo << ", " << b.hi << "]";
}

WindField field_with_dispersion(const Scene& scene, double w_obstacles) {
  WindField f = make_wind_field(scene);
  f.w_obstacles = w_obstacles;
  return f;
}

TEST(EkfConsistency, TheBandIsTheChiSquareQuantiles) {
  // chi^2(400) quantiles 0.025 and 0.975 are 346.48 and 457.31; chi^2(500): 439.94 and 563.85
  // (by bisection on the regularised incomplete gamma function).
  const Band b4 = nees_band(4, 100);
  EXPECT_NEAR(b4.lo, 3.4648, 2e-3);
  EXPECT_NEAR(b4.hi, 4.5731, 2e-3);
  const Band b5 = nees_band(5, 100);
  EXPECT_NEAR(b5.lo, 4.3994, 2e-3);
  EXPECT_NEAR(b5.hi, 5.6385, 2e-3);
  // chi^2(200): 162.728 and 241.058 (the closed-form CDF of an even dof, by bisection).
  const Band b2 = nees_band(2, 100);
  EXPECT_NEAR(b2.lo, 1.62728, 2e-3);
  EXPECT_NEAR(b2.hi, 2.41058, 2e-3);
}

TEST(EkfConsistency, TheGatesAreTheChiSquareQuantilesOfProbability999) {
  // 2 dof: P(X > x) = exp(-x / 2); 4 dof: P(X > x) = exp(-x / 2) (1 + x / 2).
  EXPECT_NEAR(kChi2_2dof_999, -2.0 * std::log(1e-3), 1e-4);
  const double x = kChi2_4dof_999;
  EXPECT_NEAR(std::exp(-x / 2.0) * (1.0 + x / 2.0), 1e-3, 3e-8);  // x to 4 decimals: 2.3e-8
  EXPECT_EQ(EkfSettings().kalman.gate_nis, kChi2_4dof_999);
  EXPECT_EQ(EkfSettings().gate_nis_position, kChi2_2dof_999);
}

TEST(EkfConsistency, AverageNeesIsInTheBandWithoutContacts) {
  Scene scene = paper_scene();
  scene.contacts.balloon_obstacle = false;
  scene.contacts.balloon_wall = false;
  const NeesSummary s = model_truth_nees(scene, make_wind_field(scene), EkfSettings(), kRuns);
  print("paper, no contacts", s);
  EXPECT_TRUE(mean_in_band(s.mean, 4));
  EXPECT_EQ(s.contact_runs, 0);
  EXPECT_EQ(s.repairs, 0);
}

TEST(EkfConsistency, AverageNeesIsInTheBandOnThePaperScene) {
  const Scene scene = paper_scene();
  const NeesSummary s = model_truth_nees(scene, make_wind_field(scene), EkfSettings(), kRuns);
  print("paper", s);
  EkfSettings first_order;
  first_order.second_order = false;
  print("paper, first-order prediction",
        model_truth_nees(scene, make_wind_field(scene), first_order, kRuns));
  EXPECT_TRUE(mean_in_band(s.mean, 4));
  EXPECT_GT(s.contact_runs, 10);  // the truth does touch walls and boxes here
  EXPECT_EQ(s.repairs, 0);
}

TEST(EkfConsistency, BothMeasurementModelsAreConsistentOnThePaperScene) {
  // The same truths and observation noise; the position-only filter is given the positions alone
  // (NaN velocities). A consistency check needs the truth drawn from the filter's prior: the start
  // velocity is N(0, 0.2^2) per axis (random_start, as the engine draws it), so the position-only
  // filter is given initial_velocity_std 0.2 for it. The NEES of the 4-dim estimate must be in the
  // 4-dof band, the NIS in the band of the measurement's dof.
  const Scene scene = paper_scene();
  EkfSettings state, position;
  position.measurement = Measurement::kPosition;
  position.initial_velocity_std = 0.2;
  const NeesSummary s = model_truth_nees(scene, make_wind_field(scene), state, kRuns);
  const NeesSummary p = model_truth_nees(scene, make_wind_field(scene), position, kRuns);
  print("paper, measures the state", s);
  print("paper, measures the position (prior 0.2)", p);
  EXPECT_TRUE(mean_in_band(s.mean, 4));
  EXPECT_TRUE(mean_in_band(s.nis_mean, 4));
  EXPECT_TRUE(mean_in_band(p.mean, 4));
  EXPECT_TRUE(mean_in_band(p.nis_mean, 2));
  EXPECT_GT(p.contact_runs, 10);
  EXPECT_EQ(s.repairs + p.repairs, 0);
  // Every tick but each run's first folded in or gated: none rejected as non-finite for its NaNs.
  EXPECT_EQ(p.nis_count, kRuns * (scene.ticks() - 1) - p.reinits);

  // The default prior, 0.5 m/s, is wider than this start's spread: the first ticks' NEES sit below
  // 4 and the mean below the matched prior's (the filter errs on the safe side). Its NIS is still 2
  // on average.
  EkfSettings wide = position;
  wide.initial_velocity_std = EkfSettings().initial_velocity_std;
  const NeesSummary w = model_truth_nees(scene, make_wind_field(scene), wide, kRuns);
  print("paper, measures the position (prior 0.5)", w);
  EXPECT_LT(w.mean, p.mean);
  EXPECT_LE(w.mean, nees_band(4, kRuns).hi);
  EXPECT_TRUE(mean_in_band(w.nis_mean, 2));
}

TEST(EkfConsistency, PositionOnlyUnderTheEnginesGustsTheNeesAndNisStayInTheirBands) {
  // As the 4-dof test under the gusts (contacts off), with the position alone observed and the
  // default velocity prior: the kicks soon outweigh the prior.
  Scene scene = paper_scene();
  scene.contacts.balloon_obstacle = false;
  scene.contacts.balloon_wall = false;
  EkfSettings position;
  position.turbulence = 0.8;
  position.measurement = Measurement::kPosition;
  const NeesSummary p = model_truth_nees(scene, make_wind_field(scene), position, kRuns);
  print("paper + kicks, measures the position", p);
  EXPECT_TRUE(mean_in_band(p.mean, 4));
  EXPECT_TRUE(mean_in_band(p.nis_mean, 2));
  EXPECT_EQ(p.repairs, 0);
}

TEST(EkfConsistency, TheAugmentedFilterIsConsistentInFiveDimensions) {
  // phi drawn from the filter's own prior about phi_told: a 5-dim check of [z, phi].
  const Scene scene = paper_scene();
  EkfSettings settings;
  settings.augment_phi = true;
  const NeesSummary s =
      model_truth_nees(scene, make_wind_field(scene), settings, kRuns, 1000, PhiDraw::kFromPrior);
  print("paper, augmented, phi from the prior", s);
  EXPECT_TRUE(mean_in_band(s.mean, 5));
  // Drawn as the World draws it, the prior's variance (phi_noise |phi_told|)^2 is too small when
  // |phi_told| < |phi|, and phi is learned slowly: reported, not asserted.
  print("paper, augmented, phi as the world draws it",
        model_truth_nees(scene, make_wind_field(scene), settings, kRuns, 1000, PhiDraw::kAsWorld));
}

TEST(EkfConsistency, TheContactRemedyKeepsTheNeesNearTheBandWhereContactsAreFrequent) {
  // Weaker dispersion (w_obstacles 0.5): the truth touches a box or a wall in most runs.
  const Scene scene = paper_scene();
  const WindField f = field_with_dispersion(scene, 0.5);
  EkfSettings remedy, smooth, push_out;
  smooth.contact = ContactCovariance::kSmooth;
  push_out.contact = ContactCovariance::kPushOut;
  const NeesSummary r = model_truth_nees(scene, f, remedy, kRuns);
  const NeesSummary s = model_truth_nees(scene, f, smooth, kRuns);
  const NeesSummary p = model_truth_nees(scene, f, push_out, kRuns);
  print("w_obstacles 0.5, remedy (kReflect)", r);
  print("w_obstacles 0.5, smooth Jacobian (kSmooth)", s);
  print("w_obstacles 0.5, push-out Jacobian (kPushOut)", p);
  print("paper, push-out Jacobian (kPushOut)",
        model_truth_nees(scene, make_wind_field(scene), push_out, kRuns));
  EXPECT_GT(r.contact_runs, 70);
  const Band b = nees_band(4, kRuns);
  EXPECT_GE(r.mean_contact_runs, b.lo);
  EXPECT_LE(r.mean_contact_runs, 5.0);  // measured 4.61 against the band's 4.57
  // Without the remedy the filter is overconfident through contacts.
  EXPECT_GT(s.mean_contact_runs, r.mean_contact_runs + 2.0);
  EXPECT_GT(p.mean_contact_runs, 2.0 * r.mean_contact_runs);
}

TEST(EkfConsistency, WithTheGustsAloneInQTheNeesStaysInTheBand) {
  // q_pos = q_vel = 0: Q is the kick's covariance alone, of rank 2 (the kick never moves p - dt v),
  // and the truth's only noise is the kick. The filter must stay consistent with a singular Q. The
  // scene keeps the balloon's contacts (the engine's default): with them off, the truth and the
  // estimate may cross an obstacle's centre, where the softened dispersion field's gradient reaches
  // 1 / softening = 1e4 s^-2 and no linearisation holds (docs/estimation.md).
  const Scene scene = paper_scene();
  EkfSettings gusts_only;
  gusts_only.turbulence = 0.8;
  gusts_only.q_pos = 0.0;
  gusts_only.q_vel = 0.0;
  const NeesSummary s = model_truth_nees(scene, make_wind_field(scene), gusts_only, kRuns);
  print("paper + kicks, Q the kick's alone (rank 2)", s);
  EXPECT_TRUE(mean_in_band(s.mean, 4));
  EXPECT_GT(s.contact_runs, 10);
  EXPECT_EQ(s.repairs, 0);
}

// The NEES of the filter on the engine's truth: `runs` random starts of the scene, the robot at
// rest at its start, phi_told as the World draws it.
NeesSummary world_nees(const Scene& scene, EkfSettings settings, int runs) {
  settings.turbulence = scene.wind.turbulence;
  settings.observation_noise = scene.observation_noise;
  settings.phi_noise = scene.wind.phi_noise;
  const BalloonModel g(make_wind_field(scene), make_balloon_map(scene), scene.dt);
  BalloonEkf ekf(g, settings);
  NeesSummary out;
  out.per_tick.assign(scene.ticks(), 0.0);
  double sum_c = 0.0, sum_f = 0.0, sum_nis = 0.0;
  for (int run = 0; run < runs; ++run) {
    World world(scene, 2000 + run);
    ekf.reset(world.phi_told());
    double m = 0.0;
    for (int t = 0; t < world.ticks(); ++t) {
      const Vec4 o = world.observe().o;
      const bool was_initialized = ekf.initialized();
      const int reinits_before = ekf.stats().reinits;
      const UpdateResult r = ekf.step(o, world.robot().head<2>());
      if (testing::nis_computed(r, was_initialized, reinits_before, ekf)) {
        sum_nis += r.nis;
        ++out.nis_count;
      }
      const double e = testing::nees(ekf, world.balloon(), world.phi_true());
      m += e / world.ticks();
      out.per_tick[t] += e / runs;
      world.step(Eigen::Vector4d::Zero());
    }
    const ContactCounts& c = world.contacts();
    const bool touched = c.balloon_obstacle + c.balloon_wall > 0;
    (touched ? sum_c : sum_f) += m;
    out.contact_runs += touched ? 1 : 0;
    out.mean += m / runs;
    out.rejected += ekf.stats().kalman.rejected();
    out.repairs += ekf.stats().kalman.repairs;
    out.reinits += ekf.stats().reinits;
  }
  out.runs = runs;
  out.nis_mean = out.nis_count ? sum_nis / out.nis_count : 0.0;
  out.mean_contact_runs = out.contact_runs ? sum_c / out.contact_runs : 0.0;
  out.mean_free_runs = out.contact_runs < runs ? sum_f / (runs - out.contact_runs) : 0.0;
  const Band b = nees_band(settings.augment_phi ? 5 : 4, runs);
  int in = 0;
  for (double v : out.per_tick) in += (v >= b.lo && v <= b.hi) ? 1 : 0;
  out.ticks_in_band = static_cast<double>(in) / static_cast<double>(out.per_tick.size());
  return out;
}

TEST(EkfConsistency, TheProcessNoiseIsTheKicksCovarianceWithItsStepIntoThePosition) {
  // sigma_w = 0.8 m/s per sqrt(s), dt = 0.1 s: the kick's variance k = 0.064 m^2/s^2 per axis, and
  // the step moves the position by the kick times dt: var 0.064 * 0.01, cov with the velocity 0.0064.
  const Scene scene = paper_scene();
  BalloonProcess<4> process;
  process.model = BalloonModel(make_wind_field(scene), make_balloon_map(scene), 0.1);
  process.settings.turbulence = 0.8;
  Mat4 full = Mat4::Zero();
  full.diagonal() << 1e-3 + 0.00064, 1e-3 + 0.00064, 1e-2 + 0.064, 1e-2 + 0.064;
  full(0, 2) = full(2, 0) = full(1, 3) = full(3, 1) = 0.0064;
  EXPECT_LT((process.process_noise() - full).cwiseAbs().maxCoeff(), 1e-15);
  process.settings.kick_full_covariance = false;
  Mat4 velocities_only = Mat4::Zero();
  velocities_only.diagonal() << 1e-3, 1e-3, 1e-2 + 0.064, 1e-2 + 0.064;
  EXPECT_LT((process.process_noise() - velocities_only).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(EkfConsistency, UnderTheEnginesGustsTheFullKickCovarianceKeepsTheNeesInTheBand) {
  // The truth gets the World's kicks (sigma_w = 0.8, before the step) besides the N(0, diag(q_pos,
  // q_pos, q_vel, q_vel)) noise, so the release's Q is exactly the truth's: its NEES must lie in the
  // band. The velocities-only form, which misses the kick's step into the position, is printed
  // beside it (4.21 against 4.01 with g++, 4.07 against 3.91 with clang: compilers round apart).
  Scene scene = paper_scene();
  scene.contacts.balloon_obstacle = false;
  scene.contacts.balloon_wall = false;
  EkfSettings full;
  full.turbulence = 0.8;
  EkfSettings velocities_only = full;
  velocities_only.kick_full_covariance = false;
  const NeesSummary f = model_truth_nees(scene, make_wind_field(scene), full, kRuns);
  const NeesSummary v = model_truth_nees(scene, make_wind_field(scene), velocities_only, kRuns);
  print("paper + kicks, the kick's full covariance", f);
  print("paper + kicks, the kick on the velocities only", v);
  EXPECT_TRUE(mean_in_band(f.mean, 4));
  EXPECT_EQ(f.repairs, 0);
}

TEST(EkfConsistency, NeesOnTheEngineWorld) {
  // The World's balloon is deterministic in the paper scene: Q overstates its process noise, while
  // phi_told misstates its wind by 20 % on average, and Box2D's contacts differ from the model's
  // (time of impact, slop). Reported; asserted only loosely.
  Scene scene = paper_scene();
  EkfSettings four, five;
  five.augment_phi = true;
  const NeesSummary s4 = world_nees(scene, four, kRuns);
  const NeesSummary s5 = world_nees(scene, five, kRuns);
  print("World, paper, 4 dims", s4);
  print("World, paper, augmented (5 dims)", s5);
  scene.wind.turbulence = 0.8;  // the gusty scene
  const NeesSummary g4 = world_nees(scene, four, kRuns);
  print("World, gusty, 4 dims", g4);
  // The World observes the whole state; the position-only filter ignores its velocities.
  EkfSettings position;
  position.measurement = Measurement::kPosition;
  const NeesSummary gp = world_nees(scene, position, kRuns);
  print("World, gusty, 4 dims, measures the position", gp);
  EXPECT_LT(s4.mean, 8.0);
  EXPECT_LT(s5.mean, 10.0);
  EXPECT_LT(g4.mean, 8.0);
  EXPECT_LT(gp.mean, 8.0);
  EXPECT_EQ(s4.repairs + s5.repairs + g4.repairs + gp.repairs, 0);
}

}  // namespace
}  // namespace bc
