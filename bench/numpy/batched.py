#!/usr/bin/env python3
"""The batched numpy peer of issue 21: ekf-pf episodes of a scene stepped many at a time, in lockstep.

Where episode.py runs one episode at a time (vectorised over particles and over the nodes of a
trajectory), this is what a Python user would write for throughput: a batch of episodes (40 by
default) advanced tick by tick together, every array carrying the episodes as its leading axis.

- the particles of every episode (300 each) and the episodes' EKF means are one array through the
  balloon model's batch path, each with its own phi;
- iLQR solves all the episodes' problems (the same shrinking horizon in lockstep) as one batch:
  the costs and their derivatives over episodes x nodes, the backward pass over nodes with batched
  8x8 / 12x12 algebra and a batched box-QP, the line search's rollouts over episodes x step sizes;
- 2 iterations a tick, 8 on the first; on restart ticks (every 10, tick 0 included) the multi-start:
  the given plan, the straight reach guess and detours of +-0.8 m, the 4 candidates of every episode
  solved as one batch of 4 x 40 problems, and each episode keeps its cheapest;
- the truth (the balloon model under phi_true, with the scene's turbulence) and the robot's linear
  model, batched.

Sequential where the algorithm is (the ticks, the nodes of the backward pass and of the feedback
rollout) and where this peer stays simple: the EKF is episode.py's, called once per episode a tick
(its share of the time is printed). The trials follow the scene's rules with numpy's generator, as
episode.py without --logs. bench/numpy/README.md says what is simplified against the C++.

    /usr/bin/python3 bench/numpy/batched.py --scene assets/scenes/paper.yaml --episodes 40

One core: the BLAS thread counts are set to 1 before numpy is imported (episode.py does it).
"""
import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import episode as ep  # noqa: E402  (sets the BLAS threads, imports numpy)

np = ep.np


class BatchCost:
    """episode.py's Cost over a batch of problems: each with its own goal and balloon path."""

    def __init__(self, robot, sc):
        self.c = ep.Cost(robot, sc)
        self.rb = robot
        self.goal = None   # (B, 2)
        self.path = None   # (B, M, 2); a path far away where an episode has none
        self.margin = robot.r + sc.balloon_radius + 0.1
        self.arm_margin = sc.balloon_radius + 0.02 + 0.05
        self.weight = 5000.0
        self.c.set_avoid(None, self.margin, self.weight, self.arm_margin)

    def total(self, X, U, rows):
        """J of X (B', N+1, 8), U (B', N, 4) for problems `rows` (B',) of the batch."""
        Bp, M = X.shape[0], X.shape[1]
        c = self.c
        J = c.LAMBDA_U * (U * U).sum(axis=(1, 2))
        J += c.base_terms(X[:, :, :2].reshape(-1, 2), False)[0].reshape(Bp, M).sum(1)
        e = self.rb.ee(X[:, -1]) - self.goal[rows]
        J += c.W_T * (e * e).sum(1)
        m = min(M, self.path.shape[1])
        C = self.path[rows, :m].reshape(-1, 2)
        J += c.avoid_terms(X[:, :m].reshape(-1, 8), C, False)[0].reshape(Bp, m).sum(1)
        return J

    def derivatives(self, X):
        """l_x (B, N+1, 8) and the position block of l_xx (B, N+1, 4, 4) at every node."""
        B, M = X.shape[0], X.shape[1]
        c = self.c
        lx = np.zeros((B, M, 8))
        lqq = np.zeros((B, M, 4, 4))
        _, g, h = c.base_terms(X[:, :, :2].reshape(-1, 2), True)
        lx[:, :, :2] = g.reshape(B, M, 2)
        lqq[:, :, :2, :2] = h.reshape(B, M, 2, 2)
        m = min(M, self.path.shape[1])
        _, ga, ha = c.avoid_terms(X[:, :m].reshape(-1, 8), self.path[:, :m].reshape(-1, 2), True)
        lx[:, :m, :4] += ga.reshape(B, m, 4)
        lqq[:, :m] += ha.reshape(B, m, 4, 4)
        xN = X[:, -1]
        e = self.rb.ee(xN) - self.goal
        t1, t12 = xN[:, 2], xN[:, 2] + xN[:, 3]
        l1, l2 = self.rb.l1, self.rb.l2
        Jf = np.zeros((B, 2, 4))
        Jf[:, 0, 0] = Jf[:, 1, 1] = 1.0
        Jf[:, 0, 2] = -l1 * np.sin(t1) - l2 * np.sin(t12)
        Jf[:, 0, 3] = -l2 * np.sin(t12)
        Jf[:, 1, 2] = l1 * np.cos(t1) + l2 * np.cos(t12)
        Jf[:, 1, 3] = l2 * np.cos(t12)
        lx[:, -1, :4] += 2 * c.W_T * np.einsum("bij,bi->bj", Jf, e)
        lqq[:, -1] += 2 * c.W_T * np.einsum("bij,bik->bjk", Jf, Jf)
        return lx, lqq


