"""The random agent on avn's AudioGoal task, from Python: ten lines of Gymnasium.

    python examples/python/random_agent.py
"""

import avn

env = avn.AudioGoalEnv(scenes="test", sounds="heard", seed=0)
env.action_space.seed(0)
obs, info = env.reset()
successes, episodes = 0.0, 0
while episodes < 20:
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    if terminated or truncated:
        successes, episodes = successes + info["success"], episodes + 1
        obs, info = env.reset()
print(f"random agent: success {successes / episodes:.2f} over {episodes} episodes")
