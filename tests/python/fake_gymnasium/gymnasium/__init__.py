"""A test-only stand-in for the gymnasium package (not installed on the CI machine): just enough of
its names (Env, spaces.Box, error.ResetNeeded, register, registry, make) for the tests to check that
balloon_catch subclasses gymnasium.Env, uses its spaces and registers BalloonCatch-v0 when gymnasium
is importable. It checks balloon_catch's side of that code, not compatibility with real Gymnasium."""
import importlib

from . import error, spaces  # noqa: F401

registry = {}
made = []


class Env:
    metadata = {"render_modes": []}
    render_mode = None
    spec = None
    _np_random = None

    @property
    def np_random(self):
        import numpy as np
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def unwrapped(self):
        return self

    def reset(self, *, seed=None, options=None):
        import numpy as np
        if seed is not None:
            self._np_random = np.random.default_rng(seed)

    def close(self):
        pass


class _Spec:
    def __init__(self, id, entry_point, kwargs):
        self.id, self.entry_point, self.kwargs = id, entry_point, kwargs


def register(id, entry_point, **kwargs):
    if id in registry:
        raise ValueError(f"{id} registered twice")
    registry[id] = _Spec(id, entry_point, kwargs)


def make(id, **kwargs):
    spec = registry[id]
    module, name = spec.entry_point.split(":")
    env = getattr(importlib.import_module(module), name)(**kwargs)
    made.append(env)
    return env