def batch_box_qp(H, g, G, lower, upper, sweeps=4):
    """min 0.5 x^T H x + g^T x on lower <= x <= upper for a batch: H (B, 4, 4), g (B, 4), G (B, 4, 8),
    lower/upper (B, 4). The unconstrained Newton step where it lies in the box (then it is the QP's
    solution); elsewhere a few projected-Newton sweeps on the free set (no line search: a
    simplification of box_qp.hpp). Returns x, K = -H_ff^-1 G (zero rows where clamped) and ok (B,),
    False where H is not positive definite."""
    B, n = g.shape
    ok = np.linalg.eigvalsh(H)[:, 0] > 0.0
    Hs = np.where(ok[:, None, None], H, np.eye(n))
    Hinv = np.linalg.inv(Hs)
    x = -np.einsum("bij,bj->bi", Hinv, g)
    K = -np.matmul(Hinv, G)
    out = (x < lower) | (x > upper)
    rows = np.nonzero(out.any(1) & ok)[0]
    if rows.size:
        h, gg, lo, hi = Hs[rows], g[rows], lower[rows], upper[rows]
        xr = np.clip(x[rows], lo, hi)
        eye = np.eye(n)
        for _ in range(sweeps):
            grad = gg + np.einsum("bij,bj->bi", h, xr)
            free = ~(((xr <= lo) & (grad > 0)) | ((xr >= hi) & (grad < 0)))
            f = free.astype(float)
            ff = f[:, :, None] * f[:, None, :]
            Hm = h * ff + eye * (1.0 - f)[:, None, :]
            xc = np.where(free, 0.0, xr)
            rhs = -(gg + np.einsum("bij,bj->bi", h, xc)) * f
            xr = np.clip(np.linalg.solve(Hm, rhs[:, :, None])[:, :, 0] + xc, lo, hi)
        grad = gg + np.einsum("bij,bj->bi", h, xr)
        free = ~(((xr <= lo) & (grad > 0)) | ((xr >= hi) & (grad < 0)))
        f = free.astype(float)
        ff = f[:, :, None] * f[:, None, :]
        Hm = h * ff + eye * (1.0 - f)[:, None, :]
        x[rows] = xr
        K[rows] = -np.matmul(np.linalg.inv(Hm) * ff, G[rows])
    return x, K, ok


