#include "planning/model/balloon_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planning/model/force_inline.hpp"

// Each stage of the batch step is one loop over the lanes, vectorised as written (-fopenmp-simd,
// planning/CMakeLists.txt) instead of being unrolled by GCC into scalar code first. clang's loop
// vectorizer runs before its unroller and needs no hint; given one it cannot honour (at -O1, the
// sanitizer builds) it warns, and warnings are errors.
#if defined(__GNUC__) && !defined(__clang__)
#define BC_SIMD _Pragma("omp simd")
#else
#define BC_SIMD
#endif

// The batch step's AVX2 kernel: GCC and clang on x86-64 (function-level target attributes and
// __builtin_cpu_supports); elsewhere the baseline kernel alone.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define BC_HAVE_AVX2_KERNEL 1
#else
#define BC_HAVE_AVX2_KERNEL 0
#endif

namespace bc {
namespace {

// Particles per chunk of the batch step: a multiple of every packet width Eigen may use. 8 measured
// fastest on x86-64 with SSE2 (docs/benchmarks.md): 16 spills more registers, 4 leaves the divider
// idle more often.
constexpr int kChunk = 8;

// Centres closer to a contact surface than this (m) are handed to the scalar resolver; it only
// guards against rounding in the broad phase, the resolver decides.
constexpr double kBroadPhaseMargin = 1e-9;

}  // namespace

BalloonModel::BalloonModel(const WindField& field, const BalloonMap& map, double dt)
    : field_(field), map_(map), dt_(dt), kernel_(best_batch_kernel()) {
  boxes_.reserve(map_.obstacles.size());
  for (const Rect& r : map_.obstacles) {
    const Vec2 h = 0.5 * r.size;
    boxes_.push_back(Box{r.center.x() - h.x(), r.center.y() - h.y(), r.center.x() + h.x(),
                         r.center.y() + h.y()});
  }
}

Vec4 BalloonModel::step_smooth(const Vec4& z, double phi) const {
  const Vec2 a = wind_accel(field_, map_.obstacles, phi, z);
  const double vx = z[2] + a.x() * dt_;
  const double vy = z[3] + a.y() * dt_;
  return Vec4(z[0] + vx * dt_, z[1] + vy * dt_, vx, vy);
}

Vec4 BalloonModel::step(const Vec4& z, double phi, BalloonContacts* contacts) const {
  Vec4 n = step_smooth(z, phi);
  resolve_contacts(n, contacts);
  return n;
}

BalloonStepJacobian BalloonModel::jacobian(const Vec4& z, double phi) const {
  const WindJacobian J = wind_accel_jacobian(field_, map_.obstacles, phi, z);
  // v' = v + dt a(z):  d v'/d z = [0 I] + dt da/dz;   p' = p + dt v':  d p'/d z = [I 0] + dt dv'/dz.
  Mat24 dv = dt_ * J.dz;
  dv(0, 2) += 1.0;
  dv(1, 3) += 1.0;
  Mat24 dp = dt_ * dv;
  dp(0, 0) += 1.0;
  dp(1, 1) += 1.0;
  BalloonStepJacobian out;
  out.dz.topRows<2>() = dp;
  out.dz.bottomRows<2>() = dv;
  const Vec2 dv_phi = dt_ * J.dphi;
  out.dphi.head<2>() = dt_ * dv_phi;
  out.dphi.tail<2>() = dv_phi;
  return out;
}

Vec4 BalloonModel::rollout(const Vec4& z, double phi, int ticks) const {
  Vec4 s = z;
  for (int t = 0; t < ticks; ++t) s = step(s, phi);
  return s;
}

bool BalloonModel::resolve_contacts(Vec4& z, BalloonContacts* contacts) const {
  return resolve(z[0], z[1], z[2], z[3], contacts);
}

bool BalloonModel::resolve(double& x, double& y, double& vx, double& vy,
                           BalloonContacts* contacts) const {
  const double r = map_.balloon_radius;
  const double e = map_.restitution;
  if (contacts) contacts->count = 0;
  bool hit = false;
  // The centre is already on the surface; reflect an approaching normal velocity, keep the tangent.
  auto reflect = [&](double nx, double ny, double depth) {
    const double vn = vx * nx + vy * ny;
    if (vn < 0.0) {
      const double j = (1.0 + e) * vn;
      vx -= j * nx;
      vy -= j * ny;
    }
    hit = true;
    if (contacts && contacts->count < BalloonContacts::kMax) {
      const int k = contacts->count++;
      contacts->normal[k] = Vec2(nx, ny);
      contacts->normal_speed[k] = vn;
      contacts->depth[k] = depth;
    }
  };

  if (map_.collide_walls) {
    const double W = map_.world_size.x(), H = map_.world_size.y();
    if (x < r) {
      const double d = r - x;
      x = r;
      reflect(1.0, 0.0, d);
    }
    if (x > W - r) {
      const double d = x - (W - r);
      x = W - r;
      reflect(-1.0, 0.0, d);
    }
    if (y < r) {
      const double d = r - y;
      y = r;
      reflect(0.0, 1.0, d);
    }
    if (y > H - r) {
      const double d = y - (H - r);
      y = H - r;
      reflect(0.0, -1.0, d);
    }
  }

  if (map_.collide_obstacles) {
    for (const Box& b : boxes_) {
      // Closest point of the box to the centre.
      const double cx = std::clamp(x, b.lo_x, b.hi_x);
      const double cy = std::clamp(y, b.lo_y, b.hi_y);
      const double dx = x - cx, dy = y - cy;
      const double d2 = dx * dx + dy * dy;
      if (!(d2 < r * r)) continue;
      double nx, ny, depth;
      if (d2 > 0.0) {
        const double d = std::sqrt(d2);
        nx = dx / d;
        ny = dy / d;
        depth = r - d;
        x = cx + nx * r;
        y = cy + ny * r;
      } else {
        // The centre is inside the box (a deep hit): leave through the nearest face.
        const double left = x - b.lo_x, right = b.hi_x - x, bottom = y - b.lo_y, top = b.hi_y - y;
        const double m = std::min(std::min(left, right), std::min(bottom, top));
        depth = m + r;
        if (m == left) {
          nx = -1.0, ny = 0.0, x = b.lo_x - r;
        } else if (m == right) {
          nx = 1.0, ny = 0.0, x = b.hi_x + r;
        } else if (m == bottom) {
          nx = 0.0, ny = -1.0, y = b.lo_y - r;
        } else {
          nx = 0.0, ny = 1.0, y = b.hi_y + r;
        }
      }
      reflect(nx, ny, depth);
    }
  }
  return hit;
}

BalloonSurface BalloonModel::surface(int id, const Vec2& p) const {
  const double r = map_.balloon_radius;
  const double W = map_.world_size.x(), H = map_.world_size.y();
  switch (id) {
    case 0: return BalloonSurface{p.x() - r, Vec2(1.0, 0.0), id};
    case 1: return BalloonSurface{(W - r) - p.x(), Vec2(-1.0, 0.0), id};
    case 2: return BalloonSurface{p.y() - r, Vec2(0.0, 1.0), id};
    case 3: return BalloonSurface{(H - r) - p.y(), Vec2(0.0, -1.0), id};
    default: break;
  }
  const Box& b = boxes_.at(static_cast<std::size_t>(id - 4));
  const Vec2 c(std::clamp(p.x(), b.lo_x, b.hi_x), std::clamp(p.y(), b.lo_y, b.hi_y));
  const Vec2 d = p - c;
  const double dist = d.norm();
  if (dist > 0.0) return BalloonSurface{dist - r, d / dist, id};
  // Inside the box: the nearest face, the resolver's choice.
  const double left = p.x() - b.lo_x, right = b.hi_x - p.x(), bottom = p.y() - b.lo_y,
               top = b.hi_y - p.y();
  const double m = std::min(std::min(left, right), std::min(bottom, top));
  const Vec2 normal = m == left     ? Vec2(-1.0, 0.0)
                      : m == right  ? Vec2(1.0, 0.0)
                      : m == bottom ? Vec2(0.0, -1.0)
                                    : Vec2(0.0, 1.0);
  return BalloonSurface{-(m + r), normal, id};
}

int BalloonModel::surfaces_near(const Vec2& p, double range, BalloonSurface* out, int max) const {
  int n = 0;
  auto consider = [&](int id) {
    const BalloonSurface s = surface(id, p);
    if (s.clearance < range && n < max) out[n++] = s;
  };
  if (map_.collide_walls) {
    for (int id = 0; id < 4; ++id) consider(id);
  }
  if (map_.collide_obstacles) {
    for (std::size_t i = 0; i < boxes_.size(); ++i) consider(4 + static_cast<int>(i));
  }
  return n;
}

// The field arithmetic of wind_accel (planning/model/wind_field.cpp) in the same order, on arrays
// of C balloons. Any change there must be mirrored here; the test
// BalloonModel.BatchStepEqualsScalarStepBitwise fails otherwise.
//
// Plain loops over the C lanes, no Eigen: each stage is one loop the compiler vectorises at the
// width of the instruction set of the function it is inlined into (chunk_baseline, chunk_avx2).
// Only IEEE-exact operations (+ - * / sqrt, compare-and-select) in a fixed order, and no fused
// multiply-add (-ffp-contract=off), so every width gives the same bits. min and max are written as
// std::min and std::max define them, NaN included. sqrt vectorises because this file is compiled
// with -fno-math-errno (planning/CMakeLists.txt).
template <int C>
BC_FORCE_INLINE void BalloonModel::step_chunk(double* x, double* y, double* vx, double* vy, const double* phi,
                                              int m, int ticks) const {
  const WindField& f = field_;
  const double soft = f.softening, wc = f.w_central, wo = f.w_obstacles, mu = f.friction, dt = dt_;
  const double cx = f.center.x(), cy = f.center.y();
  const bool paper_friction = f.friction_law == FrictionLaw::kPaper;
  // Broad phase: a balloon closer than r to a contact surface goes to the scalar resolver.
  const double r = map_.balloon_radius + kBroadPhaseMargin;
  const double W = map_.world_size.x(), H = map_.world_size.y();

  double X[C] = {}, Y[C] = {}, VX[C] = {}, VY[C] = {}, K[C] = {};
  // A partial chunk is padded with copies of its first balloon, computed and dropped.
  for (int i = 0; i < C; ++i) {
    const int j = i < m ? i : 0;
    X[i] = x[j];
    Y[i] = y[j];
    VX[i] = vx[j];
    VY[i] = vy[j];
    K[i] = phi[j] * f.w_circular;
  }

  for (int t = 0; t < ticks; ++t) {
    double AX[C], AY[C], DX[C], DY[C], CL[C];
    BC_SIMD
    for (int i = 0; i < C; ++i) {
      const double dcx = X[i] - cx;
      const double dcy = Y[i] - cy;
      double r2 = dcx * dcx + dcy * dcy;
      r2 = r2 < soft ? soft : r2;  // std::max(r2, soft)
      const double inv_s = 1.0 / std::sqrt(r2);
      AX[i] = K[i] * ((-dcy) * inv_s) + wc * (-dcx);
      AY[i] = K[i] * (dcx * inv_s) + wc * (-dcy);
      DX[i] = 0.0;
      DY[i] = 0.0;
    }
    for (const Rect& o : map_.obstacles) {  // the dispersion's sources, as in wind_base_accel
      const double ox = o.center.x(), oy = o.center.y();
      BC_SIMD
      for (int i = 0; i < C; ++i) {
        const double dx = X[i] - ox;
        const double dy = Y[i] - oy;
        double q = dx * dx + dy * dy;
        q = q < soft ? soft : q;
        const double inv_q = 1.0 / q;
        DX[i] += dx * inv_q;
        DY[i] += dy * inv_q;
      }
    }
    // The friction law is fixed per model: one loop each, without a branch inside.
    if (paper_friction) {
      BC_SIMD
      for (int i = 0; i < C; ++i) {
        const double q = (-mu) * (VX[i] * VX[i] + VY[i] * VY[i]);
        const double sx = (VX[i] > 0.0 ? 1.0 : 0.0) - (VX[i] < 0.0 ? 1.0 : 0.0);
        const double sy = (VY[i] > 0.0 ? 1.0 : 0.0) - (VY[i] < 0.0 ? 1.0 : 0.0);
        AX[i] = (AX[i] + wo * DX[i]) + q * sx;
        AY[i] = (AY[i] + wo * DY[i]) + q * sy;
      }
    } else {
      BC_SIMD
      for (int i = 0; i < C; ++i) {
        const double q = (-mu) * std::sqrt(VX[i] * VX[i] + VY[i] * VY[i]);
        AX[i] = (AX[i] + wo * DX[i]) + q * VX[i];
        AY[i] = (AY[i] + wo * DY[i]) + q * VY[i];
      }
    }
    BC_SIMD
    for (int i = 0; i < C; ++i) {
      VX[i] = VX[i] + AX[i] * dt;
      VY[i] = VY[i] + AY[i] * dt;
      X[i] = X[i] + VX[i] * dt;
      Y[i] = Y[i] + VY[i] * dt;
      CL[i] = 1e300;
    }
    // The smallest clearance to a contact surface, > 0 when there is certainly no contact.
    const auto min = [](double a, double b) { return b < a ? b : a; };  // std::min
    const auto max = [](double a, double b) { return a < b ? b : a; };  // std::max
    if (map_.collide_walls) {
      BC_SIMD
      for (int i = 0; i < C; ++i) {
        CL[i] = min(min(min(min(CL[i], X[i] - r), (W - r) - X[i]), Y[i] - r), (H - r) - Y[i]);
      }
    }
    if (map_.collide_obstacles) {
      for (const Box& b : boxes_) {
        BC_SIMD
        for (int i = 0; i < C; ++i) {
          // > 0 outside the box grown by r (then there is no contact); <= 0 maybe a contact.
          const double out_x = max((b.lo_x - r) - X[i], X[i] - (b.hi_x + r));
          const double out_y = max((b.lo_y - r) - Y[i], Y[i] - (b.hi_y + r));
          CL[i] = min(CL[i], max(out_x, out_y));
        }
      }
    }
    bool any = false;
    for (int i = 0; i < C; ++i) any |= !(CL[i] > 0.0);
    if (any) {
      for (int i = 0; i < C; ++i) {  // the padding too, so that it stays finite
        if (!(CL[i] > 0.0)) resolve(X[i], Y[i], VX[i], VY[i], nullptr);
      }
    }
  }

  for (int i = 0; i < m; ++i) {
    x[i] = X[i];
    y[i] = Y[i];
    vx[i] = VX[i];
    vy[i] = VY[i];
  }
}

void BalloonModel::chunk_baseline(double* x, double* y, double* vx, double* vy, const double* phi, int m,
                                  int ticks) const {
  step_chunk<kChunk>(x, y, vx, vy, phi, m, ticks);
}

#if BC_HAVE_AVX2_KERNEL
// The same code compiled for AVX2 (4 doubles a vector instead of SSE2's 2), used when the CPU has it.
// step_chunk is inlined into it, so no AVX2 code escapes into functions the baseline path calls.
__attribute__((target("avx2"))) void BalloonModel::chunk_avx2(double* x, double* y, double* vx, double* vy,
                                                              const double* phi, int m, int ticks) const {
  step_chunk<kChunk>(x, y, vx, vy, phi, m, ticks);
}
#else
void BalloonModel::chunk_avx2(double* x, double* y, double* vx, double* vy, const double* phi, int m,
                              int ticks) const {
  chunk_baseline(x, y, vx, vy, phi, m, ticks);
}
#endif

bool batch_kernel_supported(BatchKernel kernel) {
  switch (kernel) {
    case BatchKernel::kBaseline:
      return true;
    case BatchKernel::kAvx2:
#if BC_HAVE_AVX2_KERNEL
      __builtin_cpu_init();  // idempotent; needed if this runs before the runtime's own constructors
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
  }
  return false;
}

BatchKernel best_batch_kernel() {
  // AVX2, not AVX-512 where the CPU has both: 8 lanes in one register measured 10 % slower than two
  // registers of 4 (docs/benchmarks.md).
  return batch_kernel_supported(BatchKernel::kAvx2) ? BatchKernel::kAvx2 : BatchKernel::kBaseline;
}

void BalloonModel::set_batch_kernel(BatchKernel kernel) {
  if (!batch_kernel_supported(kernel)) throw std::invalid_argument("balloon model: this CPU lacks that batch kernel");
  kernel_ = kernel;
}

void BalloonModel::run_chunk(double* x, double* y, double* vx, double* vy, const double* phi, int m,
                             int ticks) const {
  if (kernel_ == BatchKernel::kAvx2) {
    chunk_avx2(x, y, vx, vy, phi, m, ticks);
  } else {
    chunk_baseline(x, y, vx, vy, phi, m, ticks);
  }
}

void BalloonModel::step_batch(double* x, double* y, double* vx, double* vy, const double* phi,
                              int n) const {
  for (int i0 = 0; i0 < n; i0 += kChunk) {
    run_chunk(x + i0, y + i0, vx + i0, vy + i0, phi + i0, std::min(kChunk, n - i0), 1);
  }
}

void BalloonModel::rollout_batch(double* x, double* y, double* vx, double* vy, const double* phi,
                                 int n, int ticks) const {
  // Chunk-major: each chunk stays in registers and L1 for all its ticks.
  for (int i0 = 0; i0 < n; i0 += kChunk) {
    run_chunk(x + i0, y + i0, vx + i0, vy + i0, phi + i0, std::min(kChunk, n - i0), ticks);
  }
}

}  // namespace bc
