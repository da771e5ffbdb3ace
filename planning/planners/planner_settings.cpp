#include "planning/planners/planner_settings.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace bc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Shorthands for the table below: a field of the settings as a number.
#define BC_INT_FIELD(expr)                                                     \
  [](const PlannerSettings& s) { return static_cast<double>(s.expr); },        \
      [](PlannerSettings& s, double v) { s.expr = static_cast<int>(v); }
#define BC_REAL_FIELD(expr)                                    \
  [](const PlannerSettings& s) { return s.expr; },             \
      [](PlannerSettings& s, double v) { s.expr = v; }

std::vector<PlannerParameter> make_table() {
  return {
      {"solver.iterations", "iLQR iterations a tick before the end phase (every planner)", true, 1, 1000,
       BC_INT_FIELD(reacher.ilqr.max_iterations)},
      {"solver.line_search_steps", "line-search step sizes tried, 1, 1/2, ... (every planner)", true, 1, 60,
       BC_INT_FIELD(reacher.ilqr.line_search_steps)},
      {"solver.restart_every", "ticks between multi-start solves before the end phase; 0: none (every planner)", true,
       0, 100000, BC_INT_FIELD(reacher.restart_every)},
      {"solver.candidate_iterations", "iterations of each multi-start candidate (every planner)", true, 1, 1000,
       BC_INT_FIELD(reacher.multistart.candidate_iterations)},
      {"solver.detours", "sideways detours among the multi-start candidates, 0-8 (every planner)", true, 0, 8,
       BC_INT_FIELD(reacher.multistart.detours)},
      {"solver.detour_offset", "m, sideways distance of a detour at mid-horizon (every planner)", false, 0, 100,
       BC_REAL_FIELD(reacher.multistart.detour_offset)},
      {"solver.end_ticks", "ticks left at which the end phase begins; 0: none (every planner)", true, 0, 100000,
       BC_INT_FIELD(reacher.end_ticks)},
      {"solver.end_iterations", "iLQR iterations a tick in the end phase (every planner)", true, 1, 1000,
       BC_INT_FIELD(reacher.end_iterations)},
      {"solver.end_restart_every", "ticks between multi-start solves in the end phase; 0: none (every planner)", true,
       0, 100000, BC_INT_FIELD(reacher.end_restart_every)},
      {"solver.end_detours", "sideways detours of the end phase's multi-starts, 0-8 (every planner)", true, 0, 8,
       BC_INT_FIELD(reacher.end_detours)},
      {"cost.lambda_u", "weight of ||u||^2 a tick, 1/(m/s^2)^2 (every planner)", false, 1e-12, 1e12,
       BC_REAL_FIELD(reacher.cost.lambda_u)},
      {"cost.w_terminal", "weight of the end effector's squared miss at T, 1/m^2 (every planner)", false, 0, 1e12,
       BC_REAL_FIELD(reacher.cost.w_terminal)},
      {"cost.w_reach", "weight of the arm-extension hinge at T, 1/m^2; 0: off (every planner)", false, 0, 1e12,
       BC_REAL_FIELD(reacher.cost.w_reach)},
      {"cost.reach_max", "m, the arm's extension at T beyond which the hinge acts (every planner)", false, 0, 100,
       BC_REAL_FIELD(reacher.cost.reach_max)},
      {"cost.w_obstacle", "weight of the base's obstacle hinge, 1/m^2 (every planner)", false, 0, 1e12,
       BC_REAL_FIELD(reacher.cost.w_obstacle)},
      {"cost.obstacle_clearance", "m, the base's clearance from an obstacle (every planner)", false, 0, 100,
       BC_REAL_FIELD(reacher.cost.obstacle_clearance)},
      {"cost.w_wall", "weight of the base's wall hinge, 1/m^2; 0: off (every planner)", false, 0, 1e12,
       BC_REAL_FIELD(reacher.cost.w_wall)},
      {"cost.wall_clearance", "m, the base's clearance from a wall (every planner)", false, 0, 100,
       BC_REAL_FIELD(reacher.cost.wall_clearance)},
      {"cost.balloon_weight", "weight of the hinges keeping the robot off the balloon's predicted path, 1/m^2; 0: off (ekf-pf, oracle)",
       false, 0, 1e12, BC_REAL_FIELD(reacher.balloon_weight)},
      {"cost.balloon_clearance", "m, the base's clearance from that path (ekf-pf, oracle)", false, 0, 100,
       BC_REAL_FIELD(reacher.balloon_clearance)},
      {"cost.arm_clearance", "m, the links' clearance from that path; below 0: off (ekf-pf, oracle)", false, -kInf,
       100, BC_REAL_FIELD(reacher.arm_clearance)},
      {"predictor.particles", "particles of the forward particle filter (ekf-pf)", true, 1, 1000000,
       BC_INT_FIELD(predictor.num_particles)},
      {"predictor.reuse_ess",
       "re-weight the last cloud instead of drawing anew while its effective sample size is at least this fraction of the particles; 0: off (ekf-pf)",
       false, 0, 1, BC_REAL_FIELD(predictor.reuse_min_ess)},
      {"filter.q_pos", "m^2, the filter's position process noise a tick (ekf, ekf-pf)", false, 0, 1e6,
       BC_REAL_FIELD(filter.q_pos)},
      {"filter.q_vel", "m^2/s^2, its velocity process noise a tick, besides the scene's turbulence (ekf, ekf-pf)",
       false, 0, 1e6, BC_REAL_FIELD(filter.q_vel)},
      {"filter.kick_full_covariance",
       "1: the turbulence's kick also moves the position in Q (its full covariance); 0: on the velocities only (ekf, ekf-pf)",
       true, 0, 1, BC_INT_FIELD(filter.kick_full_covariance)},
      {"filter.second_order", "1: the second-order prediction of the mean and covariance; 0: first order (ekf, ekf-pf)",
       true, 0, 1, BC_INT_FIELD(filter.second_order)},
      {"filter.initial_velocity_std",
       "m/s, a position-only sensor's prior on the balloon's velocity when the filter starts (ekf, ekf-pf)", false,
       1e-6, 1e3, BC_REAL_FIELD(filter.initial_velocity_std)},
      {"filter.augment_phi", "1: the filter also estimates phi; 0: it keeps the told phi (ekf, ekf-pf)", true, 0, 1,
       BC_INT_FIELD(filter.augment_phi)},
      {"catch.follow_time",
       "s, time constant of the share of a predicted offset still missed at T, in p_catch (ekf-pf; no effect on the commands)",
       false, 1e-6, 1e6, BC_REAL_FIELD(catch_probability.follow_time)},
      {"catch.miss_scale",
       "the terminal miss in p_catch, in observation noises at the planned arm extension at T (ekf-pf; no effect on the commands)",
       false, 0, 1e6, BC_REAL_FIELD(catch_probability.miss_scale)},
  };
}

