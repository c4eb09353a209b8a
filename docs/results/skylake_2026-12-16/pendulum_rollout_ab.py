"""A/B of the pendulum model's rollout before (commit 4611ec9) and after (dcfdf32), alternating in one process.

    mkdir -p /tmp/prof && git show 4611ec9:envs/pendulum.py > /tmp/prof/pendulum_old.py
    .venv/bin/python docs/results/skylake_2026-12-16/pendulum_rollout_ab.py
"""
import sys, time, numpy as np, torch
torch.set_num_threads(1)
sys.path.insert(0, "/tmp/prof")
import mpq_envs
import pendulum_old
from mpq_envs.pendulum import PendulumModel
from sb3_mpq import MPQ
model = MPQ("MlpPolicy", "MPQ/PendulumSwingup-v0", horizon=8, seed=0)
tc = model._terminal_cost()
states = np.random.default_rng(0).uniform([-np.pi, -8.0], [np.pi, 8.0], size=(256, 2))
new_model = model.planner.model
old_model = pendulum_old.PendulumModel("biased", seed=0)
# bit-equality at the same draws
a = np.random.default_rng(1).uniform(-2.5, 2.5, size=(6144, 8, 1)); st = np.repeat(states, 24, 0)
m1, m2 = PendulumModel("biased", seed=3), pendulum_old.PendulumModel("biased", seed=3)
c1, f1 = m1.rollout(st, a); c2, f2 = m2.rollout(st, a)
print("bit-equal:", np.array_equal(c1, c2), np.array_equal(f1, f2))
res = {"old": [], "new": []}
for r in range(15):
    for name, mdl in (("old", old_model), ("new", new_model)):
        model.planner.model = mdl
        ts = []
        for _ in range(10):
            s = time.perf_counter(); model.planner.free_energy(states, tc, 3); ts.append(time.perf_counter() - s)
        res[name].append(np.median(ts))
for k, v in res.items(): print(k, "median of round medians (ms):", round(1e3 * np.median(v), 1))
print("ratio new/old per round, median:", round(float(np.median(np.array(res["new"]) / np.array(res["old"]))), 3))
r1 = []; 
for r in range(30):
    s=time.perf_counter(); old_model.rollout(st, a); t1=time.perf_counter()-s
    s=time.perf_counter(); new_model.rollout(st, a); t2=time.perf_counter()-s
    r1.append((t1, t2))
r1 = np.array(r1); print("rollout ms old/new:", np.round(1e3*np.median(r1, 0), 2))
