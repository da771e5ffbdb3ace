"""VectorEnv: many environments of one scene stepped together in C++ across threads, with
Gymnasium's vector API (batched arrays, autoreset on the next step). docs/python.md."""
import numpy as np

from . import _core, _gym
from .env import Box, ResetNeeded, observation_layout
from .scenes import load_scene

_gymnasium = _gym.gymnasium()
_Base = getattr(getattr(_gymnasium, "vector", None), "VectorEnv", object) if _gymnasium else object
_SEED_MOD = 2 ** 64


class VectorEnv(_Base):
    """num_envs BalloonCatchEnvs of `scene` (no rendering), stepped on `threads` C++ threads (0:
    all cores). reset(seed=S) starts environment i on seed S + i, and its k-th next episode on
    S + i + k num_envs; the results never depend on `threads`. An environment whose episode ended
    is reset by the next step (its action ignored; reward 0, not terminated): Gymnasium's
    "next step" autoreset. infos hold arrays: balloon, epsilon, success, caught, tick, seed (and
    their "_key" masks)."""

    metadata = {"autoreset_mode": "NextStep", "render_modes": []}
    render_mode = None

    def __init__(self, scene="paper", num_envs=8, threads=0, reward="sparse"):
        self.scene = load_scene(scene)
        self._core = _core.Batch(self.scene, int(num_envs), int(threads), reward)
        self.num_envs = self._core.num_envs
        n = self.scene.robot_states + 6
        limit = self.scene.control_limit
        self.single_observation_space = Box(-np.inf, np.inf, shape=(n,), dtype=np.float64)
        self.single_action_space = Box(-limit, limit, shape=(4,), dtype=np.float64)
        self.observation_space = Box(-np.inf, np.inf, shape=(self.num_envs, n), dtype=np.float64)
        self.action_space = Box(np.tile(-limit, (self.num_envs, 1)), np.tile(limit, (self.num_envs, 1)),
                                shape=(self.num_envs, 4), dtype=np.float64)
        self.layout = observation_layout(self.scene.robot_states)
        self._seed = None
        self._np_random = None

    @property
    def threads(self):
        return self._core.threads

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def unwrapped(self):
        return self

    def reset(self, *, seed=None, options=None):
        if options:
            raise ValueError(f"options: {sorted(options)} (this environment takes none)")
        if seed is None:
            seed = (self._seed + self.num_envs) % _SEED_MOD if self._seed is not None else int(self.np_random.integers(0, 2 ** 63))
        elif not isinstance(seed, (int, np.integer)) or not 0 <= seed < _SEED_MOD:
            raise ValueError(f"seed: {seed!r} (expected a whole number in [0, 2^64-1])")
        self._seed = int(seed)
        self._np_random = np.random.default_rng(self._seed)
        return self._core.reset(self._seed)

    def step(self, actions):
        """actions: num_envs x 4 (a ValueError for a wrong shape, dtype or non-finite entry)."""
        try:
            return self._core.step(actions)
        except _core.ResetNeeded as e:
            raise ResetNeeded(str(e)) from None

    def close(self, **kwargs):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False
