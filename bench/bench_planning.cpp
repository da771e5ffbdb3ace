// Benchmarks of the planning pipeline on the paper's scene (docs/benchmarks.md): the wind field, the
// EKF, the goal predictors, iLQR, one ekf-pf tick and whole headless episodes.
// Run all of them with scripts/bench; one of them with e.g.
//   build/release/bench/bc_bench --benchmark_filter=ParticlePrediction
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "app/sim/episode.hpp"
#include "app/sim/percentile.hpp"
#include "bench_common.hpp"
#include "planning/control/arm_cost.hpp"
#include "planning/control/ilqr.hpp"
#include "planning/control/reach_guess.hpp"
#include "planning/estimation/ekf.hpp"
#include "planning/estimation/goal_predictor.hpp"
#include "planning/planners/goal_reacher.hpp"
#include "planning/model/holonomic_arm.hpp"
#include "planning/planners/planner.hpp"
#include "planning/planners/registry.hpp"

namespace bc::bench {
namespace {

using Clock = std::chrono::steady_clock;

// CPU time of this thread, s: on a shared machine it leaves out the time another process had the
// core, which wall time does not.
double thread_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

constexpr int kParticles = 300;
constexpr int kTicks = 80;  // T of the paper's scene (8 s at 0.1 s)

// ---------------------------------------------------------------- the wind field and the model

// States spread over the world, so that the branch pattern (softening, friction signs) is not one
// the predictor learns; 1024 of them fit in L1.
std::vector<Vec4> sample_states(const Scene& scene, int n) {
  Rng rng(7);
  std::vector<Vec4> z(static_cast<std::size_t>(n));
  for (Vec4& s : z) {
    s = Vec4(rng.uniform(0.2, scene.world_size.x() - 0.2), rng.uniform(0.2, scene.world_size.y() - 0.2),
             rng.normal(0.0, 0.5), rng.normal(0.0, 0.5));
  }
  return z;
}

// Runs f(z) once an iteration, cycling through 1024 states spread across the scene's world.
template <class F>
void time_over_states(benchmark::State& state, const Scene& scene, F f) {
  const std::vector<Vec4> z = sample_states(scene, 1024);
  std::size_t i = 0;
  for (auto _ : state) {
    auto out = f(z[i]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) & 1023;
  }
}

// One evaluation of a(z | phi) = a0 + a_f, the function both the world and the model use.
void BM_WindAccel(benchmark::State& state) {
  const Scene scene = paper_scene();
  const WindField field = make_wind_field(scene);
  time_over_states(state, scene, [&](const Vec4& z) { return wind_accel(field, scene.obstacles, scene.wind.phi, z); });
}
BENCHMARK(BM_WindAccel);

// Its analytic Jacobian (the EKF's F).
void BM_WindAccelJacobian(benchmark::State& state) {
  const Scene scene = paper_scene();
  const WindField field = make_wind_field(scene);
  time_over_states(state, scene,
                   [&](const Vec4& z) { return wind_accel_jacobian(field, scene.obstacles, scene.wind.phi, z); });
}
BENCHMARK(BM_WindAccelJacobian);

// One tick of the scalar contact-aware balloon model g (wind + walls + obstacle boxes).
void BM_BalloonStep(benchmark::State& state) {
  const Scene scene = paper_scene();
  const BalloonModel model = paper_model(scene);
  time_over_states(state, scene, [&](const Vec4& z) { return model.step(z, scene.wind.phi); });
}
BENCHMARK(BM_BalloonStep);

// ---------------------------------------------------------------- the EKF

// Truth and observations of `episodes` episodes of the scene, the balloon moved by the robot's model
// under the true phi, the base at its start (the observation noise grows with the distance to it).
struct ObservedEpisodes {
  std::vector<Vec4> obs;
  Vec2 p_base;
};
ObservedEpisodes observed_episodes(const Scene& scene, int episodes) {
  const BalloonModel model = paper_model(scene);
  ObservedEpisodes out;
  out.p_base = scene.robot.base;
  for (int e = 0; e < episodes; ++e) {
    const std::uint64_t seed = static_cast<std::uint64_t>(e) + 1;
    Rng rng(seed, Stream::kObservation);
    Vec4 z = draw_balloon_start(scene, seed);
    for (int t = 0; t < scene.ticks(); ++t) {
      out.obs.push_back(observe(z, out.p_base, scene.observation_noise, rng));
      z = model.step(z, scene.wind.phi);
    }
  }
  return out;
}

// BalloonEkf::step (predict + update) on the ticks of 64 episodes in turn. The first tick of each
// episode initialises the filter instead of predicting (1 step in 80).
void BM_EkfStep(benchmark::State& state) {
  const Scene scene = paper_scene();
  EkfSettings settings = planner_ekf_settings(scene);
  settings.augment_phi = state.range(0) != 0;
  BalloonEkf ekf(paper_model(scene), settings);
  const ObservedEpisodes ep = observed_episodes(scene, 64);
  const std::size_t T = static_cast<std::size_t>(scene.ticks());
  std::size_t i = 0;
  for (auto _ : state) {
    if (i % T == 0) ekf.reset(scene.wind.phi);
    UpdateResult r = ekf.step(ep.obs[i], ep.p_base);
    benchmark::DoNotOptimize(r);
    if (++i == ep.obs.size()) i = 0;
  }
  state.SetLabel(settings.augment_phi ? "5 states (phi learned)" : "4 states (the planners')");
}
BENCHMARK(BM_EkfStep)->ArgName("augment_phi")->Arg(0)->Arg(1);

// ---------------------------------------------------------------- goal prediction

void set_particle_rate(benchmark::State& state, int particles, int ticks) {
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      static_cast<double>(particles) * ticks, benchmark::Counter::kIsIterationInvariantRate);
}

// ParticleGoalPredictor::predict_joint: 300 particles drawn from the first-tick belief and rolled
// 80 ticks through g in structure-of-arrays chunks, then their mean and covariance.
void BM_ParticlePrediction(benchmark::State& state) {
  const Scene scene = paper_scene();
  const Belief b = first_belief(scene, 1);
  ParticleGoalPredictor predictor(paper_model(scene), ParticleSettings{kParticles}, 1);
  for (auto _ : state) {
    const GoalPrediction& g = predictor.predict_joint(b.mean, b.cov, kTicks);
    benchmark::DoNotOptimize(g.mean.data());
  }
  set_particle_rate(state, kParticles, kTicks);
}
BENCHMARK(BM_ParticlePrediction)->Unit(benchmark::kMicrosecond);

// The rollout alone (BalloonModel::rollout_batch), without drawing the particles: the model's share.
// Arg kernel: 0 the baseline kernel (SSE2), 1 AVX2 (skipped on a CPU without it).
void BM_ParticleRolloutBatch(benchmark::State& state) {
  const Scene scene = paper_scene();
  BalloonModel model = paper_model(scene);
  const BatchKernel kernel = static_cast<BatchKernel>(state.range(0));
  if (!batch_kernel_supported(kernel)) {
    state.SkipWithError("this CPU lacks that instruction set");
    return;
  }
  model.set_batch_kernel(kernel);
  const Belief b = first_belief(scene, 1);
  const Mat5 S = covariance_sqrt(b.cov);
  Rng rng(1, Stream::kParticles);
  std::vector<double> x0(kParticles), y0(kParticles), vx0(kParticles), vy0(kParticles), phi(kParticles);
  for (int i = 0; i < kParticles; ++i) {
    Vec5 xi;
    for (int k = 0; k < 5; ++k) xi[k] = rng.normal();
    const Vec5 s = b.mean + S * xi;
    x0[i] = s[0], y0[i] = s[1], vx0[i] = s[2], vy0[i] = s[3], phi[i] = s[4];
  }
  std::vector<double> x(kParticles), y(kParticles), vx(kParticles), vy(kParticles);
  for (auto _ : state) {
    std::copy(x0.begin(), x0.end(), x.begin());
    std::copy(y0.begin(), y0.end(), y.begin());
    std::copy(vx0.begin(), vx0.end(), vx.begin());
    std::copy(vy0.begin(), vy0.end(), vy.begin());
    model.rollout_batch(x.data(), y.data(), vx.data(), vy.data(), phi.data(), kParticles, kTicks);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  set_particle_rate(state, kParticles, kTicks);
}
BENCHMARK(BM_ParticleRolloutBatch)->ArgName("kernel")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The same particles rolled out one by one with the scalar BalloonModel::rollout (what the batch
// path replaces; the same bits).
void BM_ParticleRolloutScalar(benchmark::State& state) {
  const Scene scene = paper_scene();
  const BalloonModel model = paper_model(scene);
  const Belief b = first_belief(scene, 1);
  const Mat5 S = covariance_sqrt(b.cov);
  Rng rng(1, Stream::kParticles);
  std::vector<Vec5> s0(kParticles);
  for (Vec5& s : s0) {
    Vec5 xi;
    for (int k = 0; k < 5; ++k) xi[k] = rng.normal();
    s = b.mean + S * xi;
  }
  for (auto _ : state) {
    for (const Vec5& s : s0) {
      Vec4 z = model.rollout(s.head<4>(), s[4], kTicks);
      benchmark::DoNotOptimize(z);
    }
  }
  set_particle_rate(state, kParticles, kTicks);
}
BENCHMARK(BM_ParticleRolloutScalar)->Unit(benchmark::kMicrosecond);

// SigmaPointGoalPredictor::predict_joint: 11 sigma points over 80 ticks.
void BM_SigmaPointPrediction(benchmark::State& state) {
  const Scene scene = paper_scene();
  const Belief b = first_belief(scene, 1);
  SigmaPointGoalPredictor predictor(paper_model(scene));
  for (auto _ : state) {
    const GoalPrediction& g = predictor.predict_joint(b.mean, b.cov, kTicks);
    benchmark::DoNotOptimize(g.mean.data());
  }
  set_particle_rate(state, SigmaPointGoalPredictor::kPoints, kTicks);
}
BENCHMARK(BM_SigmaPointPrediction)->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------- iLQR

using Solver = Ilqr<HolonomicArm>;

// The first tick's problem: the robot at rest at its start, the goal the particle predictor gives
// for seed 1, 80 ticks, the planners' cost and solver settings (no wall-clock cap). Its solvers all
// share the one problem (the cost's goal is `goal` unless a benchmark moves it). Neither copied nor
// moved: the cost points at the robot, the problem at the cost.
struct IlqrProblem {
  Scene scene = paper_scene();
  HolonomicArm robot{scene.robot, scene.dt};
  Vec8 x0 = robot.start_state();
  Vec2 goal;
  IlqrSettings settings = GoalReacherSettings::default_ilqr_settings();
  ArmCost<HolonomicArm> cost{robot, GoalReacherSettings::default_cost_settings(), scene.obstacles, scene.world_size,
                             kTicks};
  Problem<HolonomicArm> problem{robot, cost.cost(), -robot.control_limit(), robot.control_limit()};
  IlqrProblem() {
    const Belief b = first_belief(scene, 1);
    ParticleGoalPredictor predictor(paper_model(scene), ParticleSettings{kParticles}, 1);
    goal = predictor.predict_joint(b.mean, b.cov, kTicks).mean;
    cost.goal().set_goal(goal);
  }
  IlqrProblem(const IlqrProblem&) = delete;
  IlqrProblem& operator=(const IlqrProblem&) = delete;
  std::unique_ptr<Solver> solver(const IlqrSettings& s) const { return std::make_unique<Solver>(problem, s, kTicks); }
  // Solver::solve_multistart from x0 towards `goal` with the planners' guesses (GoalReacher): the
  // given one, the straight reach guess and the detours of `m`.
  const IlqrResult& solve_multistart(Solver& solver, const std::vector<Vec4>& initial,
                                     const MultiStartSettings& m = MultiStartSettings{}) const {
    return solver.solve_multistart(x0, kTicks, initial, multistart_candidates(m), m.candidate_iterations,
                                   [&](int i, std::vector<Vec4>& out) {
                                     reach_guess(robot, x0, goal, kTicks, multistart_offset(m, i), out);
                                   });
  }
};

void set_solve_counters(benchmark::State& state, const IlqrResult& r) {
  state.counters["solver_iterations"] = r.iterations;
  state.counters["backward_passes"] = r.backward_passes;
  state.counters["converged"] = r.converged ? 1.0 : 0.0;
}

// Ilqr::solve from the zero control sequence over 80 ticks (it stops at the 50-iteration cap).
void BM_IlqrCold(benchmark::State& state) {
  const IlqrProblem p;
  auto solver = p.solver(p.settings);
  const std::vector<Vec4> zero;
  for (auto _ : state) {
    const IlqrResult& r = solver->solve(p.x0, kTicks, zero);
    benchmark::DoNotOptimize(r.cost);
  }
  set_solve_counters(state, solver->result());
}
BENCHMARK(BM_IlqrCold)->Unit(benchmark::kMicrosecond);

// A converged plan of the first tick's problem: the cold solve needs more than its 50 iterations
// (about 140), so it is run here with the cap lifted.
std::vector<Vec4> converged_plan(const IlqrProblem& p, Vec8* x1) {
  IlqrSettings s = p.settings;
  s.max_iterations = 5000;
  auto solver = p.solver(s);
  solver->solve(p.x0, kTicks, {});
  if (x1) *x1 = solver->states()[1];
  return solver->controls();
}

// The next tick's solve after a converged one: from its x(1), 79 ticks, its controls shifted by one
// (shift_plan) as the guess, and the goal moved by 1 cm (the estimate moves between ticks).
void BM_IlqrWarm(benchmark::State& state) {
  IlqrProblem p;
  Vec8 x1;
  std::vector<Vec4> guess = converged_plan(p, &x1);
  shift_plan(guess, kTicks - 1);
  auto solver = p.solver(p.settings);
  p.cost.goal().set_goal(p.goal + Vec2(0.01, 0.0));
  for (auto _ : state) {
    const IlqrResult& r = solver->solve(x1, kTicks - 1, guess);
    benchmark::DoNotOptimize(r.cost);
  }
  set_solve_counters(state, solver->result());
}
BENCHMARK(BM_IlqrWarm)->Unit(benchmark::kMicrosecond);

// solve_multistart from the zero guess (the planners' restart ticks: tick 0, 10, 20, ...): the given
// guess, the straight reach guess and two detours for 10 iterations each, then the best to
// convergence.
void BM_IlqrMultistartCold(benchmark::State& state) {
  const IlqrProblem p;
  auto solver = p.solver(p.settings);
  const std::vector<Vec4> zero;
  for (auto _ : state) {
    const IlqrResult& r = p.solve_multistart(*solver, zero);
    benchmark::DoNotOptimize(r.cost);
  }
  set_solve_counters(state, solver->result());
}
BENCHMARK(BM_IlqrMultistartCold)->Unit(benchmark::kMicrosecond);

// One backward pass over 80 nodes, timed (in thread CPU time) as the difference of two solves from a
// converged plan: one capped at one iteration (rollout + one backward pass, which finds the expected
// improvement below the tolerance and stops) and one capped at zero (the same rollout and
// bookkeeping, no backward pass). The backward pass is private; this times it without changing the
// solver. No moving obstacle is set (the planners add the balloon's path).
// At a converged plan the box-QP starts at its solution (k = 0): its usual cost after the first
// iterations of a solve, where the clamped set has settled.
void BM_IlqrBackwardPass(benchmark::State& state) {
  const IlqrProblem p;
  const std::vector<Vec4> plan = converged_plan(p, nullptr);
  IlqrSettings one = p.settings, none = p.settings;
  one.max_iterations = 1;
  none.max_iterations = 0;
  auto with_pass = p.solver(one);
  auto without = p.solver(none);
  const IlqrResult& check = with_pass->solve(p.x0, kTicks, plan);
  if (check.backward_passes != 1 || check.iterations != 0 || !check.converged) {
    state.SkipWithError("the plan did not converge: the one-iteration solve did more than one backward pass");
    return;
  }
  for (auto _ : state) {
    const double t0 = thread_seconds();
    benchmark::DoNotOptimize(with_pass->solve(p.x0, kTicks, plan).cost);
    const double t1 = thread_seconds();
    benchmark::DoNotOptimize(without->solve(p.x0, kTicks, plan).cost);
    const double t2 = thread_seconds();
    state.SetIterationTime(std::max((t1 - t0) - (t2 - t1), 1e-9));
  }
  // Seconds per node: the inverse of nodes per second of manual time.
  state.counters["per_node"] = benchmark::Counter(
      kTicks, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_IlqrBackwardPass)->UseManualTime()->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------- one tick, whole episodes

EpisodeOptions eval_options(const std::string& planner, std::uint64_t seed) {
  // As `balloon eval` runs them (app/eval/eval.cpp): no particle copies into the records.
  EpisodeOptions o;
  o.planner = planner;
  o.seed = seed;
  o.keep_particles = false;
  o.measure_time = true;
  return o;
}

// Episode::step of an ekf-pf episode (observe, EKF, particle goal, iLQR, Box2D step, record) on its
// warm ticks 1..T-1; tick 0 (the cold start) runs untimed. Restart ticks (5, 10, ... and each of
// the last 20: multi-start iLQR) are included. Episodes of seeds 1, 2, ... in turn. Records keep
// the particles, as `run` does. Counters: the median and 90th percentile of the single ticks, timed
// one by one in thread CPU time, and the median in wall time.
void BM_EkfPfTick(benchmark::State& state) {
  const Scene scene = paper_scene();
  std::uint64_t seed = 1;
  EpisodeOptions o = eval_options("ekf-pf", seed);
  o.keep_particles = true;
  auto episode = std::make_unique<Episode>(scene, o);
  episode->step();
  std::vector<double> wall_us, cpu_us;
  wall_us.reserve(1 << 16);
  cpu_us.reserve(1 << 16);
  for (auto _ : state) {
    if (episode->done()) {
      state.PauseTiming();
      o.seed = ++seed;
      episode = std::make_unique<Episode>(scene, o);
      episode->step();
      state.ResumeTiming();
    }
    const double c0 = thread_seconds();
    const Clock::time_point t0 = Clock::now();
    const TickRecord& r = episode->step();
    const Clock::time_point t1 = Clock::now();
    const double c1 = thread_seconds();
    benchmark::DoNotOptimize(r.control.data());
    if (wall_us.size() < wall_us.capacity()) {
      wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      cpu_us.push_back(1e6 * (c1 - c0));
    }
  }
  state.counters["median_us"] = percentile(cpu_us, 0.5);
  state.counters["p90_us"] = percentile(cpu_us, 0.9);
  state.counters["median_wall_us"] = percentile(wall_us, 0.5);
}
BENCHMARK(BM_EkfPfTick)->Unit(benchmark::kMicrosecond);

// run_episode of the paper scene, seed 1, headless, per planner (Box2D world, planner, records).
void BM_Episode(benchmark::State& state, const std::string& planner) {
  const Scene scene = paper_scene();
  for (auto _ : state) {
    const EpisodeSummary s = run_episode(scene, eval_options(planner, 1));
    benchmark::DoNotOptimize(s.epsilon);
  }
}

// The whole pipeline's throughput: run_episode for seeds 1..20 per iteration, one core.
void BM_Episodes20Seeds(benchmark::State& state, const std::string& planner) {
  const Scene scene = paper_scene();
  for (auto _ : state) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const EpisodeSummary s = run_episode(scene, eval_options(planner, seed));
      benchmark::DoNotOptimize(s.epsilon);
    }
  }
  state.counters["episodes_per_s"] = benchmark::Counter(20, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace
}  // namespace bc::bench

int main(int argc, char** argv) {
  // Registered here so that the names carry the planner's name: BM_Episode/ekf-pf.
  for (const std::string& planner : bc::planner_names()) {
    benchmark::RegisterBenchmark(("BM_Episode/" + planner).c_str(), bc::bench::BM_Episode, planner)
        ->Unit(benchmark::kMillisecond);
  }
  for (const std::string& planner : bc::planner_names()) {
    benchmark::RegisterBenchmark(("BM_Episodes20Seeds/" + planner).c_str(), bc::bench::BM_Episodes20Seeds,
                                 planner)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
