"""Planner: one of the paper's planners (naive, ekf, ekf-pf, oracle) acting in a BalloonCatchEnv.

It follows the environment's episodes (reset with it, from the same context `balloon run` gives its
planner) and plans from the observation alone (the oracle alone also reads the true state), so that
an episode it drives is the episode of `balloon run --planner NAME`, log and all.
"""
from . import _core


class Planner:
    """planner = Planner("ekf-pf", env); action = planner.act(obs).

    settings: the planners' setting overrides by name, as `balloon run --set NAME=VALUE`
    ({"solver.iterations": 7}). Create it before env.reset() for the log to name it.
    """

    def __init__(self, name, env, settings=None):
        self._env = getattr(env, "unwrapped", env)
        settings = dict(settings or {})
        self._core = _core.Planner(name, self._env.scene, settings)
        self._settings_json = _core.overrides_json(settings)
        self._env._attach(self)
        if self._env._core.started:
            self._follow()

    @property
    def name(self):
        return self._core.name

    def _follow(self):
        self._core.reset(self._env._core)

    def act(self, obs):
        """The command for this observation (the environment's current one), within the limits."""
        if not self._env._core.started:
            from .env import ResetNeeded
            raise ResetNeeded("Planner.act() before the environment's reset()")
        return self._core.act(self._env._core, obs)

    __call__ = act

    # What it believed and planned at its last act, as numpy arrays.
    @property
    def has_estimate(self):
        """False for the planners without a filter (naive, oracle)."""
        return self._core.has_estimate

    @property
    def estimate(self):
        """z_hat(t) = [x, y, vx, vy], the EKF's estimate of the balloon."""
        return self._core.estimate

    @property
    def covariance(self):
        """Sigma(t), 4 x 4."""
        return self._core.covariance

    @property
    def goal(self):
        """Where the end effector is sent for T, [x, y]."""
        return self._core.goal

    @property
    def goal_covariance(self):
        return self._core.goal_covariance

    @property
    def particles(self):
        """The predictor's particles' final positions, N x 2 (empty without a predictor)."""
        return self._core.particles

    @property
    def p_catch(self):
        """The predicted probability that the episode ends in a catch (ekf-pf), or None."""
        return self._core.p_catch

    @property
    def plan(self):
        """The planned end-effector path for t+1..T, M x 2."""
        return self._core.plan

    def belief(self):
        """All of the above in a dict."""
        return {"estimate": self.estimate, "covariance": self.covariance, "goal": self.goal,
                "goal_covariance": self.goal_covariance, "particles": self.particles, "plan": self.plan,
                "has_estimate": self.has_estimate, "p_catch": self.p_catch}
