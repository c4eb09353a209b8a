"""Q of the trained FrankaDrawerOpen MPQ on the steps after its drawer first reaches the target opening, on the test
starts where the run lost it at the end: Q(s_t, a_t) against the discounted cost the episode then paid (gamma 0.9,
read up to step 80, where 20 steps remain) and against the drawer's distance from its 0.15 m target.

    .venv/bin/python docs/results/t2_franka200/q_near_target.py \
        trained_agents/mpq/MPQ-FrankaDrawerOpen-v0_1/MPQ-FrankaDrawerOpen-v0.zip
"""

import sys

import gymnasium as gym
import numpy as np
import torch as th

import mpq_envs  # noqa: F401
from sb3_mpq import MPQ

LOST_STARTS = (2002, 2013, 2019, 2022, 2026)  # drawer_traces.log: the seed-0 run's test starts reached, then lost
GAMMA, LAST_READ = 0.9, 80

env = gym.make("MPQ/FrankaDrawerOpen-v0")
model = MPQ.load(sys.argv[1], env=env)
drawer = env.unwrapped.model.joint("drawer").qposadr[0]
for start in LOST_STARTS:
    obs, _ = env.reset(seed=start)
    features, actions, costs, opening, state = [], [], [], [], None
    done, episode_start = False, np.ones(1, dtype=bool)
    while not done:
        action, state = model.predict(obs, state=state, episode_start=episode_start, deterministic=True)
        episode_start[:] = False
        features.append(obs["observation"]), actions.append(action), opening.append(env.unwrapped.data.qpos[drawer])
        obs, reward, terminated, truncated, info = env.step(action)
        costs.append(-reward)
        done = terminated or truncated
    with th.no_grad():
        q = model.policy.q_net(
            th.as_tensor(np.array(features), dtype=th.float32),
            th.as_tensor(model.policy.scale_action(np.array(actions)), dtype=th.float32),
        ).squeeze(-1).numpy()  # fmt: skip
    paid = np.zeros(len(costs))
    for t in reversed(range(len(costs))):
        paid[t] = costs[t] + (GAMMA * paid[t + 1] if t + 1 < len(costs) else 0.0)
    opening = np.array(opening)
    reached = int(np.argmax(np.abs(opening - 0.15) < 0.01))
    steps = np.arange(reached, LAST_READ)
    off, error = np.abs(opening[steps] - 0.15), np.abs(q[steps] - paid[steps])
    print(
        f"start {start} success {info['is_success']}: reached at step {reached}; steps {reached}-{LAST_READ - 1}:"
        f" |Q - paid| median {np.median(error):.2f} max {error.max():.2f}; Q range {q[steps].min():.2f} to"
        f" {q[steps].max():.2f}; corr(Q, |opening - 0.15|) {np.corrcoef(q[steps], off)[0, 1]:+.2f};"
        f" a centimetre held is worth {0.01 / 0.15 / (1 - GAMMA):.2f}",
        flush=True,
    )  # fmt: skip
