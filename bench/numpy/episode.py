#!/usr/bin/env python3
"""A Python + numpy implementation of one ekf-pf episode of a balloon-catch scene (issue 7's baseline).

It mirrors the C++ pipeline (planning/, app/sim/episode.cpp) on the same trials: the wind field of the
paper's Appendix II, the contact-aware balloon model, the 4-state EKF, the 300-particle goal predictor
and the control-limited iLQR of planning/control/, driven tick by tick as GoalReacher does. The truth is
stepped with the balloon model itself (no Box2D). See bench/numpy/README.md for what is simplified.

    python3 bench/numpy/episode.py --scene assets/scenes/paper.yaml --seeds 1-20 --logs /tmp/np
    python3 bench/numpy/episode.py --scene assets/scenes/paper.yaml --bench-particles

One core: the BLAS thread counts are set to 1 before numpy is imported.
"""
import os
import sys

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

try:
    import numpy as np
    import yaml
except ImportError:  # e.g. a pyenv python without them: Debian's python3-numpy lives in /usr/bin/python3
    if os.path.exists("/usr/bin/python3") and os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3"):
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    raise

import argparse
import json
import math
import time

# ------------------------------------------------------------------------------------------------
# Scene (docs/scene-format.md; the defaults are paper.yaml's)


class Scene:
    def __init__(self, path):
        with open(path) as f:
            d = yaml.safe_load(f)
        self.name = d["name"]
        self.dt = float(d["dt"])
        self.duration = float(d["duration"])
        self.ticks = int(round(self.duration / self.dt))
        self.W, self.H = map(float, d["world"]["size"])
        w = d.get("wind") or {}
        self.center = tuple(map(float, w.get("center", [self.W / 2, self.H / 2])))
        self.phi = float(w.get("phi", -1.0))
        self.phi_noise = float(w.get("phi_noise", 0.2))
        wt = w.get("weights") or {}
        self.w_circular = float(wt.get("circular", 1.0))
        self.w_central = float(wt.get("central", 1.2))
        self.w_obstacles = float(wt.get("obstacles", 1.2))
        self.friction = float(w.get("friction", 0.3))
        self.friction_law = w.get("friction_law", "paper")
        self.turbulence = float(w.get("turbulence", 0.0))
        self.softening = float(w.get("softening", 1e-4))
        self.obstacles = [(float(o["center"][0]), float(o["center"][1]), float(o["size"][0]), float(o["size"][1]))
                          for o in (d.get("obstacles") or [])]
        # Boxes as bounds (lo_x, lo_y, hi_x, hi_y).
        self.boxes = [(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2) for cx, cy, sx, sy in self.obstacles]
        r = d.get("robot") or {}
        self.base = tuple(map(float, r.get("base", [0.5, 0.5])))
        self.joints = tuple(map(float, r.get("joints", [0.785398, 2.8])))
        self.base_radius = float(r.get("base_radius", 0.25))
        self.links = tuple(map(float, r.get("links", [0.5, 0.5])))
        self.max_base_accel = float(r.get("max_base_accel", 2.0))
        self.max_joint_accel = float(r.get("max_joint_accel", 6.0))
        self.gripper = float(r.get("gripper", 0.2))
        b = d.get("balloon") or {}
        self.balloon_radius = float(b.get("radius", 0.125))
        self.balloon_start = b.get("start", "random")
        self.restitution = float(b.get("restitution", 0.5))
        self.observation_noise = float((d.get("observation") or {}).get("noise", 0.2))
        self.catch_radius = float(d.get("catch_radius", 0.3))
        c = d.get("contacts") or {}
        self.collide_obstacles = bool(c.get("balloon_obstacle", True))
        self.collide_walls = bool(c.get("balloon_wall", True))


# ------------------------------------------------------------------------------------------------
# The balloon model (planning/model/wind_field.cpp, balloon_model.cpp)