class BatchIlqr:
    """episode.py's Ilqr (the same constants, damping schedule, convergence tests and line search)
    over a batch of problems with one horizon."""

    def __init__(self, robot, cost, dt):
        self.rb, self.cost, self.dt = robot, cost, dt
        self.one = ep.Ilqr(robot, cost.c, dt)   # its constants, matrices and reach guess
        o = self.one
        self.AB, self.ABT, self.lim = o.AB, o.ABT, robot.limit
        self.alphas = np.array(o.alphas)

    def rollout(self, x0, U):
        dt = self.dt
        V = x0[:, None, 4:] + dt * np.cumsum(U, axis=1)
        Q = x0[:, None, :4] + dt * np.cumsum(V, axis=1)
        X = np.empty((U.shape[0], U.shape[1] + 1, 8))
        X[:, 0] = x0
        X[:, 1:, :4], X[:, 1:, 4:] = Q, V
        return X

    def forward(self, x0, X, U, k, K, alphas, rows):
        """Rollouts of u = clip(U + alpha k + K (x - X)), one per row of `rows` with its alpha."""
        N = U.shape[1]
        Xr, Ur, kr, Kr = X[rows], U[rows], k[rows], K[rows]
        c = Ur + alphas[:, None, None] * kr - np.einsum("btij,btj->bti", Kr, Xr[:, :N])
        Xn = np.empty_like(Xr)
        Un = np.empty_like(Ur)
        x = x0[rows].copy()
        Xn[:, 0] = x
        lim, nlim = self.lim, -self.lim
        AT, BT = self.one.AT, self.one.BT
        KT = Kr.transpose(0, 1, 3, 2)
        for t in range(N):
            u = c[:, t] + np.einsum("bi,bij->bj", x, KT[:, t])
            np.maximum(u, nlim, out=u)
            np.minimum(u, lim, out=u)
            Un[:, t] = u
            x = x @ AT + u @ BT
            Xn[:, t + 1] = x
        return Xn, Un, self.cost.total(Xn, Un, rows)

    def backward(self, X, U, k, K, mu):
        B, N = U.shape[0], U.shape[1]
        lx, lqq = self.cost.derivatives(X)
        AB, ABT = self.AB, self.ABT
        tl = self.one.two_lambda
        lim = self.lim
        Vx = lx[:, N].copy()
        Vxx = np.zeros((B, 8, 8))
        Vxx[:, :4, :4] = lqq[:, N]
        dV1, dV2 = np.zeros(B), np.zeros(B)
        ok = np.ones(B, dtype=bool)
        G = np.zeros((B, 12, 8))
        G[:, :8] = np.eye(8)
        muI = mu[:, None, None] * np.eye(4)
        for t in range(N - 1, -1, -1):
            u = U[:, t]
            q = Vx @ AB
            q[:, :8] += lx[:, t]
            q[:, 8:] += tl * u
            W = ABT @ Vxx @ AB
            W[:, :4, :4] += lqq[:, t]
            W[:, 8:, 8:] += tl * np.eye(4)
            Qu = q[:, 8:]
            kt, Kt, good = batch_box_qp(W[:, 8:, 8:] + muI, Qu, W[:, 8:, :8], -lim - u, lim - u)
            ok &= good
            k[:, t], K[:, t] = kt, Kt
            G[:, 8:] = Kt
            wk = np.einsum("bij,bj->bi", W[:, :, 8:], kt)
            Vx = np.einsum("bij,bi->bj", G, q + wk)
            Vxx = G.transpose(0, 2, 1) @ W @ G
            Vxx = 0.5 * (Vxx + Vxx.transpose(0, 2, 1))
            dV1 += (kt * Qu).sum(1)
            dV2 += 0.5 * (kt * wk[:, 8:]).sum(1)
        ok &= np.isfinite(dV1) & np.isfinite(dV2)
        return dV1, dV2, ok

    def solve(self, x0, U0, iterations):
        """Solves the batch from the guesses U0 (B, N, 4): (U, J, failed), each over the batch."""
        o = self.one
        B, N = U0.shape[0], U0.shape[1]
        U = np.clip(U0, -self.lim, self.lim)
        k = np.zeros((B, N, 4))
        K = np.zeros((B, N, 4, 8))
        X = self.rollout(x0, U)
        J = self.cost.total(X, U, np.arange(B))
        failed = ~np.isfinite(J)
        done = failed.copy()
        mu, dmu = np.zeros(B), np.ones(B)
        probed = np.zeros(B, dtype=bool)
        f = o.MU_F

        def raise_mu(m):
            dmu[m] = np.maximum(dmu[m] * f, f)
            mu[m] = np.maximum(mu[m] * dmu[m], o.MU_MIN)

        for _ in range(iterations):
            if done.all():
                break
            dV1, dV2, ok = self.backward(X, U, k, K, mu)
            bad = ~done & ~ok
            raise_mu(bad)
            over = bad & (mu > o.MU_MAX)
            failed |= over
            done |= over
            live = ~done & ok
            expected_full = -(dV1 + dV2)
            small = live & (expected_full < o.TOL_ABS + o.TOL_REL * np.abs(J))
            stop = small & ((mu == 0.0) | probed)
            done |= stop
            probe = small & ~stop
            probed[probe] = True
            mu[probe], dmu[probe] = 0.0, 1.0
            search = np.nonzero(live & ~small)[0]
            if search.size == 0:
                continue
            # Line search: alpha = 1 for every problem at once, then the nine shorter steps of the
            # rejected ones as one batch; each takes its first accepted step.
            alpha_acc = np.zeros(B)
            Jn_acc = np.full(B, np.inf)
            Xacc, Uacc = X.copy(), U.copy()
            todo = search
            for batch in (self.alphas[:1], self.alphas[1:]):
                if todo.size == 0:
                    break
                rows = np.repeat(todo, batch.size)
                al = np.tile(batch, todo.size)
                Xb, Ub, Jb = self.forward(x0, X, U, k, K, al, rows)
                expected = -(al * dV1[rows] + al * al * dV2[rows])
                ratio = np.where(expected > 0, (J[rows] - Jb) / np.where(expected > 0, expected, 1.0),
                                 np.where(Jb < J[rows], 1.0, -1.0))
                acc = np.isfinite(Jb) & (ratio > o.LS_ACCEPT)
                acc2 = acc.reshape(todo.size, batch.size)
                first = np.argmax(acc2, axis=1)
                got = acc2[np.arange(todo.size), first]
                pick = np.arange(todo.size) * batch.size + first
                for i in np.nonzero(got)[0]:
                    b, j = todo[i], pick[i]
                    alpha_acc[b], Jn_acc[b] = al[j], Jb[j]
                    Xacc[b], Uacc[b] = Xb[j], Ub[j]
                todo = todo[~got]
            rejected = todo
            raise_mu(np.isin(np.arange(B), rejected))
            over = np.isin(np.arange(B), rejected) & (mu > o.MU_MAX)
            failed |= over
            done |= over
            acc_rows = np.setdiff1d(search, rejected)
            if acc_rows.size == 0:
                continue
            X[acc_rows], U[acc_rows] = Xacc[acc_rows], Uacc[acc_rows]
            J_old = J[acc_rows].copy()
            J[acc_rows] = Jn_acc[acc_rows]
            probed[acc_rows] = False
            a = alpha_acc[acc_rows]
            low = acc_rows[a >= o.MU_LOWER_ABOVE]
            dmu[low] = np.minimum(dmu[low] / f, 1.0 / f)
            mu[low] *= dmu[low]
            mu[low] = np.where(mu[low] < o.MU_MIN, 0.0, mu[low])
            raise_mu(np.isin(np.arange(B), acc_rows[a <= o.MU_RAISE_BELOW]))
            conv = acc_rows[(a == 1.0) & (J_old - J[acc_rows] < o.TOL_REL * np.abs(J_old))]
            done[conv] = True
        return U, J, failed


