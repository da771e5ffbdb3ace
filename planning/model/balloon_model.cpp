#include "planning/model/balloon_model.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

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
    : field_(field), map_(map), dt_(dt) {
  boxes_.reserve(map_.obstacles.size());
  for (const Rect& r : map_.obstacles) {
    const Vec2 h = 0.5 * r.size;
    boxes_.push_back(Box{r.center.x() - h.x(), r.center.y() - h.y(), r.center.x() + h.x(),
                         r.center.y() + h.y()});
  }
}

Vec4 BalloonModel::step_smooth(const Vec4& z, double phi) const {
  const Vec2 a = wind_accel(field_, phi, z);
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
  const WindJacobian J = wind_accel_jacobian(field_, phi, z);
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

// The field arithmetic of wind_accel (planning/model/wind_field.cpp) in the same order, on arrays.
// Any change there must be mirrored here; the test BalloonModel.BatchStepEqualsScalarStepBitwise
// fails otherwise.
template <int C>
void BalloonModel::step_chunk(double* x, double* y, double* vx, double* vy, const double* phi,
                              int m, int ticks) const {
  using A = Eigen::Array<double, C, 1>;
  A X, Y, VX, VY, PHI;
  // A partial chunk is padded with copies of its first balloon, computed and dropped.
  for (int i = 0; i < C; ++i) {
    const int j = i < m ? i : 0;
    X[i] = x[j];
    Y[i] = y[j];
    VX[i] = vx[j];
    VY[i] = vy[j];
    PHI[i] = phi[j];
  }
  const WindField& f = field_;
  const double soft = f.softening;
  const A k = PHI * f.w_circular;
  // Broad phase: a balloon closer than r to a contact surface goes to the scalar resolver.
  const double r = map_.balloon_radius + kBroadPhaseMargin;

  for (int t = 0; t < ticks; ++t) {
    const A dcx = X - f.center.x();
    const A dcy = Y - f.center.y();
    A r2 = dcx * dcx + dcy * dcy;
    // max(r2, soft) is (r2 < soft ? soft : r2), the scalar field's floor, NaN included: Eigen's max
    // follows std::max. One instruction where select takes a compare and a blend.
    r2 = r2.max(soft);
    const A s = r2.sqrt();
    A ax = k * ((-dcy) / s) + f.w_central * (-dcx);
    A ay = k * (dcx / s) + f.w_central * (-dcy);

    A dispx = A::Zero(), dispy = A::Zero();
    for (const Vec2& o : f.obstacle_centers) {
      const A dx = X - o.x();
      const A dy = Y - o.y();
      A q = dx * dx + dy * dy;
      q = q.max(soft);
      dispx += dx / q;
      dispy += dy / q;
    }
    ax = ax + f.w_obstacles * dispx;
    ay = ay + f.w_obstacles * dispy;

    const A v2 = VX * VX + VY * VY;
    if (f.friction_law == FrictionLaw::kPaper) {
      const A q = (-f.friction) * v2;
      const A sx = (VX > 0.0).template cast<double>() - (VX < 0.0).template cast<double>();
      const A sy = (VY > 0.0).template cast<double>() - (VY < 0.0).template cast<double>();
      ax = ax + q * sx;
      ay = ay + q * sy;
    } else {
      const A q = (-f.friction) * v2.sqrt();
      ax = ax + q * VX;
      ay = ay + q * VY;
    }

    VX = VX + ax * dt_;
    VY = VY + ay * dt_;
    X = X + VX * dt_;
    Y = Y + VY * dt_;

    A clear = A::Constant(1e300);
    if (map_.collide_walls) {
      const double W = map_.world_size.x(), H = map_.world_size.y();
      clear = clear.min(X - r).min((W - r) - X).min(Y - r).min((H - r) - Y);
    }
    if (map_.collide_obstacles) {
      for (const Box& b : boxes_) {
        // > 0 outside the box grown by r (then there is no contact); <= 0 maybe a contact.
        const A out_x = ((b.lo_x - r) - X).max(X - (b.hi_x + r));
        const A out_y = ((b.lo_y - r) - Y).max(Y - (b.hi_y + r));
        clear = clear.min(out_x.max(out_y));
      }
    }
    if (!(clear.minCoeff() > 0.0)) {
      for (int i = 0; i < C; ++i) {  // the padding too, so that it stays finite
        if (!(clear[i] > 0.0)) resolve(X[i], Y[i], VX[i], VY[i], nullptr);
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

void BalloonModel::step_batch(double* x, double* y, double* vx, double* vy, const double* phi,
                              int n) const {
  for (int i0 = 0; i0 < n; i0 += kChunk) {
    step_chunk<kChunk>(x + i0, y + i0, vx + i0, vy + i0, phi + i0, std::min(kChunk, n - i0), 1);
  }
}

void BalloonModel::rollout_batch(double* x, double* y, double* vx, double* vy, const double* phi,
                                 int n, int ticks) const {
  // Chunk-major: each chunk stays in registers and L1 for all its ticks.
  for (int i0 = 0; i0 < n; i0 += kChunk) {
    step_chunk<kChunk>(x + i0, y + i0, vx + i0, vy + i0, phi + i0, std::min(kChunk, n - i0), ticks);
  }
}

}  // namespace bc