class BalloonModel:
    def __init__(self, sc):
        self.sc = sc
        self.dt = sc.dt
        self.cx, self.cy = sc.center
        self.wc, self.wcen, self.wo = sc.w_circular, sc.w_central, sc.w_obstacles
        self.mu, self.soft = sc.friction, sc.softening
        self.paper_law = sc.friction_law == "paper"
        self.oc = [(cx, cy) for cx, cy, _, _ in sc.obstacles]
        self.boxes = sc.boxes
        self.r = sc.balloon_radius
        self.e = sc.restitution
        self.W, self.H = sc.W, sc.H
        self.walls, self.obst = sc.collide_walls, sc.collide_obstacles

    # --- scalar path (the truth, the EKF), plain floats ---

    def accel(self, phi, x, y, vx, vy):
        dcx, dcy = x - self.cx, y - self.cy
        r2 = dcx * dcx + dcy * dcy
        if r2 < self.soft:
            r2 = self.soft
        s = math.sqrt(r2)
        k = phi * self.wc
        ax = k * (-dcy / s) - self.wcen * dcx
        ay = k * (dcx / s) - self.wcen * dcy
        px = py = 0.0
        for ox, oy in self.oc:
            dx, dy = x - ox, y - oy
            q = dx * dx + dy * dy
            if q < self.soft:
                q = self.soft
            px += dx / q
            py += dy / q
        ax += self.wo * px
        ay += self.wo * py
        v2 = vx * vx + vy * vy
        if self.paper_law:
            sx = (vx > 0) - (vx < 0)
            sy = (vy > 0) - (vy < 0)
            ax -= self.mu * v2 * sx
            ay -= self.mu * v2 * sy
        else:
            sp = math.sqrt(v2)
            ax -= self.mu * sp * vx
            ay -= self.mu * sp * vy
        return ax, ay

    def accel_jacobian(self, phi, x, y, vx, vy):
        """d a / d z as a (2, 4) array (sign() and the softening floor held constant)."""
        soft = self.soft
        dcx, dcy = x - self.cx, y - self.cy
        r2 = dcx * dcx + dcy * dcy
        k = phi * self.wc
        if r2 < soft:
            inv = 1.0 / math.sqrt(soft)
            j00, j01, j10, j11 = 0.0, -k * inv, k * inv, 0.0
        else:
            inv = 1.0 / math.sqrt(r2)
            inv3 = inv / r2
            j00 = k * (dcy * dcx * inv3)
            j01 = k * (-inv + dcy * dcy * inv3)
            j10 = k * (inv - dcx * dcx * inv3)
            j11 = k * (-dcx * dcy * inv3)
        j00 -= self.wcen
        j11 -= self.wcen
        for ox, oy in self.oc:
            dx, dy = x - ox, y - oy
            q = dx * dx + dy * dy
            if q < soft:
                iv = 1.0 / soft
                j00 += self.wo * iv
                j11 += self.wo * iv
            else:
                iv = 1.0 / q
                t = 2.0 * iv * iv
                j00 += self.wo * (iv - t * dx * dx)
                j01 -= self.wo * t * dx * dy
                j10 -= self.wo * t * dy * dx
                j11 += self.wo * (iv - t * dy * dy)
        if self.paper_law:
            sx = (vx > 0) - (vx < 0)
            sy = (vy > 0) - (vy < 0)
            f00, f01 = -2 * self.mu * sx * vx, -2 * self.mu * sx * vy
            f10, f11 = -2 * self.mu * sy * vx, -2 * self.mu * sy * vy
        else:
            sp = math.sqrt(vx * vx + vy * vy)
            if sp > 0:
                f00 = -self.mu * (sp + vx * vx / sp)
                f01 = f10 = -self.mu * vx * vy / sp
                f11 = -self.mu * (sp + vy * vy / sp)
            else:
                f00 = f01 = f10 = f11 = 0.0
        return np.array([[j00, j01, f00, f01], [j10, j11, f10, f11]])

    def step_smooth(self, z, phi):
        ax, ay = self.accel(phi, z[0], z[1], z[2], z[3])
        vx = z[2] + ax * self.dt
        vy = z[3] + ay * self.dt
        return [z[0] + vx * self.dt, z[1] + vy * self.dt, vx, vy]

    def jacobian(self, z, phi):
        """d z' / d z of the smooth step, (4, 4)."""
        dt = self.dt
        Ja = self.accel_jacobian(phi, z[0], z[1], z[2], z[3])
        dv = dt * Ja
        dv[0, 2] += 1.0
        dv[1, 3] += 1.0
        dp = dt * dv
        dp[0, 0] += 1.0
        dp[1, 1] += 1.0
        return np.vstack((dp, dv))

    def resolve(self, z, contacts=None):
        """Pushes z (a list, modified) out of walls and boxes, reflecting approaching velocity."""
        r, e = self.r, self.e
        x, y, vx, vy = z

        def reflect(nx, ny, depth):
            nonlocal vx, vy
            vn = vx * nx + vy * ny
            if vn < 0.0:
                j = (1.0 + e) * vn
                vx -= j * nx
                vy -= j * ny
            if contacts is not None:
                contacts.append((nx, ny, vn, depth))

        if self.walls:
            if x < r:
                d = r - x; x = r; reflect(1.0, 0.0, d)
            if x > self.W - r:
                d = x - (self.W - r); x = self.W - r; reflect(-1.0, 0.0, d)
            if y < r:
                d = r - y; y = r; reflect(0.0, 1.0, d)
            if y > self.H - r:
                d = y - (self.H - r); y = self.H - r; reflect(0.0, -1.0, d)
        if self.obst:
            for lx, ly, hx, hy in self.boxes:
                cx = min(max(x, lx), hx)
                cy = min(max(y, ly), hy)
                dx, dy = x - cx, y - cy
                d2 = dx * dx + dy * dy
                if not d2 < r * r:
                    continue
                if d2 > 0.0:
                    d = math.sqrt(d2)
                    nx, ny, depth = dx / d, dy / d, r - d
                    x, y = cx + nx * r, cy + ny * r
                else:
                    left, right, bottom, top = x - lx, hx - x, y - ly, hy - y
                    m = min(left, right, bottom, top)
                    depth = m + r
                    if m == left:
                        nx, ny, x = -1.0, 0.0, lx - r
                    elif m == right:
                        nx, ny, x = 1.0, 0.0, hx + r
                    elif m == bottom:
                        nx, ny, y = 0.0, -1.0, ly - r
                    else:
                        nx, ny, y = 0.0, 1.0, hy + r
                reflect(nx, ny, depth)
        z[0], z[1], z[2], z[3] = x, y, vx, vy
        return z

    def step(self, z, phi, contacts=None):
        return self.resolve(self.step_smooth(z, phi), contacts)

    def surface(self, sid, px, py):
        """(clearance, nx, ny) of surface sid (0..3 walls left/right/bottom/top, 4+i box i)."""
        r = self.r
        if sid == 0:
            return px - r, 1.0, 0.0
        if sid == 1:
            return (self.W - r) - px, -1.0, 0.0
        if sid == 2:
            return py - r, 0.0, 1.0
        if sid == 3:
            return (self.H - r) - py, 0.0, -1.0
        lx, ly, hx, hy = self.boxes[sid - 4]
        dx = px - min(max(px, lx), hx)
        dy = py - min(max(py, ly), hy)
        dist = math.hypot(dx, dy)
        if dist > 0.0:
            return dist - r, dx / dist, dy / dist
        left, right, bottom, top = px - lx, hx - px, py - ly, hy - py
        m = min(left, right, bottom, top)
        n = (-1.0, 0.0) if m == left else (1.0, 0.0) if m == right else (0.0, -1.0) if m == bottom else (0.0, 1.0)
        return -(m + r), n[0], n[1]

    def surfaces_near(self, px, py, rng):
        ids = (list(range(4)) if self.walls else []) + ([4 + i for i in range(len(self.boxes))] if self.obst else [])
        out = []
        for sid in ids:
            c, nx, ny = self.surface(sid, px, py)
            if c < rng and len(out) < 8:
                out.append((sid, c, nx, ny))
        return out

    # --- batch path (the particles): structure of arrays, vectorised over balloons ---

    def rollout_batch(self, X, Y, VX, VY, phi, ticks, track=None):
        """Advances the arrays in place by `ticks` ticks. phi: scalar or array. With track = i, returns
        the positions of balloon i at ticks 0..ticks, shape (ticks + 1, 2)."""
        dt, soft, wcen, wo, mu = self.dt, self.soft, self.wcen, self.wo, self.mu
        cx, cy = self.cx, self.cy
        k = phi * self.wc
        n = X.shape[0]
        t1, t2, t3, ax, ay = (np.empty(n) for _ in range(5))
        r = self.r
        path = None
        if track is not None:
            path = np.empty((ticks + 1, 2))
            path[0, 0], path[0, 1] = X[track], Y[track]
        for t in range(ticks):
            # circular + central
            np.subtract(X, cx, out=t1)                    # dcx
            np.subtract(Y, cy, out=t2)                    # dcy
            np.multiply(t1, t1, out=t3)
            np.multiply(t2, t2, out=ax)
            t3 += ax
            np.maximum(t3, soft, out=t3)
            np.sqrt(t3, out=t3)                           # s
            np.divide(t2, t3, out=ax)
            ax *= -k
            np.divide(t1, t3, out=ay)
            ay *= k
            t1 *= wcen
            t2 *= wcen
            ax -= t1
            ay -= t2
            # dispersion from each obstacle centre
            for ox, oy in self.oc:
                np.subtract(X, ox, out=t1)
                np.subtract(Y, oy, out=t2)
                np.multiply(t1, t1, out=t3)
                t3 += t2 * t2
                np.maximum(t3, soft, out=t3)
                np.divide(wo, t3, out=t3)
                t1 *= t3
                t2 *= t3
                ax += t1
                ay += t2
            # friction
            np.multiply(VX, VX, out=t3)
            t3 += VY * VY
            if self.paper_law:
                t3 *= mu
                ax -= t3 * np.sign(VX)
                ay -= t3 * np.sign(VY)
            else:
                np.sqrt(t3, out=t3)
                t3 *= mu
                ax -= t3 * VX
                ay -= t3 * VY
            # semi-implicit Euler
            ax *= dt
            ay *= dt
            VX += ax
            VY += ay
            np.multiply(VX, dt, out=ax)
            np.multiply(VY, dt, out=ay)
            X += ax
            Y += ay
            self._contacts_batch(X, Y, VX, VY, r)
            if path is not None:
                path[t + 1, 0], path[t + 1, 1] = X[track], Y[track]
        return path

    def _contacts_batch(self, X, Y, VX, VY, r):
        e1 = 1.0 + self.e
        if self.walls:
            for axis, lo, hi in ((0, r, self.W - r), (1, r, self.H - r)):
                P, V = (X, VX) if axis == 0 else (Y, VY)
                m = P < lo
                if m.any():
                    P[m] = lo
                    V[m] = np.where(V[m] < 0.0, V[m] - e1 * V[m], V[m])
                m = P > hi
                if m.any():
                    P[m] = hi
                    V[m] = np.where(V[m] > 0.0, V[m] - e1 * V[m], V[m])
        if self.obst:
            r2 = r * r
            for lx, ly, hx, hy in self.boxes:
                near = (X > lx - r) & (X < hx + r) & (Y > ly - r) & (Y < hy + r)
                if not near.any():
                    continue
                idx = np.nonzero(near)[0]
                x, y, vx, vy = X[idx], Y[idx], VX[idx], VY[idx]
                cxp = np.clip(x, lx, hx)
                cyp = np.clip(y, ly, hy)
                dx, dy = x - cxp, y - cyp
                d2 = dx * dx + dy * dy
                hit = d2 < r2
                if not hit.any():
                    continue
                idx, x, y, vx, vy, cxp, cyp, dx, dy, d2 = (a[hit] for a in (idx, x, y, vx, vy, cxp, cyp, dx, dy, d2))
                outside = d2 > 0.0
                d = np.sqrt(np.where(outside, d2, 1.0))
                nx = np.where(outside, dx / d, 0.0)
                ny = np.where(outside, dy / d, 0.0)
                xn = np.where(outside, cxp + nx * r, x)
                yn = np.where(outside, cyp + ny * r, y)
                if not outside.all():  # centre inside the box: leave through the nearest face
                    ins = ~outside
                    left, right, bottom, top = x - lx, hx - x, y - ly, hy - y
                    m = np.minimum(np.minimum(left, right), np.minimum(bottom, top))
                    cl = ins & (m == left)
                    cr = ins & ~cl & (m == right)
                    cb = ins & ~cl & ~cr & (m == bottom)
                    ct = ins & ~cl & ~cr & ~cb
                    nx = np.where(cl, -1.0, np.where(cr, 1.0, nx))
                    ny = np.where(cb, -1.0, np.where(ct, 1.0, ny))
                    xn = np.where(cl, lx - r, np.where(cr, hx + r, xn))
                    yn = np.where(cb, ly - r, np.where(ct, hy + r, yn))
                vn = vx * nx + vy * ny
                j = np.where(vn < 0.0, e1 * vn, 0.0)
                X[idx], Y[idx] = xn, yn
                VX[idx], VY[idx] = vx - j * nx, vy - j * ny


