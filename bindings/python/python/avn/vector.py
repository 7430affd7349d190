"""The vector environments: ``n`` environments stepped in Rust threads with the GIL released.

Sub-environment ``i`` of ``VectorAudioGoalEnv(n, seed=s)`` is ``AudioGoalEnv(seed=s + i)``
(Gymnasium's seeding convention), stepped with Gymnasium's ``AutoresetMode.NEXT_STEP``: the
step after an episode ends resets that environment, ignores its action and returns the new
episode's first observation with reward 0 and ``info["reset"]`` set.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._common import METRIC_KEYS, Settings, observation_space, seeds_of


class _Vector(VectorEnv):
    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
    _kind = ""

    def __init__(self, num_envs: int, seed: int = 0, **settings: Any) -> None:
        self.settings = Settings(**settings)
        self._core = self.settings.core(self._kind, num_envs, seed, autoreset=True)
        self.num_envs = self._core.num_envs
        self.single_observation_space = observation_space(self._core)
        self.single_action_space = spaces.Discrete(self._core.num_actions)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        """Resets every environment; ``seed`` (an int ``s``: environment ``i`` gets ``s + i``;
        or one per environment) first remakes them as if made with those seeds."""
        obs, info = self._core.reset(seeds_of(seed, self.num_envs))
        return obs, _masked(info, None)

    def step(self, actions):
        """One action per environment; returns batched ``(obs, rewards, terminations,
        truncations, infos)``. ``infos`` holds arrays: ``node``, ``heading``, ``collided``,
        ``path_heading`` (a shortest path's first step, -1 on the goal),
        ``reset``, ``episode_ended`` and, for the episodes that ended, ``success``, ``spl``,
        ``soft_spl``, ``sna``, ``distance_to_goal``, ``num_actions`` (with Gymnasium's
        ``_key`` masks; NaN or -1 elsewhere)."""
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or not np.issubdtype(a.dtype, np.integer):
            raise ValueError(
                f"invalid actions = {actions!r}: need {self.num_envs} integers"
            )
        obs, rewards, terminated, truncated, info = self._core.step(a.astype(np.int64, copy=False))
        return obs, rewards, terminated, truncated, _masked(info, info["episode_ended"])

    def episodes(self) -> list[dict[str, Any] | None]:
        """Each environment's episode in progress (see ``AudioGoalEnv.episode``)."""
        return self._core.episodes()


def _masked(info: dict[str, np.ndarray], ended: np.ndarray | None) -> dict[str, np.ndarray]:
    """Gymnasium's vector info: every key with its ``_key`` mask."""
    out: dict[str, np.ndarray] = {}
    for k, v in info.items():
        out[k] = v
        if k in METRIC_KEYS:
            out["_" + k] = ended
        else:
            out["_" + k] = np.ones(len(v), dtype=bool)
    return out


class VectorAudioGoalEnv(_Vector):
    """``num_envs`` ``AudioGoalEnv`` s stepped in parallel in Rust (same arguments)."""

    _kind = "audio-goal"


class VectorWaypointEnv(_Vector):
    """``num_envs`` ``WaypointEnv`` s stepped in parallel in Rust (same arguments);
    ``infos["action_mask"]`` is ``(num_envs, 81)``."""

    _kind = "waypoint"
