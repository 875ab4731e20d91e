"""A short episode from an installed wheel (the release workflow runs it in a clean virtualenv
without Rust, from a folder outside the checkout): the engine loads, and the PettingZoo and
vector forms step."""

import numpy as np

import uav_info_env

assert "site-packages" in uav_info_env.__file__, uav_info_env.__file__
env = uav_info_env.make_env("paper_heterogeneous", wrapper="pettingzoo", seed=0, max_steps=50)
env.reset()
steps = 0
while env.agents:
    env.step({agent: np.zeros(4, np.float32) for agent in env.agents})
    steps += 1
assert steps == 50, steps
batch = uav_info_env.make_env("paper_single", 4, wrapper="batch", seed=0, max_steps=10)
observations, _ = batch.reset()
for _ in range(10):
    observations, rewards, terminated, truncated, _ = batch.step(np.zeros((4, 1, 4)))
assert np.isfinite(observations).all() and truncated.all()
print(f"uav_info_env {uav_info_env.__version__}: {steps} steps of paper_heterogeneous, 4 worlds of paper_single")