# ------------------------------------------------------------------------------------------------
# EKF (planning/estimation/ekf.cpp): 4 states, phi fixed at phi_told


def _ncdf(x):
    return 0.5 * math.erfc(-x / math.sqrt(2.0))


def _npdf(x):
    return math.exp(-0.5 * x * x) * 0.3989422804014327


class BalloonEkf:
    Q_POS, Q_VEL = 1e-3, 1e-2
    GATE = 18.4668
    SIGMA_FLOOR = 1e-3
    REINIT_AFTER = 5
    HSTEP = 1e-6
    SO_CAP = 1.0
    RANGE_SIGMAS = 3.0
    POS_INFL, VEL_INFL = 4.0, 1.0

    def __init__(self, model, sc, phi_told, second_order=True, contact_remedy=True):
        self.m, self.sc, self.phi = model, sc, phi_told
        self.noise = sc.observation_noise
        qv = self.Q_VEL + sc.turbulence ** 2 * sc.dt
        self.Q0 = np.diag([self.Q_POS, self.Q_POS, qv, qv])
        self.second_order, self.contact_remedy = second_order, contact_remedy
        self.initialized = False
        self.rejected_in_a_row = 0
        self.x = np.zeros(4)
        self.P = np.eye(4)
        self.rejections = 0
        self.reinits = 0
        dt = sc.dt
        self.scale = np.array([dt * dt, dt * dt, dt, dt])
        self.axis = np.array([0, 1, 0, 1])
        self.I4 = np.eye(4)

    def sigma_at(self, p_base, px, py):
        return max(self.noise * math.hypot(p_base[0] - px, p_base[1] - py), self.SIGMA_FLOOR)

    def _init(self, o, p_base):
        s = self.sigma_at(p_base, o[0], o[1])
        self.x = np.array(o, dtype=float)
        self.P = (s * s) * np.eye(4)
        self.initialized = True
        self.rejected_in_a_row = 0

    def _repair(self):
        try:
            np.linalg.cholesky(self.P)
        except np.linalg.LinAlgError:
            w, V = np.linalg.eigh(0.5 * (self.P + self.P.T))
            self.P = (V * np.maximum(w, 1e-10)) @ V.T

    def _hessians(self, z):
        h, m, phi = self.HSTEP, self.m, self.phi
        H = np.empty((2, 4, 4))
        for j in range(4):
            zp = list(z); zp[j] += h
            zm = list(z); zm[j] -= h
            D = (m.accel_jacobian(phi, *zp) - m.accel_jacobian(phi, *zm)) / (2.0 * h)
            H[:, :, j] = D
        return 0.5 * (H + H.transpose(0, 2, 1))

    def predict(self):
        m, P = self.m, self.P
        z = self.x.tolist()
        F = m.jacobian(z, self.phi)
        Q = self.Q0.copy()
        zs = m.step_smooth(z, self.phi)
        if self.second_order:
            Ha = self._hessians(z)
            HP = Ha @ P                                   # (2, 4, 4)
            tr = np.einsum("aij,bji->ab", HP, HP)         # tr(HP_a HP_b)
            b = 0.5 * self.scale * np.trace(HP, axis1=1, axis2=2)[self.axis]
            C = 0.5 * np.outer(self.scale, self.scale) * tr[np.ix_(self.axis, self.axis)]
            P1 = F @ P @ F.T + Q
            tr1, trC = np.trace(P1), np.trace(C)
            if not trC <= self.SO_CAP * tr1:
                C *= self.SO_CAP * tr1 / trC if trC > 0 else 0.0
            sd = np.sqrt(np.maximum(np.diag(P1), 0.0))
            b = np.clip(np.where(np.isfinite(b), b, 0.0), -sd, sd)
            if np.isfinite(C).all():
                Q += C
            zs = [zs[i] + b[i] for i in range(4)]
        contacts = []
        zn = m.resolve(list(zs), contacts)
        if self.contact_remedy:
            e = m.e
            P_s = F @ P @ F.T + Q
            for nx, ny, vn, _ in contacts:
                if vn < 0.0:
                    n = np.array([nx, ny])
                    Cm = np.eye(4)
                    Cm[2:, 2:] -= (1.0 + e) * np.outer(n, n)
                    F = Cm @ F
            sig = math.sqrt(P_s[0, 0] + P_s[1, 1])
            for sid, c, nx, ny in m.surfaces_near(zs[0], zs[1], self.RANGE_SIGMAS * sig):
                n = np.array([nx, ny])
                nnT = np.outer(n, n)
                var_n = n @ P_s[:2, :2] @ n
                p = _ncdf(-c / math.sqrt(var_n)) if var_n > 0 else (1.0 if c < 0 else 0.0)
                if c < 0.0:
                    q = 1.0 - p
                    Q[:2, :2] += q * self.POS_INFL * c * c * nnT
                else:
                    cn, nnx, nny = m.surface(sid, z[0], z[1])
                    nn = np.array([nnx, nny])
                    var_now = nn @ P[:2, :2] @ nn
                    p_now = _ncdf(-cn / math.sqrt(var_now)) if var_now > 0 else (1.0 if cn < 0 else 0.0)
                    q = max(p - p_now, 0.0)
                vn = zs[2] * nx + zs[3] * ny
                var_vn = n @ P_s[2:, 2:] @ n
                a2 = vn * vn if vn < 0 else 0.0
                if var_vn > 0:
                    sdv = math.sqrt(var_vn)
                    a2 = (vn * vn + var_vn) * _ncdf(-vn / sdv) - vn * sdv * _npdf(vn / sdv)
                Q[2:, 2:] += q * self.VEL_INFL * (1.0 + e) ** 2 * a2 * nnT
        self.x = np.array(zn)
        Pn = F @ P @ F.T + Q
        self.P = 0.5 * (Pn + Pn.T)
        self._repair()

    def update(self, o, p_base):
        if not self.initialized:
            self._init(o, p_base)
            return True
        s = self.sigma_at(p_base, self.x[0], self.x[1])
        nu = o - self.x
        S = self.P + (s * s) * self.I4
        S = 0.5 * (S + S.T)
        try:
            L = np.linalg.cholesky(S)
        except np.linalg.LinAlgError:
            ok, nis = False, float("inf")
        else:
            w = np.linalg.solve(L, nu)
            nis = float(w @ w)
            ok = math.isfinite(nis) and nis <= self.GATE
        if not ok:
            self.rejections += 1
            self.rejected_in_a_row += 1
            if self.rejected_in_a_row >= self.REINIT_AFTER:
                self._init(o, p_base)
                self.reinits += 1
            return False
        K = np.linalg.solve(S, self.P).T                  # P H^T S^-1 (H = I)
        self.x = self.x + K @ nu
        IKH = self.I4 - K
        Pn = IKH @ self.P @ IKH.T + (s * s) * (K @ K.T)
        self.P = 0.5 * (Pn + Pn.T)
        self._repair()
        self.rejected_in_a_row = 0
        return True

    def step(self, o, p_base):
        if self.initialized:
            self.predict()
        return self.update(o, p_base)


