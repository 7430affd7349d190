"""The single environments: Gymnasium's checker, determinism, seeding, errors."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import avn

ENVS = [avn.AudioGoalEnv, avn.WaypointEnv]


def run(env, actions, seed=None):
    """Resets (with `seed`) and takes `actions`, resetting at each episode's end."""
    out = [env.reset(seed=seed)]
    for a in actions:
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            out.append(env.reset())
    return out


def assert_same(a, b):
    assert type(a) is type(b)
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            assert_same(a[k], b[k])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_same(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape
        assert np.array_equal(a.view(np.uint8), b.view(np.uint8))  # bit for bit
    else:
        assert a == b


@pytest.mark.parametrize("cls", ENVS)
def test_gymnasium_check_env_passes(cls, small):
    env = cls(seed=3, **small)
    check_env(env, skip_render_check=True)


def test_audio_goal_spaces_are_soundspaces():
    env = avn.AudioGoalEnv(scenes="val", episodes_per_scene=2)
    space = env.observation_space
    assert space["spectrogram"].shape == (2, 65, 26)
    assert space["depth"].shape == (64, 64, 1)
    assert "pointgoal" not in space.spaces  # off, as in SoundSpaces' AudioGoal task
    assert avn.AudioGoalEnv(pointgoal=True, scenes="val").observation_space["pointgoal"].shape == (2,)
    assert env.action_space == gym.spaces.Discrete(4)
    obs, info = env.reset()
    assert space.contains(obs)
    assert set(info) == {"node", "heading", "collided", "path_heading"}
    assert env.episode()["num_action"] >= 1


def test_waypoint_has_81_actions_and_a_mask(small):
    env = avn.WaypointEnv(**small)
    assert env.action_space == gym.spaces.Discrete(81)
    obs, info = env.reset()
    assert info["action_mask"].shape == (81,)
    assert info["action_mask"][40] == 1.0  # STOP, the centre
    assert obs["geometric_map"].shape == (2, 100, 100)
    assert obs["acoustic_map"].shape == (20, 20)


def test_extra_view_is_a_second_spectrogram(small):
    env = avn.AudioGoalEnv(extra_view=True, **small)
    obs, _ = env.reset(seed=1)
    assert obs["extra_view"].shape == obs["spectrogram"].shape
    assert not np.array_equal(obs["extra_view"], obs["spectrogram"])
    no_depth = avn.AudioGoalEnv(depth=False, **small)
    assert "depth" not in no_depth.observation_space.spaces


@pytest.mark.parametrize("cls", ENVS)
def test_same_seed_same_bits(cls, small):
    rng = np.random.default_rng(0)
    actions = [int(a) for a in rng.integers(1, 4 if cls is avn.AudioGoalEnv else 81, 40)]
    a = run(cls(seed=5, **small), actions)
    b = run(cls(seed=5, **small), actions)
    assert_same(a, b)
    c = run(cls(seed=6, **small), actions)
    with pytest.raises(AssertionError):
        assert_same(a, c)


def test_reset_with_a_seed_remakes_the_environment(small):
    actions = [1, 1, 2, 1, 3, 1, 1, 0, 1, 2]
    fresh = run(avn.AudioGoalEnv(seed=11, **small), actions)
    env = avn.AudioGoalEnv(seed=4, **small)
    run(env, [1, 2, 3])
    assert_same(run(env, actions, seed=11), fresh)


def test_metrics_at_the_end_of_an_episode(small):
    env = avn.AudioGoalEnv(max_steps=5, **small)
    env.reset(seed=0)
    for _ in range(4):
        _, _, terminated, truncated, info = env.step(2)  # turn in place
        assert not (terminated or truncated) and "spl" not in info
    _, _, terminated, truncated, info = env.step(2)
    assert truncated and not terminated
    assert info["success"] == 0.0 and info["num_actions"] == 5
    assert info["distance_to_goal"] == env.episode()["geodesic_m"]


def test_calls_in_the_wrong_order_are_errors(small):
    env = avn.AudioGoalEnv(**small)
    with pytest.raises(RuntimeError, match="before the first reset"):
        env.step(1)
    env.reset()
    env.step(0)  # STOP ends the episode
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(1)


def test_bad_arguments_are_python_exceptions(small):
    with pytest.raises(ValueError, match="preset = castle"):
        avn.AudioGoalEnv(preset="castle")
    with pytest.raises(ValueError, match="scene set"):
        avn.AudioGoalEnv(scenes="everything")
    with pytest.raises(ValueError, match="sound set"):
        avn.AudioGoalEnv(sounds="loud", scenes="val")
    with pytest.raises(FileNotFoundError, match="no-such-folder"):
        avn.AudioGoalEnv(sounds="dir:no-such-folder", scenes="val")
    with pytest.raises(ValueError, match="max_steps"):
        avn.AudioGoalEnv(max_steps=0)
    with pytest.raises(ValueError, match="depth_size = 5000"):
        avn.AudioGoalEnv(depth_size=5000, **small)
    with pytest.raises(ValueError, match="seed"):
        avn.AudioGoalEnv(seed=-1)
    with pytest.raises(TypeError, match="depth_size must be an int"):
        avn.AudioGoalEnv(depth_size="64")
    env = avn.AudioGoalEnv(**small)
    env.reset()
    with pytest.raises(ValueError, match="invalid action = 4"):
        env.step(4)
    with pytest.raises(ValueError, match="invalid action"):
        avn.WaypointEnv(**small).step(81)


def test_registered_with_gymnasium(small):
    env = gym.make("avn/AudioGoal-v0", **small)
    obs, _ = env.reset(seed=2)
    assert env.observation_space.contains(obs)


def test_following_the_path_heading_reaches_the_goal_with_spl_1(small):
    env = avn.AudioGoalEnv(depth=False, **small)
    for seed in range(3):
        _, info = env.reset(seed=seed)
        for _ in range(200):
            want, facing = info["path_heading"], info["heading"]
            if want == -1:
                action = 0  # on the goal
            elif want == facing:
                action = 1
            else:
                action = 3 if (want - facing) % 4 in (1, 2) else 2  # RIGHT turns clockwise
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        assert terminated and info["success"] == 1.0 and info["spl"] == 1.0
