"""A Python episode against the same episode run in Rust through avn-env's own types
(`examples/dump_episode.rs`, not the bindings' code): every observation, reward, flag and
metric equal bit for bit."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import avn

CRATE = Path(__file__).resolve().parents[1]


def rust_episode(kind, seed, settings, episode_json, actions):
    cmd = [
        "cargo", "run", "--quiet", "--release", "--locked", "--example", "dump_episode", "--",
        kind, str(seed), settings["scenes"], settings["sounds"], str(settings.get("depth_size", 64)),
        str(settings.get("max_steps", 500)), episode_json, ",".join(map(str, actions)),
    ]
    out = subprocess.run(cmd, cwd=CRATE, check=True, capture_output=True, text=True,
                         env={**os.environ, "CARGO_TERM_COLOR": "never"})
    return json.loads(out.stdout)


def f32(bits):
    return np.array(bits, dtype=np.uint32).view(np.float32)


def f64(bits):
    return np.array([bits], dtype=np.uint64).view(np.float64)[0]


def compare(py_obs, rust_obs, info=None):
    for key, bits in rust_obs.items():
        if key == "action_mask":
            ours = info["action_mask"]
        elif key == "depth" and not bits:
            assert "depth" not in py_obs
            continue
        else:
            ours = py_obs[key]
        expected = f32(bits)
        assert ours.dtype == np.float32 and ours.size == expected.size, key
        assert np.array_equal(ours.ravel().view(np.uint32), expected.view(np.uint32)), key


@pytest.mark.parametrize("kind,cls,n_actions", [("audio-goal", avn.AudioGoalEnv, 4),
                                                ("waypoint", avn.WaypointEnv, 81)])
def test_a_python_episode_is_the_rust_episode(kind, cls, n_actions, small):
    seed = 9
    # Every field the Rust side dumps, the point goal included.
    env = cls(seed=seed, **small, **({"pointgoal": True} if kind == "audio-goal" else {}))
    obs, info = env.reset()
    episode = env.episode()
    rng = np.random.default_rng(3)
    py_steps = []
    for _ in range(300):
        a = int(rng.integers(1, n_actions)) if n_actions == 4 else int(rng.integers(0, n_actions))
        if n_actions == 4 and rng.random() < 0.02:
            a = 0
        step = env.step(a)
        py_steps.append((a, step))
        if step[2] or step[3]:
            break
    actions = [a for a, _ in py_steps]
    rust = rust_episode(kind, seed, small, episode["json"], actions)
    assert len(rust) == len(actions) + 1
    compare(obs, rust[0]["obs"], info)
    for (a, (o, r, term, trunc, inf)), ref in zip(py_steps, rust[1:]):
        compare(o, ref["obs"], inf)
        assert np.float32(r).view(np.uint32) == np.uint32(ref["reward"])
        assert (term, trunc) == (ref["terminated"], ref["truncated"])
        if ref["metrics"] is None:
            assert "spl" not in inf
        else:
            for k in ("success", "spl", "soft_spl", "sna", "distance_to_goal"):
                assert inf[k] == f64(ref["metrics"][k]), k
            assert inf["num_actions"] == ref["metrics"]["num_actions"]
    assert py_steps[-1][1][2] or py_steps[-1][1][3] or len(py_steps) == 300