# ------------------------------------------------------------------------------------------------
# Particle goal predictor (planning/estimation/goal_predictor.cpp)


class ParticlePredictor:
    def __init__(self, model, n, rng):
        self.m, self.n, self.rng = model, n, rng
        self.buf = [np.empty(n + 1) for _ in range(4)]

    def predict(self, z, P, phi, ticks):
        """Goal = mean final position of n particles from N(z, P) (phi known: variance 0), and the
        path of the mean z rolled through the model (it rides along as particle n)."""
        n = self.n
        Ps = 0.5 * (P + P.T)
        try:
            S = np.linalg.cholesky(Ps)
        except np.linalg.LinAlgError:
            w, V = np.linalg.eigh(Ps)
            S = V * np.sqrt(np.maximum(w, 0.0))
        xi = self.rng.standard_normal((4, n))
        samples = z[:, None] + S @ xi
        X, Y, VX, VY = self.buf
        X[:n], Y[:n], VX[:n], VY[:n] = samples
        X[n], Y[n], VX[n], VY[n] = z
        path = self.m.rollout_batch(X, Y, VX, VY, phi, ticks, track=n)
        goal = np.array([X[:n].mean(), Y[:n].mean()])
        return goal, path


# ------------------------------------------------------------------------------------------------
# Robot model and costs (planning/model/robot_model.cpp, planning/control/robot_cost.cpp)


class Robot:
    def __init__(self, sc):
        self.l1, self.l2 = sc.links
        self.r = sc.base_radius
        self.gripper = sc.gripper
        self.limit = np.array([sc.max_base_accel, sc.max_base_accel, sc.max_joint_accel, sc.max_joint_accel])
        self.x0 = np.array([sc.base[0], sc.base[1], sc.joints[0], sc.joints[1], 0, 0, 0, 0], dtype=float)

    def ee(self, x):
        t1, t12 = x[..., 2], x[..., 2] + x[..., 3]
        return np.stack((x[..., 0] + self.l1 * np.cos(t1) + self.l2 * np.cos(t12),
                         x[..., 1] + self.l1 * np.sin(t1) + self.l2 * np.sin(t12)), axis=-1)

    def ee_jacobian(self, x):
        t1, t12 = x[2], x[2] + x[3]
        s1, c1, s12, c12 = math.sin(t1), math.cos(t1), math.sin(t12), math.cos(t12)
        l1, l2 = self.l1, self.l2
        return np.array([[1.0, 0.0, -l1 * s1 - l2 * s12, -l2 * s12],
                         [0.0, 1.0, l1 * c1 + l2 * c12, l2 * c12]])


def robot_step(x, u, dt):
    v = x[4:] + dt * u
    return np.concatenate((x[:4] + dt * v, v))


