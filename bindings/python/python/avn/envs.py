"""The single Gymnasium environments: ``AudioGoalEnv`` and ``WaypointEnv``."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._common import METRIC_KEYS, Settings, _seed, observation_space


class _SingleEnv(gym.Env):
    """One environment over a one-environment Rust core (no autoreset)."""

    metadata = {"render_modes": []}
    _kind = ""

    def __init__(self, seed: int = 0, **settings: Any) -> None:
        super().__init__()
        self.settings = Settings(**settings)
        self._core = self.settings.core(self._kind, 1, seed, autoreset=False)
        self.observation_space = observation_space(self._core)
        self.action_space = spaces.Discrete(self._core.num_actions)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts the next episode; ``seed`` first remakes the environment as if made with it
        (the same seed gives the same episodes). ``options`` is not used."""
        super().reset(seed=seed)
        obs, info = self._core.reset(None if seed is None else [_seed(seed)])
        return _first(obs), self._info(info)

    def step(self, action):
        """One action; returns ``(obs, reward, terminated, truncated, info)``. At the
        episode's end ``info`` holds ``success``, ``spl``, ``soft_spl``, ``sna``,
        ``distance_to_goal`` and ``num_actions``."""
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action = {action!r}: must be in {self.action_space}")
        obs, reward, terminated, truncated, info = self._core.step(
            np.array([int(action)], dtype=np.int64)
        )
        out = self._info(info)
        if info["episode_ended"][0]:
            for k in METRIC_KEYS:
                out[k] = info[k][0].item()
        return _first(obs), float(reward[0]), bool(terminated[0]), bool(truncated[0]), out

    def episode(self) -> dict[str, Any] | None:
        """The episode in progress: ``episode_id``, ``scene_id``, ``start``, ``goal``,
        ``heading``, ``sound``, ``geodesic_m``, ``num_action`` and its ``json``."""
        return self._core.episodes()[0]

    def _info(self, info: dict[str, np.ndarray]) -> dict[str, Any]:
        out: dict[str, Any] = {
            "node": int(info["node"][0]),
            "heading": int(info["heading"][0]),
            "collided": bool(info["collided"][0]),
            "path_heading": int(info["path_heading"][0]),
        }
        if "action_mask" in info:
            out["action_mask"] = info["action_mask"][0]
        return out


def _first(batch: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {k: v[0] for k, v in batch.items()}


class AudioGoalEnv(_SingleEnv):
    """SoundSpaces' AudioGoal task on avn's procedural homes.

    Actions: ``Discrete(4)``, SoundSpaces' indices: 0 STOP, 1 FORWARD (one grid step), 2 LEFT,
    3 RIGHT (90 degrees). Observations: ``spectrogram`` float32 ``(2, F, T)`` (left ear first,
    log1p magnitude; ``(2, 65, 26)`` at 16 kHz), ``depth`` float32 ``(H, W, 1)`` in ``[0, 1]``
    (with ``depth=True``), ``pointgoal`` ``(2,)`` with ``pointgoal=True`` (the goal's distance
    in metres and minus its bearing in radians, habitat's ``PointGoalSensor``; off in
    SoundSpaces' AudioGoal task), and
    ``extra_view`` ``(2, F, T)`` with ``extra_view=True`` (AFSO's positive: the same impulse
    response with a fresh source sound). Reward: SoundSpaces' (+10 on success, the change in
    geodesic distance, -0.01 per step). ``terminated``: STOP; ``truncated``: the step limit.

    Arguments: ``preset`` (``compact``, ``mp3d-like``, ``replica-like``), ``scenes`` (``train``
    64 homes, ``val`` 10, ``test`` 20), ``sounds`` (``train``, ``val``, ``test``, ``heard`` or
    ``dir:PATH`` of WAV files), ``seed``, ``depth``, ``depth_size`` (pixels), ``extra_view``,
    ``pointgoal``,
    ``max_steps``, ``episodes_per_scene`` (the episode pool, cycled in a seeded order) and
    ``rir_cache_mb`` (impulse responses kept in memory).
    """

    _kind = "audio-goal"


class WaypointEnv(_SingleEnv):
    """AV-WaN's waypoint task (Chen et al., ICLR 2021) on avn's procedural homes.

    Actions: ``Discrete(81)``, a cell of the 9 x 9 action map around the agent (row-major, the
    agent facing up; the centre, 40, is STOP); a planner walks to it in at most 10 primitive
    steps. Observations: ``spectrogram``, ``geometric_map`` float32 ``(2, 100, 100)``
    (obstacle, explored; egocentric), ``acoustic_map`` ``(20, 20)``, and ``extra_view`` with
    ``extra_view=True``. ``info["action_mask"]`` (81,) is 1 where a waypoint is not a mapped
    obstacle. The arguments are ``AudioGoalEnv``'s (the depth camera is always on: it builds
    the geometric map).
    """

    _kind = "waypoint"
