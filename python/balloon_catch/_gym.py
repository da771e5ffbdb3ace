"""Gymnasium if it is importable (and not switched off with BALLOON_CATCH_GYMNASIUM=0), else None:
the environments then subclass gymnasium.Env and use its spaces, or the stand-ins of _spaces."""
import os


def gymnasium():
    if os.environ.get("BALLOON_CATCH_GYMNASIUM", "1") == "0":
        return None
    try:
        import gymnasium as gym
    except ImportError:
        return None
    return gym