class Cost:
    """J = sum_t<N lambda |u_t|^2 + sum_t<=N [b(p_t) + avoid_t(x_t)] + w_T |FK(x_N) - goal|^2,
    vectorised over the nodes of a trajectory."""
    LAMBDA_U, W_T, W_OBS, OBS_CLEAR, W_WALL, WALL_CLEAR = 1e-3, 100.0, 5000.0, 0.05, 5000.0, 0.05

    def __init__(self, robot, sc):
        self.rb = robot
        self.rects = [(cx, cy, sx / 2, sy / 2) for cx, cy, sx, sy in sc.obstacles]
        self.obs_margin = robot.r + self.OBS_CLEAR
        self.wall_lo = robot.r + self.WALL_CLEAR
        self.size = np.array([sc.W, sc.H])
        self.avoid = None            # (M, 2) path, ticks 0..M-1 of the solve
        self.avoid_margin = self.avoid_weight = self.arm_margin = 0.0

    def set_avoid(self, path, margin, weight, arm_margin):
        self.avoid, self.avoid_margin, self.avoid_weight, self.arm_margin = path, margin, weight, arm_margin

    # -- base hinges: obstacles (signed distance to the rectangle) and walls --
    def base_terms(self, P, derivs):
        M = P.shape[0]
        val = np.zeros(M)
        g = np.zeros((M, 2)) if derivs else None
        h = np.zeros((M, 2, 2)) if derivs else None
        w = self.W_OBS
        for cx, cy, hx, hy in self.rects:
            dx, dy = P[:, 0] - cx, P[:, 1] - cy
            qx, qy = np.abs(dx) - hx, np.abs(dy) - hy
            mx = np.maximum(qx, qy)
            act = mx < self.obs_margin
            if not act.any():
                continue
            corner = (qx > 0) & (qy > 0)
            d = np.where(corner, np.hypot(qx, qy), mx)
            gap = self.obs_margin - d
            act &= gap > 0
            if not act.any():
                continue
            gap = np.where(act, gap, 0.0)
            val += w * gap * gap
            if derivs:
                sx, sy = np.where(dx >= 0, 1.0, -1.0), np.where(dy >= 0, 1.0, -1.0)
                dd = np.where(corner, d, 1.0)
                xface = ~corner & (qx >= qy)
                gx = np.where(corner, sx * qx / dd, np.where(xface, sx, 0.0))
                gy = np.where(corner, sy * qy / dd, np.where(xface, 0.0, sy))
                a = act.astype(float)
                g[:, 0] -= 2 * w * gap * gx
                g[:, 1] -= 2 * w * gap * gy
                h[:, 0, 0] += 2 * w * a * gx * gx
                h[:, 0, 1] += 2 * w * a * gx * gy
                h[:, 1, 0] += 2 * w * a * gx * gy
                h[:, 1, 1] += 2 * w * a * gy * gy
        w = self.W_WALL
        lo = self.wall_lo
        for k in range(2):
            below = lo - P[:, k]
            above = P[:, k] - (self.size[k] - lo)
            for s, viol in ((-1.0, below), (1.0, above)):
                act = viol > 0
                if act.any():
                    v = np.where(act, viol, 0.0)
                    val += w * v * v
                    if derivs:
                        g[:, k] += s * 2 * w * v
                        h[:, k, k] += 2 * w * act
        return val, g, h

    # -- the moving obstacle: base disc and arm segments keep off the balloon's predicted path --
    def avoid_terms(self, X, C, derivs):
        """At nodes X (M, 8) against path points C (M, 2): value (M,), grad (M, 4), hess (M, 4, 4)."""
        M = X.shape[0]
        w = self.avoid_weight
        val = np.zeros(M)
        g = np.zeros((M, 4)) if derivs else None
        h = np.zeros((M, 4, 4)) if derivs else None
        # base disc
        d = X[:, :2] - C
        dist = np.hypot(d[:, 0], d[:, 1])
        hh = self.avoid_margin - dist
        act = hh > 0
        if act.any():
            hh = np.where(act, hh, 0.0)
            val += w * hh * hh
            if derivs:
                big = dist > 1e-12
                n = np.where(big[:, None], d / np.where(big, dist, 1.0)[:, None], np.array([1.0, 0.0]))
                g[:, :2] -= 2 * w * hh[:, None] * n
                h[:, :2, :2] += 2 * w * act[:, None, None] * n[:, :, None] * n[:, None, :]
        if self.arm_margin > 0:
            self._arm_terms(X, C, w, val, g, h, derivs)
        return val, g, h

    def _arm_terms(self, X, C, w, val, g, h, derivs):
        rb = self.rb
        l1, l2 = rb.l1, max(rb.l2 - rb.gripper, 0.0)
        reach = l1 + l2 + self.arm_margin + 1e-9
        dd = X[:, :2] - C
        near = dd[:, 0] ** 2 + dd[:, 1] ** 2 <= reach * reach
        if not near.any():
            return
        idx = np.nonzero(near)[0]
        Xn, Cn = X[idx], C[idx]
        m = idx.shape[0]
        t1, t12 = Xn[:, 2], Xn[:, 2] + Xn[:, 3]
        dir1 = np.stack((np.cos(t1), np.sin(t1)), 1)
        dir12 = np.stack((np.cos(t12), np.sin(t12)), 1)
        perp1 = np.stack((-dir1[:, 1], dir1[:, 0]), 1)
        perp12 = np.stack((-dir12[:, 1], dir12[:, 0]), 1)
        base = Xn[:, :2]
        elbow = base + l1 * dir1
        hand = elbow + l2 * dir12
        Jb = np.zeros((m, 2, 4)); Jb[:, 0, 0] = 1.0; Jb[:, 1, 1] = 1.0
        Je = Jb.copy(); Je[:, :, 2] = l1 * perp1
        Jh = Je.copy(); Jh[:, :, 2] += l2 * perp12; Jh[:, :, 3] = l2 * perp12
        segs = [(base, elbow, Jb, Je)] + ([(elbow, hand, Je, Jh)] if l2 > 0 else [])
        for a, b, Ja, Jbb in segs:
            ab = b - a
            len2 = (ab * ab).sum(1)
            s = np.clip(((Cn - a) * ab).sum(1) / np.where(len2 > 0, len2, 1.0), 0.0, 1.0)
            s = np.where(len2 > 0, s, 0.0)
            d = a + s[:, None] * ab - Cn
            dist = np.hypot(d[:, 0], d[:, 1])
            hh = self.arm_margin - dist
            act = hh > 0
            if not act.any():
                continue
            hh = np.where(act, hh, 0.0)
            val[idx] += w * hh * hh
            if derivs:
                big = dist > 1e-12
                n = np.where(big[:, None], d / np.where(big, dist, 1.0)[:, None], np.array([1.0, 0.0]))
                J = (1.0 - s)[:, None, None] * Ja + s[:, None, None] * Jbb
                gq = np.einsum("mij,mi->mj", J, n)
                g[idx] -= 2 * w * hh[:, None] * gq
                h[idx] += 2 * w * act[:, None, None] * gq[:, :, None] * gq[:, None, :]

    def total(self, X, U, goal):
        """J of trajectories X (B, N+1, 8), U (B, N, 4): (B,)."""
        B, M = X.shape[0], X.shape[1]
        J = self.LAMBDA_U * (U * U).sum(axis=(1, 2))
        J += self.base_terms(X[:, :, :2].reshape(-1, 2), False)[0].reshape(B, M).sum(1)
        e = self.rb.ee(X[:, -1]) - goal
        J += self.W_T * (e * e).sum(1)
        if self.avoid is not None:
            m = min(M, self.avoid.shape[0])
            C = np.broadcast_to(self.avoid[:m], (B, m, 2)).reshape(-1, 2)
            J += self.avoid_terms(X[:, :m].reshape(-1, 8), C, False)[0].reshape(B, m).sum(1)
        return J

    def derivatives(self, X, goal):
        """l_x (N+1, 8) and the position block of l_xx (N+1, 4, 4) of the state costs at every node."""
        M = X.shape[0]
        lx = np.zeros((M, 8))
        lqq = np.zeros((M, 4, 4))
        _, g, h = self.base_terms(X[:, :2], True)
        lx[:, :2] = g
        lqq[:, :2, :2] = h
        if self.avoid is not None:
            m = min(M, self.avoid.shape[0])
            _, ga, ha = self.avoid_terms(X[:m], self.avoid[:m], True)
            k = ga.shape[0]
            lx[:k, :4] += ga
            lqq[:k] += ha
        xN = X[-1]
        e = self.rb.ee(xN) - goal
        Jf = self.rb.ee_jacobian(xN)
        lx[-1, :4] += 2 * self.W_T * (Jf.T @ e)
        lqq[-1] += 2 * self.W_T * (Jf.T @ Jf)
        return lx, lqq


# ------------------------------------------------------------------------------------------------
# Box-QP (planning/control/box_qp.hpp): projected Newton; fast path when the unconstrained optimum is
# inside the box (then it is the QP's solution and every dimension is free).


