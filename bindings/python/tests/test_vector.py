"""The vector environments: a vector of n equals n single environments, batched spaces."""

import numpy as np
import pytest

import avn

from test_envs import assert_same

PAIRS = [(avn.VectorAudioGoalEnv, avn.AudioGoalEnv, 4), (avn.VectorWaypointEnv, avn.WaypointEnv, 81)]


@pytest.mark.parametrize("vector_cls,single_cls,n_actions", PAIRS)
def test_a_vector_env_equals_n_single_ones(vector_cls, single_cls, n_actions, small):
    n, seed, steps = 3, 20, 60
    rng = np.random.default_rng(1)
    actions = rng.integers(0, n_actions, size=(steps, n))
    if n_actions == 4:
        actions = np.where(rng.random((steps, n)) < 0.9, np.maximum(actions, 1), 0)
    vec = vector_cls(n, seed=seed, **small)
    obs, info = vec.reset()
    singles = [single_cls(seed=seed + i, **small) for i in range(n)]
    first = [s.reset() for s in singles]
    ended = [False] * n
    episodes_ended = 0
    for i, s in enumerate(singles):
        assert_same({k: v[i] for k, v in obs.items()}, first[i][0])
        assert vec.episodes()[i]["json"] == s.episode()["json"]
    for t in range(steps):
        obs, rew, term, trunc, info = vec.step(actions[t])
        for i, s in enumerate(singles):
            if ended[i]:  # the vector's autoreset step: the single one resets
                assert info["reset"][i] and rew[i] == 0.0
                o, _ = s.reset()
                ended[i] = False
            else:
                o, r, te, tr, inf = s.step(int(actions[t, i]))
                assert (rew[i], bool(term[i]), bool(trunc[i])) == (np.float32(r), te, tr)
                ended[i] = te or tr
                if ended[i]:
                    episodes_ended += 1
                    assert info["_spl"][i] and info["spl"][i] == inf["spl"]
                    assert info["num_actions"][i] == inf["num_actions"]
                else:
                    assert not info["_spl"][i] and np.isnan(info["spl"][i])
            assert_same({k: v[i] for k, v in obs.items()}, o)
            assert vec.episodes()[i]["json"] == s.episode()["json"]
    assert episodes_ended >= 2, "the test should cross episode ends"


def test_batched_spaces_and_seeding(small):
    vec = avn.VectorAudioGoalEnv(4, seed=7, **small)
    assert vec.num_envs == 4
    assert vec.observation_space["spectrogram"].shape == (4, 2, 65, 26)
    assert vec.action_space.shape == (4,)
    obs, _ = vec.reset(seed=[7, 8, 9, 10])
    assert vec.observation_space.contains(obs)
    again, _ = avn.VectorAudioGoalEnv(4, seed=0, **small).reset(seed=7)
    assert_same(obs, again)
    obs, rew, term, trunc, info = vec.step(vec.action_space.sample())
    assert rew.dtype == np.float32 and term.dtype == bool and info["node"].shape == (4,)
    with pytest.raises(ValueError, match="need 4 integers"):
        vec.step([1, 2])
    with pytest.raises(ValueError, match="one seed per environment"):
        vec.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="num_envs"):
        avn.VectorAudioGoalEnv(0, **small)


def test_waypoint_vector_masks(small):
    vec = avn.VectorWaypointEnv(2, **small)
    _, info = vec.reset()
    assert info["action_mask"].shape == (2, 81)
