"""What the single and vector environments share: their settings, their spaces, the core."""

from __future__ import annotations

import dataclasses

import numpy as np
from gymnasium import spaces

from . import _native

# The metrics of an ended episode, as SoundSpaces reports them.
METRIC_KEYS = ("success", "spl", "soft_spl", "sna", "distance_to_goal", "num_actions")


@dataclasses.dataclass(frozen=True)
class Settings:
    """An environment's settings (see ``AudioGoalEnv`` for each one's meaning)."""

    preset: str = "compact"
    scenes: str = "train"
    sounds: str = "train"
    depth: bool = True
    depth_size: int = 64
    extra_view: bool = False
    pointgoal: bool = False
    max_steps: int = 500
    episodes_per_scene: int = 200
    rir_cache_mb: int = 256

    def core(self, kind: str, num_envs: int, seed: int, autoreset: bool) -> _native.Core:
        """The Rust engine of ``num_envs`` environments seeded ``seed``, ``seed + 1``, ..."""
        return _native.Core(
            kind,
            _count("num_envs", num_envs),
            _text("preset", self.preset),
            _text("scenes", self.scenes),
            _text("sounds", self.sounds),
            _seed(seed),
            bool(self.depth),
            _count("depth_size", self.depth_size),
            bool(self.extra_view),
            bool(self.pointgoal),
            _count("max_steps", self.max_steps),
            _count("episodes_per_scene", self.episodes_per_scene),
            _count("rir_cache_mb", self.rir_cache_mb),
            autoreset,
        )


def _text(name: str, value: object) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str, got {type(value).__name__}")
    return value


def _count(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int, got {type(value).__name__}")
    if value < 1:
        raise ValueError(f"invalid {name} = {value}: must be at least 1")
    return int(value)


def _seed(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"seed must be an int, got {type(value).__name__}")
    if not 0 <= value < 2**64:
        raise ValueError(f"invalid seed = {value}: must be in [0, 2**64)")
    return int(value)


def seeds_of(seed: object, n: int) -> list[int] | None:
    """Gymnasium's vector seeding: an int seeds environment ``i`` with ``seed + i``; a list
    gives each its own; None keeps the environments' streams."""
    if seed is None:
        return None
    if isinstance(seed, (list, tuple)):
        if len(seed) != n:
            raise ValueError(f"invalid seed = {seed!r}: needs one seed per environment ({n})")
        return [_seed(s) for s in seed]
    first = _seed(seed)
    return [_seed(first + i) for i in range(n)]


def observation_space(core: _native.Core) -> spaces.Dict:
    """One environment's observation space: a float32 Box per field."""
    boxes = {}
    for name, shape, low in core.fields:
        high = 1.0 if name == "depth" else np.inf
        boxes[name] = spaces.Box(low=low, high=high, shape=tuple(shape), dtype=np.float32)
    return spaces.Dict(boxes)