def box_qp(H, g, G, lower, upper, x0):
    """min 0.5 x^T H x + g^T x on lower <= x <= upper, and the feedback gain -H_ff^-1 G (zero rows where
    clamped). Returns (x, K) or None if H is not positive definite on the free set."""
    try:
        np.linalg.cholesky(H)
    except np.linalg.LinAlgError:
        return None
    sol = np.linalg.solve(H, np.concatenate((g[:, None], G), axis=1))
    xu = -sol[:, 0]
    if (xu >= lower).all() and (xu <= upper).all():
        return xu, -sol[:, 1:]
    Hinv = np.linalg.inv(H)
    # projected Newton, as the C++
    obj = lambda v: float(v @ g + 0.5 * v @ H @ v)
    x = np.minimum(np.maximum(x0, lower), upper)
    value = old = obj(x)
    free_inv, fmask_fact = None, None

    def free_inverse(f):
        if f.all():
            return Hinv
        ff = np.outer(f, f)
        Hm = H * ff + np.diag(1.0 - f)
        try:
            np.linalg.cholesky(Hm)
        except np.linalg.LinAlgError:
            return None
        return np.linalg.inv(Hm) * ff

    for it in range(100):
        if it > 0 and old - value < 1e-12 * abs(old):
            break
        old = value
        grad = g + H @ x
        f = ~(((x == lower) & (grad > 0)) | ((x == upper) & (grad < 0)))
        if not f.any():
            break
        if fmask_fact is None or (f != fmask_fact).any():
            free_inv = free_inverse(f.astype(float))
            if free_inv is None:
                return None
            fmask_fact = f
        if np.linalg.norm(grad * f) < 1e-10:
            break
        xc = np.where(f, 0.0, x)
        search = -free_inv @ (g + H @ xc) - np.where(f, x, 0.0)
        sdotg = float(search @ grad)
        if sdotg >= 0:
            break
        step = 1.0
        cand = np.minimum(np.maximum(x + step * search, lower), upper)
        cv = obj(cand)
        found = True
        while (cv - value) / (step * sdotg) < 0.1:
            step *= 0.6
            if step < 1e-22:
                found = False
                break
            cand = np.minimum(np.maximum(x + step * search, lower), upper)
            cv = obj(cand)
        if not found:
            break
        x, value = cand, cv
    grad = g + H @ x
    f = ~(((x == lower) & (grad > 0)) | ((x == upper) & (grad < 0)))
    if fmask_fact is None or (f != fmask_fact).any():
        free_inv = free_inverse(f.astype(float))
        if free_inv is None:
            return None
    return x, -free_inv @ G


# ------------------------------------------------------------------------------------------------
# iLQR (planning/control/ilqr.cpp)