#undef BC_INT_FIELD
#undef BC_REAL_FIELD

}  // namespace

std::string setting_value_text(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e9) return std::to_string(static_cast<long long>(v));
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string setting_range_text(const PlannerParameter& p) {
  return "[" + setting_value_text(p.min) + ", " + setting_value_text(p.max) + "]";
}

const std::vector<PlannerParameter>& planner_parameters() {
  static const std::vector<PlannerParameter> table = make_table();
  return table;
}

const PlannerParameter* find_planner_parameter(const std::string& name) {
  for (const PlannerParameter& p : planner_parameters()) {
    if (name == p.name) return &p;
  }
  return nullptr;
}

PlannerSettings planner_settings(const std::vector<SettingOverride>& overrides) {
  PlannerSettings s;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const SettingOverride& o = overrides[i];
    const PlannerParameter* p = find_planner_parameter(o.name);
    if (!p) throw std::invalid_argument("unknown setting '" + o.name + "' (`balloon settings` lists them)");
    for (std::size_t k = 0; k < i; ++k) {
      if (overrides[k].name == o.name) throw std::invalid_argument(o.name + ": given twice");
    }
    if (!std::isfinite(o.value) || o.value < p->min || o.value > p->max) {
      throw std::invalid_argument(o.name + ": " + setting_value_text(o.value) + " is out of range (expected " +
                                  (p->integer ? "a whole number" : "a number") + " in " + setting_range_text(*p) + ")");
    }
    if (p->integer && o.value != std::floor(o.value)) {
      throw std::invalid_argument(o.name + ": " + setting_value_text(o.value) + " is not a whole number (expected one in " +
                                  setting_range_text(*p) + ")");
    }
    p->set(s, o.value);
  }
  return s;
}

}  // namespace bc
