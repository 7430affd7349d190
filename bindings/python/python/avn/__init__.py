"""avn's simulator from Python.

SoundSpaces' AudioGoal task on avn's procedural homes with binaural room acoustics (no dataset
download), as Gymnasium environments stepped in Rust:

- ``AudioGoalEnv``: four primitive actions (STOP, FORWARD, LEFT, RIGHT), observations
  ``spectrogram`` (2 x F x T), ``depth`` (H x W x 1), optionally ``pointgoal`` (2,).
- ``WaypointEnv``: AV-WaN's task, 81 waypoints on a 9 x 9 action map walked by a planner;
  observations ``spectrogram``, ``geometric_map``, ``acoustic_map``; ``info["action_mask"]``.
- ``VectorAudioGoalEnv`` / ``VectorWaypointEnv``: ``n`` of them stepped in Rust threads with the
  GIL released, batched NumPy arrays out.
"""

import gymnasium as _gym

from ._native import __version__
from .envs import AudioGoalEnv, WaypointEnv
from .vector import VectorAudioGoalEnv, VectorWaypointEnv

__all__ = [
    "AudioGoalEnv",
    "WaypointEnv",
    "VectorAudioGoalEnv",
    "VectorWaypointEnv",
    "__version__",
]

for _name, _entry in (("avn/AudioGoal-v0", "avn:AudioGoalEnv"), ("avn/Waypoint-v0", "avn:WaypointEnv")):
    if _name not in _gym.registry:
        _gym.register(_name, entry_point=_entry)