class Ilqr:
    TOL_ABS, TOL_REL = 1e-6, 1e-4
    LS_STEPS, LS_ACCEPT = 10, 1e-4
    MU_MIN, MU_MAX, MU_F = 1e-6, 1e10, 1.6
    MU_LOWER_ABOVE, MU_RAISE_BELOW = 0.5, 0.1

    def __init__(self, robot, cost, dt, max_iterations=10):
        self.rb, self.cost, self.dt = robot, cost, dt
        self.max_iterations = max_iterations
        self.lim = robot.limit
        self.A = np.eye(8); self.A[:4, 4:] = dt * np.eye(4)
        self.B = np.vstack((dt * dt * np.eye(4), dt * np.eye(4)))
        self.AT, self.BT = self.A.T.copy(), self.B.T.copy()
        self.AB = np.hstack((self.A, self.B))
        self.ABT = self.AB.T.copy()
        self.alphas = [0.5 ** i for i in range(self.LS_STEPS)]
        self.two_lambda = 2.0 * cost.LAMBDA_U

    def rollout(self, x0, U):
        N = U.shape[0]
        X = np.empty((N + 1, 8))
        X[0] = x0
        dt = self.dt
        # x(t+1) = A x + B u is linear: cumulative sums give every node at once
        V = x0[4:] + dt * np.cumsum(U, axis=0)
        Q = x0[:4] + dt * np.cumsum(V, axis=0)
        X[1:, :4], X[1:, 4:] = Q, V
        return X

    def forward(self, x0, X, U, k, K, alphas, goal):
        """Rollouts of u = clip(U + alpha k + K (x - X)) for each alpha at once: (Xn, Un, J) with a
        leading axis over the alphas."""
        N = U.shape[0]
        nA = len(alphas)
        al = np.asarray(alphas)[:, None, None]
        # u_t = c_t + K_t x_t, c_t = U_t + alpha k_t - K_t X_t
        c = U[None] + al * k[None] - np.einsum("tij,tj->ti", K, X[:N])[None]
        Xn = np.empty((nA, N + 1, 8))
        Un = np.empty((nA, N, 4))
        Xn[:, 0] = x0
        lim, nlim = self.lim, -self.lim
        AT, BT = self.AT, self.BT
        KT = K.transpose(0, 2, 1)
        x = Xn[:, 0]
        for t in range(N):
            u = c[:, t] + x @ KT[t]
            np.maximum(u, nlim, out=u)
            np.minimum(u, lim, out=u)
            Un[:, t] = u
            x = x @ AT + u @ BT
            Xn[:, t + 1] = x
        return Xn, Un, self.cost.total(Xn, Un, goal)

    def backward(self, X, U, k, K, goal, mu):
        """Riccati-like pass with the box-QP per node. With AB = [A B] (8 x 12) and
        W = AB^T Vxx AB + blockdiag(l_xx, 2 lambda I), Qxx, Qux, Quu are blocks of W; the value update
        for any k, K is Vxx = G^T W G, Vx = G^T (q + W[:, u] k) with G = [I; K]."""
        N = U.shape[0]
        lx, lqq = self.cost.derivatives(X, goal)
        AB, ABT = self.AB, self.ABT
        tl = self.two_lambda
        lim = self.lim
        Vx = lx[N].copy()
        Vxx = np.zeros((8, 8)); Vxx[:4, :4] = lqq[N]
        dV1 = dV2 = 0.0
        G = np.zeros((12, 8)); G[:8] = np.eye(8)
        tlI = tl * np.eye(4)
        muI = mu * np.eye(4)
        for t in range(N - 1, -1, -1):
            u = U[t]
            q = ABT @ Vx
            q[:8] += lx[t]
            q[8:] += tl * u
            W = ABT @ Vxx @ AB
            W[:4, :4] += lqq[t]
            W[8:, 8:] += tlI
            Qu = q[8:]
            res = box_qp(W[8:, 8:] + muI, Qu, W[8:, :8], -lim - u, lim - u, k[t])
            if res is None:
                return None
            kt, Kt = res
            k[t], K[t] = kt, Kt
            G[8:] = Kt
            wk = W[:, 8:] @ kt
            Vx = G.T @ (q + wk)
            Vxx = G.T @ W @ G
            Vxx = 0.5 * (Vxx + Vxx.T)
            dV1 += float(kt @ Qu)
            dV2 += 0.5 * float(kt @ wk[8:])
        if not (math.isfinite(dV1) and math.isfinite(dV2)):
            return None
        return dV1, dV2

    def solve(self, x0, goal, horizon, initial, max_iterations=None):
        """Returns (controls (N, 4), cost, failed)."""
        cap = self.max_iterations if max_iterations is None else max_iterations
        N = horizon
        U = np.zeros((N, 4))
        if initial is not None and len(initial):
            m = min(len(initial), N)
            U[:m] = initial[:m]
        np.minimum(np.maximum(U, -self.lim), self.lim, out=U)
        k = np.zeros((N, 4))
        K = np.zeros((N, 4, 8))
        X = self.rollout(x0, U)
        J = float(self.cost.total(X[None], U[None], goal)[0])
        if not math.isfinite(J):
            return U, J, True
        mu, dmu, f = 0.0, 1.0, self.MU_F
        probed = False
        failed = False
        for _ in range(cap):
            r = self.backward(X, U, k, K, goal, mu)
            if r is None:
                dmu = max(dmu * f, f); mu = max(mu * dmu, self.MU_MIN)
                if mu > self.MU_MAX:
                    failed = True
                    break
                continue
            dV1, dV2 = r
            expected_full = -(dV1 + dV2)
            if expected_full < self.TOL_ABS + self.TOL_REL * abs(J):
                if mu == 0.0 or probed:
                    break
                probed = True
                mu, dmu = 0.0, 1.0
                continue
            # Line search on alpha = 1, 1/2, 1/4, ...: the first accepted wins. alpha = 1 alone first
            # (usually accepted on warm ticks); if not, the other alphas as one batch of rollouts.
            accepted = False
            for batch in (self.alphas[:1], self.alphas[1:]):
                Xb, Ub, Jb = self.forward(x0, X, U, k, K, batch, goal)
                for i, alpha in enumerate(batch):
                    Jn = float(Jb[i])
                    expected = -(alpha * dV1 + alpha * alpha * dV2)
                    ratio = (J - Jn) / expected if expected > 0 else (1.0 if Jn < J else -1.0)
                    if math.isfinite(Jn) and ratio > self.LS_ACCEPT:
                        accepted = True
                        Xn, Un = Xb[i], Ub[i]
                        break
                if accepted:
                    break
            if not accepted:
                dmu = max(dmu * f, f); mu = max(mu * dmu, self.MU_MIN)
                if mu > self.MU_MAX:
                    failed = True
                    break
                continue
            X, U = Xn, Un
            J_old, J = J, Jn
            probed = False
            if alpha >= self.MU_LOWER_ABOVE:
                dmu = min(dmu / f, 1.0 / f); mu *= dmu
                if mu < self.MU_MIN:
                    mu = 0.0
            elif alpha <= self.MU_RAISE_BELOW:
                dmu = max(dmu * f, f); mu = max(mu * dmu, self.MU_MIN)
            if alpha == 1.0 and J_old - J < self.TOL_REL * abs(J_old):
                break
        return U, J, failed

    # --- multi-start (solve_multistart, reach_guess) ---

    def _min_energy(self, n, q0, v0, eqs, direction, out):
        dt = self.dt
        t = np.arange(n)
        m = len(eqs)
        Cm = np.zeros((3, n))
        d = np.zeros(3)
        for i, (tick, vel, value) in enumerate(eqs):
            Cm[i] = np.where(t < tick, dt if vel else dt * dt * (tick - t), 0.0)
            d[i] = value - (v0 if vel else q0 + tick * dt * v0)
        G = Cm @ Cm.T
        for i in range(m, 3):
            G[i, i] = 1.0
        G += np.eye(3) * 1e-12 * (1.0 + np.trace(G))
        y = np.linalg.solve(G, d)
        out += np.outer(Cm[:m].T @ y[:m], direction)

    def reach_guess(self, x0, goal, n, offset):
        out = np.zeros((n, 4))
        stop = (n, True, 0.0)
        for j in range(2):
            dvec = np.zeros(4); dvec[2 + j] = 1.0
            self._min_energy(n, 0.0, x0[6 + j], [stop], dvec, out)
        X = self.rollout(x0, out)
        xe = X[-1]
        target = goal - (self.rb.ee(xe) - xe[:2])
        along = target - x0[:2]
        length = float(np.hypot(*along))
        e_al = along / length if length > 1e-9 else np.array([1.0, 0.0])
        e_left = np.array([-e_al[1], e_al[0]])
        v0 = x0[4:6]
        dvec = np.zeros(4); dvec[:2] = e_al
        self._min_energy(n, 0.0, float(v0 @ e_al), [(n, False, length), stop], dvec, out)
        dvec = np.zeros(4); dvec[:2] = e_left
        if offset != 0.0 and n >= 4:
            eqs = [(n // 2, False, offset), (n, False, 0.0), stop]
        else:
            eqs = [(n, False, 0.0), stop]
        self._min_energy(n, 0.0, float(v0 @ e_left), eqs, dvec, out)
        return np.clip(out, -self.lim, self.lim)

    def solve_multistart(self, x0, goal, n, initial, detours=2, offset=0.8, cand_iters=10):
        cap = min(cand_iters, self.max_iterations)
        U, J, failed = self.solve(x0, goal, n, initial, cap)
        best = None if failed else (J, U)
        for i in range(0, detours + 1):
            side = 1.0 if i % 2 == 1 else -1.0
            off = 0.0 if i == 0 else side * offset * ((i + 1) // 2)
            U, J, failed = self.solve(x0, goal, n, self.reach_guess(x0, goal, n, off), cap)
            if not failed and (best is None or J < best[0]):
                best = (J, U)
        if best is None:
            return U, J, True
        return self.solve(x0, goal, n, best[1], self.max_iterations)


# ------------------------------------------------------------------------------------------------
# One episode (app/sim/episode.cpp + planners.cpp EkfPfPlanner + goal_reacher.cpp)


def run_episode(sc, trial, args):
    model = BalloonModel(sc)
    robot = Robot(sc)
    cost = Cost(robot, sc)
    ilqr = Ilqr(robot, cost, sc.dt, max_iterations=args.iterations)
    rng = np.random.default_rng(trial["seed"])
    ekf = BalloonEkf(model, sc, trial["phi_told"], second_order=not args.first_order,
                     contact_remedy=not args.no_contact_remedy)
    pred = ParticlePredictor(model, args.particles, np.random.default_rng([trial["seed"], 1]))
    balloon_margin = robot.r + sc.balloon_radius + 0.1
    arm_margin = sc.balloon_radius + 0.02 + 0.05
    T = sc.ticks
    z = list(trial["start"])                  # the true balloon
    x = robot.x0.copy()
    plan = None
    xi = trial.get("noise")                   # (T, 4) standard normals of the observations, or None
    for t in range(T):
        # observe
        sigma = sc.observation_noise * math.hypot(x[0] - z[0], x[1] - z[1])
        w = xi[t] if xi is not None else rng.standard_normal(4)
        o = np.array(z) + sigma * w
        # estimate, predict the goal and the path to keep clear of
        ekf.step(o, x[:2])
        ticks_left = T - t
        if ekf.initialized:
            goal, path = pred.predict(ekf.x, ekf.P, ekf.phi, ticks_left)
            cost.set_avoid(path, balloon_margin, 5000.0, arm_margin)
        else:
            goal = robot.ee(x)
            cost.avoid = None
        # plan: shrinking horizon, warm start shifted by one tick, multi-start every 10 ticks
        horizon = max(ticks_left, 1)
        init = plan[1:] if plan is not None else None
        if not args.no_multistart and t % 10 == 0:
            U, J, failed = ilqr.solve_multistart(x, goal, horizon, init)
        else:
            U, J, failed = ilqr.solve(x, goal, horizon, init)
        if failed:
            if init is not None and len(init):
                plan = np.vstack((init, np.zeros((max(horizon - len(init), 0), 4))))
            else:  # brake
                v = x[4:].copy()
                plan = np.zeros((horizon, 4))
                for i in range(horizon):
                    plan[i] = np.clip(-v / sc.dt, -robot.limit, robot.limit)
                    v += plan[i] * sc.dt
        else:
            plan = U
        u = np.clip(plan[0], -robot.limit, robot.limit)
        # the world: robot by its linear model, balloon by the balloon model under the true phi
        x = robot_step(x, u, sc.dt)
        z = model.step(z, trial["phi_true"])
        if sc.turbulence > 0:
            s = sc.turbulence * math.sqrt(sc.dt)
            z[2] += s * rng.standard_normal()
            z[3] += s * rng.standard_normal()
    ee = robot.ee(x)
    eps = math.hypot(ee[0] - z[0], ee[1] - z[1])
    return eps, eps <= sc.catch_radius


# ------------------------------------------------------------------------------------------------
# Trials


def parse_seeds(s):
    out = []
    for part in s.split(","):
        if "-" in part:
            a, b = part.split("-")
            out.extend(range(int(a), int(b) + 1))
        elif part:
            out.append(int(part))
    return out


def load_trial(sc, seed, logs, noise_from_log):
    if logs:
        path = os.path.join(logs, f"seed{seed}.jsonl")
        if not os.path.exists(path):
            sys.exit(f"episode.py: {path} missing; make it with\n  build/release/app/balloon run --scene "
                     f"{args_scene} --planner ekf-pf --seed {seed} --log {path} --quiet --force")
        with open(path) as f:
            lines = [json.loads(l) for l in f]
        head = lines[0]
        ticks = [l for l in lines if l.get("type") == "tick"]
        t0 = ticks[0]
        trial = {"seed": seed, "start": [float(v) for v in t0["balloon"]], "phi_true": float(head["phi_true"]),
                 "phi_told": float(head["phi_told"]), "robot": t0["robot"],
                 "ours_eps": next((l["epsilon"] for l in lines if l.get("type") == "summary"), None)}
        if noise_from_log:
            # The standard normals our World drew: (o - z) / sigma at each tick (Box2D's truth).
            xi = np.empty((sc.ticks, 4))
            for k, tk in enumerate(ticks[:sc.ticks]):
                zt, ot, rt = np.array(tk["balloon"]), np.array(tk["observation"], dtype=float), tk["robot"]
                sg = sc.observation_noise * math.hypot(rt[0] - zt[0], rt[1] - zt[1])
                xi[k] = (ot - zt) / sg if sg > 0 else 0.0
            trial["noise"] = xi
        return trial
    # No log: the scene's rules, with numpy's generator (not our binary's draws).
    rng = np.random.default_rng([seed, 7])
    if sc.balloon_start != "random":
        start = [float(v) for v in sc.balloon_start]
    else:
        while True:
            py, px = rng.uniform(0.5, sc.H - 0.5), rng.uniform(0.5, sc.W - 0.5)
            ok = math.hypot(px - sc.base[0], py - sc.base[1]) >= 1.0 and all(
                math.hypot(px - cx, py - cy) >= 0.6 for cx, cy, _, _ in sc.obstacles)
            if ok:
                break
        start = [px, py, rng.normal(0, 0.2), rng.normal(0, 0.2)]
    return {"seed": seed, "start": start, "phi_true": sc.phi,
            "phi_told": float(rng.normal(sc.phi, sc.phi_noise * abs(sc.phi))), "ours_eps": None}


def bench_particles(sc, reps):
    """Particle rollouts from the first-tick belief of a paper-like start, ticks = T."""
    model = BalloonModel(sc)
    z = np.array([4.2, 1.3, 0.1, -0.1])
    s = 0.2 * math.hypot(z[0] - sc.base[0], z[1] - sc.base[1])
    P = s * s * np.eye(4)
    T = sc.ticks
    for n in (300, 60000):
        rng = np.random.default_rng(1)
        times = []
        r = max(3, reps if n == 300 else max(3, reps // 10))
        for _ in range(r):
            X, Y, VX, VY = z[:, None] + np.linalg.cholesky(P) @ rng.standard_normal((4, n))
            X, Y, VX, VY = (np.ascontiguousarray(a) for a in (X, Y, VX, VY))
            c0 = time.process_time()
            model.rollout_batch(X, Y, VX, VY, sc.phi, T)
            times.append(time.process_time() - c0)
        med = sorted(times)[len(times) // 2]
        print(f"particle rollout {n} particles x {T} ticks: median {med * 1e3:.2f} ms CPU "
              f"({n * T / med / 1e6:.2f} M particle-steps/s, {r} runs)")


args_scene = ""


def main():
    global args_scene
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--seeds", default="1-20")
    ap.add_argument("--logs", help="directory of our binary's logs seedN.jsonl (start, phi true/told, noise)")
    ap.add_argument("--noise", choices=("log", "rng"), default="log",
                    help="observation noise: the normals our World drew (from the log), or numpy's")
    ap.add_argument("--particles", type=int, default=300)
    ap.add_argument("--iterations", type=int, default=7, help="iLQR iterations per tick")
    ap.add_argument("--no-multistart", action="store_true")
    ap.add_argument("--first-order", action="store_true", help="EKF without the second-order terms")
    ap.add_argument("--no-contact-remedy", action="store_true")
    ap.add_argument("--bench-particles", action="store_true", help="only the particle micro-benchmark")
    ap.add_argument("--reps", type=int, default=30)
    args = ap.parse_args()
    args_scene = args.scene
    sc = Scene(args.scene)
    if args.bench_particles:
        bench_particles(sc, args.reps)
        return
    seeds = parse_seeds(args.seeds)
    trials = [load_trial(sc, s, args.logs, args.noise == "log") for s in seeds]
    print(f"numpy {np.__version__}, scene {sc.name}, ekf-pf, {args.particles} particles, "
          f"{args.iterations} iLQR iterations/tick, multistart {'off' if args.no_multistart else 'on'}, "
          f"trials from {'logs ' + args.logs if args.logs else 'the scene rules (numpy RNG)'}")
    print(f"{'seed':>4} {'eps':>8} {'success':>7} {'cpu_s':>7} {'wall_s':>7} {'ours_eps':>8}")
    total_cpu = total_wall = 0.0
    eps_all, succ = [], 0
    for tr in trials:
        c0, w0 = time.process_time(), time.perf_counter()
        eps, ok = run_episode(sc, tr, args)
        c1, w1 = time.process_time(), time.perf_counter()
        total_cpu += c1 - c0
        total_wall += w1 - w0
        eps_all.append(eps)
        succ += ok
        ours = f"{tr['ours_eps']:.4f}" if tr.get("ours_eps") is not None else "-"
        print(f"{tr['seed']:>4} {eps:8.4f} {str(ok):>7} {c1 - c0:7.2f} {w1 - w0:7.2f} {ours:>8}", flush=True)
    n = len(trials)
    print(f"success rate {succ}/{n} = {100.0 * succ / n:.1f} %, mean eps {sum(eps_all) / n:.4f} m")
    print(f"total CPU {total_cpu:.2f} s (wall {total_wall:.2f} s): {n / total_cpu:.3f} episodes per CPU second")


if __name__ == "__main__":
    main()
