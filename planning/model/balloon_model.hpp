#pragma once
// The robot's contact-aware model g of the balloon (the paper's environment dynamics, with the map M):
// one tick of semi-implicit Euler under the shared wind field (planning/model/wind_field.hpp, its
// dispersion from the centres of the map's obstacles),
//   v' = v + a(z | phi) dt,   p' = p + v' dt,
// then the balloon circle (radius r) is resolved against the walls on the borders of [0, W] x [0, H]
// and the obstacle rectangles (closest point of the box to the centre): a circle that penetrates is
// pushed out along the contact normal n to touching, and if it approaches (v.n < 0) its normal
// velocity is reflected, v_n' = -e v_n, with the tangential part unchanged (restitution e, no
// friction). This mirrors the engine's Box2D balloon (restitution threshold 0, no friction), except
// that Box2D resolves the impact inside the step (time of impact) and leaves a few mm of slop.
//
// Two paths compute the same bits: the scalar step (wind_accel itself, for the EKF) and the batch
// step over structure-of-arrays buffers (for the goal predictor's particles), which spells out the
// same field arithmetic in the same order on Eigen packets. A test holds them equal bit for bit, so
// the batch cannot drift from the shared field.
#include <array>
#include <vector>

#include "planning/model/balloon_map.hpp"
#include "planning/model/types.hpp"
#include "planning/model/wind_field.hpp"

namespace bc {

// The contacts one tick resolved, in the order they were resolved (walls, then obstacles).
struct BalloonContacts {
  static constexpr int kMax = 4;   // more than this in one tick are resolved but not listed
  int count = 0;
  std::array<Vec2, kMax> normal{};        // unit, pointing from the wall or box into the balloon
  std::array<double, kMax> normal_speed{};  // v.n before the reflection, m/s; < 0 approaching
  std::array<double, kMax> depth{};       // penetration pushed out, m
  bool any() const { return count > 0; }
};

// A wall or obstacle face near the balloon: how far the circle is from touching it.
struct BalloonSurface {
  double clearance = 0.0;     // centre's distance to the surface minus the radius, m; < 0 penetrating
  Vec2 normal = Vec2::Zero(); // unit, from the surface towards the centre
  int id = -1;                // 0..3 the walls (left, right, bottom, top), 4 + i obstacle i
};

// d z' / d z and d z' / d phi of the smooth (contact-free) tick.
struct BalloonStepJacobian {
  Mat4 dz = Mat4::Identity();
  Vec4 dphi = Vec4::Zero();
};

// The compiled variants of the batch step. They give the same bits (a test holds them so); the
// widest the CPU supports is chosen when a model is made.
enum class BatchKernel {
  kBaseline,  // the build's own instruction set (SSE2 on x86-64)
  kAvx2,      // AVX2, on x86-64 CPUs that have it
};
bool batch_kernel_supported(BatchKernel kernel);
BatchKernel best_batch_kernel();

class BalloonModel {
 public:
  BalloonModel() = default;
  BalloonModel(const WindField& field, const BalloonMap& map, double dt);

  const WindField& field() const { return field_; }
  const BalloonMap& map() const { return map_; }
  double dt() const { return dt_; }

  // One tick with contacts; the contacts resolved are written to `contacts` if given.
  Vec4 step(const Vec4& z, double phi, BalloonContacts* contacts = nullptr) const;
  // One tick of free flight (no walls, no obstacles).
  Vec4 step_smooth(const Vec4& z, double phi) const;
  // Jacobian of step_smooth, from wind_accel_jacobian.
  BalloonStepJacobian jacobian(const Vec4& z, double phi) const;
  // `ticks` ticks with contacts.
  Vec4 rollout(const Vec4& z, double phi, int ticks) const;

  // Pushes the balloon at z out of walls and obstacles and reflects its approaching normal velocity.
  // Returns whether anything was touched.
  bool resolve_contacts(Vec4& z, BalloonContacts* contacts = nullptr) const;

  // The walls and obstacles the balloon centred at p is closer than `range` (m) to touching, at most
  // `max` of them, written to `out`; returns how many. For the filter's odds of a contact.
  int surfaces_near(const Vec2& p, double range, BalloonSurface* out, int max) const;
  // The clearance from one surface (by id) of the balloon centred at p.
  BalloonSurface surface(int id, const Vec2& p) const;

  // One tick with contacts for n balloons in structure-of-arrays form, each with its own phi;
  // bit for bit the same as step() per balloon. No allocation.
  void step_batch(double* x, double* y, double* vx, double* vy, const double* phi, int n) const;
  // `ticks` ticks of step_batch.
  void rollout_batch(double* x, double* y, double* vx, double* vy, const double* phi, int n,
                     int ticks) const;
  // The batch kernel in use (best_batch_kernel() unless set); set_batch_kernel throws
  // std::invalid_argument for one the CPU lacks.
  BatchKernel batch_kernel() const { return kernel_; }
  void set_batch_kernel(BatchKernel kernel);

 private:
  // Contact resolution on scalars: the one code both paths use.
  bool resolve(double& x, double& y, double& vx, double& vy, BalloonContacts* contacts) const;
  template <int C>
  void step_chunk(double* x, double* y, double* vx, double* vy, const double* phi, int m,
                  int ticks) const;
  // step_chunk compiled per kernel, and the dispatch between them.
  void chunk_baseline(double* x, double* y, double* vx, double* vy, const double* phi, int m, int ticks) const;
  void chunk_avx2(double* x, double* y, double* vx, double* vy, const double* phi, int m, int ticks) const;
  void run_chunk(double* x, double* y, double* vx, double* vy, const double* phi, int m, int ticks) const;

  WindField field_;
  BalloonMap map_;
  double dt_ = 0.1;
  BatchKernel kernel_ = BatchKernel::kBaseline;
  // The map's obstacle boxes as bounds, unpacked once for the contacts (the wind disperses from the
  // centres of map_.obstacles).
  struct Box {
    double lo_x, lo_y, hi_x, hi_y;
  };
  std::vector<Box> boxes_;
};

}  // namespace bc
