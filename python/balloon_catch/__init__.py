"""balloon_catch: catching a balloon in a chaotic wind field, from Python (docs/python.md).

    import balloon_catch
    env = balloon_catch.BalloonCatchEnv("paper")
    obs, info = env.reset(seed=1)          # the episode of `balloon run --seed 1`
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

The import is lean: numpy, Gymnasium (when installed) and the renderer (OpenCV) load only when the
names that need them are first used.
"""
import sys

from ._core import SceneError, planner_names, program_version
from .scenes import load_scene, scene_names

__version__ = program_version()
ENV_ID = "BalloonCatch-v0"

_lazy = {
    "BalloonCatchEnv": ("env", "BalloonCatchEnv"),
    "ResetNeeded": ("env", "ResetNeeded"),
    "Planner": ("planner", "Planner"),
    "VectorEnv": ("vector", "VectorEnv"),
    "evaluate": ("evaluation", "evaluate"),
    "Box": ("env", "Box"),
}

__all__ = ["BalloonCatchEnv", "Planner", "VectorEnv", "evaluate", "load_scene", "scene_names",
           "planner_names", "SceneError", "ResetNeeded", "Box", "ENV_ID", "register"]


def __getattr__(name):
    if name in _lazy:
        import importlib
        module, attr = _lazy[name]
        value = getattr(importlib.import_module(f".{module}", __name__), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'balloon_catch' has no attribute '{name}'")


def register():
    """Registers BalloonCatch-v0 with Gymnasium (done on import when Gymnasium is already loaded,
    and by Gymnasium itself through the package's `gymnasium.envs` entry point)."""
    from .registration import register as _register
    _register()


if "gymnasium" in sys.modules:
    register()