def robot_step(x, u, dt):
    v = x[:, 4:] + dt * u
    return np.concatenate((x[:, :4] + dt * v, v), axis=1)


def run_batch(sc, trials, args, seed):
    B, n, T = len(trials), args.particles, sc.ticks
    model = ep.BalloonModel(sc)
    robot = ep.Robot(sc)
    cost = BatchCost(robot, sc)
    ilqr = BatchIlqr(robot, cost, sc.dt)
    rng = np.random.default_rng([seed, 3])
    ekfs = [ep.BalloonEkf(model, sc, tr["phi_told"]) for tr in trials]
    phi_told = np.array([tr["phi_told"] for tr in trials])
    phi_true = np.array([tr["phi_true"] for tr in trials])
    # The particles of every episode, then the episodes' means, in one array; phi per particle.
    phi_p = np.concatenate((np.repeat(phi_told, n), phi_told))
    P = [np.empty(B * n + B) for _ in range(4)]
    Z = np.array([tr["start"] for tr in trials], dtype=float)   # the true balloons (B, 4)
    x = np.tile(robot.x0, (B, 1))
    plan = np.zeros((B, T, 4))
    far = np.full(2, 1.0e6)
    ekf_cpu = 0.0
    for t in range(T):
        left = T - t
        sigma = sc.observation_noise * np.hypot(x[:, 0] - Z[:, 0], x[:, 1] - Z[:, 1])
        obs = Z + sigma[:, None] * rng.standard_normal((B, 4))
        c0 = time.process_time()
        for b in range(B):
            ekfs[b].step(obs[b], x[b, :2])
        ekf_cpu += time.process_time() - c0
        # particles of all episodes from N(z_b, P_b), the means riding along
        init = np.array([e.initialized for e in ekfs])
        xi = rng.standard_normal((B, 4, n))
        for b, e in enumerate(ekfs):
            z, S = (e.x, np.linalg.cholesky(0.5 * (e.P + e.P.T))) if e.initialized else (Z[b], np.zeros((4, 4)))
            s = z[:, None] + S @ xi[b]
            for i in range(4):
                P[i][b * n:(b + 1) * n] = s[i]
                P[i][B * n + b] = z[i]
        path = np.empty((B, left + 1, 2))
        path[:, 0, 0], path[:, 0, 1] = P[0][B * n:], P[1][B * n:]
        for k in range(left):
            model.rollout_batch(P[0], P[1], P[2], P[3], phi_p, 1)
            path[:, k + 1, 0], path[:, k + 1, 1] = P[0][B * n:], P[1][B * n:]
        goal = np.stack((P[0][:B * n].reshape(B, n).mean(1), P[1][:B * n].reshape(B, n).mean(1)), 1)
        ee = robot.ee(x)
        goal[~init] = ee[~init]
        path[~init] = far
        # plan: 8 iterations on the first tick, 2 after; multi-start on restart ticks
        iters = args.first_iterations if t == 0 else args.iterations
        guess = np.zeros((B, left, 4))
        guess[:, :left - 1] = plan[:, 1:left]
        if t % args.restart_every == 0:
            offsets = [0.0, 0.8, -0.8]
            cands = [guess] + [np.stack([ilqr.one.reach_guess(x[b], goal[b], left, off) for b in range(B)])
                               for off in offsets]
            C = len(cands)
            cost.goal, cost.path = np.tile(goal, (C, 1)), np.tile(path, (C, 1, 1))
            U, J, failed = ilqr.solve(np.tile(x, (C, 1)), np.concatenate(cands), iters)
            J = np.where(failed, np.inf, J).reshape(C, B)
            best = np.argmin(J, axis=0)
            U = U.reshape(C, B, left, 4)[best, np.arange(B)]
            failed = ~np.isfinite(J[best, np.arange(B)])
        else:
            cost.goal, cost.path = goal, path
            U, J, failed = ilqr.solve(x, guess, iters)
        plan = np.where(failed[:, None, None], guess, U)
        u = np.clip(plan[:, 0], -robot.limit, robot.limit)
        x = robot_step(x, u, sc.dt)
        model.rollout_batch(Z[:, 0], Z[:, 1], Z[:, 2], Z[:, 3], phi_true, 1)
        if sc.turbulence > 0:
            Z[:, 2:] += sc.turbulence * math.sqrt(sc.dt) * rng.standard_normal((B, 2))
    eps = np.hypot(*(robot.ee(x) - Z[:, :2]).T)
    return eps, ekf_cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--episodes", type=int, default=40, help="episodes in total")
    ap.add_argument("--batch", type=int, default=40, help="episodes stepped in lockstep")
    ap.add_argument("--seed", type=int, default=1, help="first trial seed")
    ap.add_argument("--particles", type=int, default=300)
    ap.add_argument("--iterations", type=int, default=2, help="iLQR iterations a tick")
    ap.add_argument("--first-iterations", type=int, default=8, help="iLQR iterations on the first tick")
    ap.add_argument("--restart-every", type=int, default=10, help="ticks between multi-start solves")
    args = ap.parse_args()
    sc = ep.Scene(args.scene)
    seeds = list(range(args.seed, args.seed + args.episodes))
    trials = [ep.load_trial(sc, s, None, False) for s in seeds]
    print(f"numpy {np.__version__}, scene {sc.name}, ekf-pf batched: {args.episodes} episodes, {args.batch} "
          f"in lockstep, {args.particles} particles, {args.first_iterations} then {args.iterations} iLQR "
          f"iterations a tick, multi-start every {args.restart_every} ticks")
    cpu = wall = ekf = 0.0
    eps_all = []
    for i in range(0, len(trials), args.batch):
        c0, w0 = time.process_time(), time.perf_counter()
        eps, ekf_cpu = run_batch(sc, trials[i:i + args.batch], args, seeds[i])
        c1, w1 = time.process_time(), time.perf_counter()
        cpu, wall, ekf = cpu + c1 - c0, wall + w1 - w0, ekf + ekf_cpu
        eps_all.extend(eps.tolist())
        print(f"batch of {len(eps)}: {int((eps <= sc.catch_radius).sum())} caught, mean eps {eps.mean():.4f} m, "
              f"{c1 - c0:.2f} CPU-s", flush=True)
    n = len(eps_all)
    caught = sum(e <= sc.catch_radius for e in eps_all)
    print(f"success rate {caught}/{n} = {100.0 * caught / n:.1f} %, mean eps {sum(eps_all) / n:.4f} m")
    print(f"EKF share {100.0 * ekf / cpu:.0f} % of the CPU time")
    print(f"total CPU {cpu:.2f} s (wall {wall:.2f} s): {n / cpu:.3f} episodes per CPU second")


if __name__ == "__main__":
    main()
