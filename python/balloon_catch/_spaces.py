"""Stand-ins for gymnasium.Env and gymnasium.spaces.Box, used when Gymnasium is not installed: the
same names, attributes and behaviour for what the environments use (docs/python.md)."""
import numpy as np


def np_random(seed=None):
    """A generator as gymnasium.utils.seeding.np_random makes it: PCG64 of SeedSequence(seed)."""
    if seed is not None and (not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed: {seed!r} (expected a non-negative int or None)")
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))


class Box:
    """A box in R^n: low <= x <= high per entry (gymnasium.spaces.Box's interface)."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low)
        self.shape = tuple(shape)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np_random()
        return self._np_random

    def seed(self, seed=None):
        self._np_random = np_random(seed)
        return [seed]

    def is_bounded(self, manner="both"):
        below, above = bool(np.all(np.isfinite(self.low))), bool(np.all(np.isfinite(self.high)))
        return {"both": below and above, "below": below, "above": above}[manner]

    def sample(self):
        """Uniform within bounded entries; normal where both bounds are infinite (as Gymnasium)."""
        out = np.empty(self.shape, dtype=self.dtype)
        bounded = np.isfinite(self.low) & np.isfinite(self.high)
        out[bounded] = self.np_random.uniform(self.low[bounded], self.high[bounded])
        out[~bounded] = self.np_random.normal(size=int((~bounded).sum()))
        return out

    def contains(self, x):
        x = np.asarray(x)
        return bool(x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __contains__(self, x):
        return self.contains(x)

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Env:
    """gymnasium.Env's frame: metadata, render_mode, spec, np_random, reset's seeding, close and
    the context manager."""

    metadata = {"render_modes": []}
    render_mode = None
    spec = None
    _np_random = None

    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random = np_random()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    @property
    def unwrapped(self):
        return self

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random = np_random(seed)

    def render(self):
        raise NotImplementedError

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False

    def __str__(self):
        return f"<{type(self).__name__} instance>"
