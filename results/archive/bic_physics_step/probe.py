"""How far BallInCupSparse's physics settings move its outcomes: the Control Suite's physics (0.002 s Euler, cup of
density 1000, about 0.065 kg) against coarser steps, on the same starts and open-loop actions.

Each of 200 Suite starts gets a random action sequence held for 0.1 s at a time, 2 s long; per setting: the fraction
of (start, sequence) pairs with a catch in 2 s, the agreement of catch / no catch with the Suite's physics, the ball
position error at 1 s, and the physics cost of one simulated second.

    .venv/bin/python docs/results/bic_physics_step/probe.py
"""

import time

import mujoco
import numpy as np

from mpq_envs import ball_in_cup as bic

SUITE_CUP = 'type="capsule" size=".008"/>'  # no mass: MuJoCo's density 1000, as in the Suite
SETTINGS = {  # name: (timestep, integrator, cup geom attributes)
    "suite 0.002 Euler": (0.002, "Euler", SUITE_CUP),
    "0.005 implicitfast": (0.005, "implicitfast", SUITE_CUP),
    "0.01 implicitfast": (0.01, "implicitfast", SUITE_CUP),
    "0.025 implicitfast": (0.025, "implicitfast", SUITE_CUP),
    "0.05 implicitfast": (0.05, "implicitfast", SUITE_CUP),
    "0.01 implicitfast, cup 0.25 kg (before)": (0.01, "implicitfast", 'type="capsule" size=".008" mass=".05"/>'),
}


def build(timestep, integrator, cup):
    xml = bic.BALL_IN_CUP_XML.replace(
        'timestep="0.01" integrator="implicitfast"', f'timestep="{timestep}" integrator="{integrator}"'
    )
    xml = xml.replace(SUITE_CUP, cup)
    return mujoco.MjModel.from_xml_string(xml)


def main():
    rng = np.random.default_rng(0)
    env = bic.BallInCupSparseEnv()
    starts = []
    for seed in range(200):
        env.reset(seed=10_000 + seed)
        starts.append(env.data.qpos.copy())
    actions = rng.uniform(-1, 1, size=(200, 20, 2))  # 20 holds of 0.1 s
    results = {}
    for name, (timestep, integrator, cup) in SETTINGS.items():
        model = build(timestep, integrator, cup)
        data = mujoco.MjData(model)
        layout = bic.StateLayout(model)
        hold = round(0.1 / timestep)
        caught, ball_at_1s = np.zeros(200, bool), np.zeros((200, 2))
        t0 = time.perf_counter()
        for i in range(200):
            mujoco.mj_resetData(model, data)
            data.qpos[:] = starts[i]
            mujoco.mj_forward(model, data)
            for k in range(20):
                data.ctrl[:] = actions[i, k]
                for _ in range(hold):
                    mujoco.mj_step(model, data)
                    state = np.concatenate([[data.time], data.qpos, data.qvel])
                    caught[i] |= bool(layout.in_cup(state))
                if k == 9:
                    ball_at_1s[i] = layout.ball_position(state)
        seconds = time.perf_counter() - t0
        results[name] = (caught, ball_at_1s, seconds / (200 * 2))
    reference_caught, reference_ball, _ = results["suite 0.002 Euler"]
    print(f"{'physics':<42} {'catch in 2 s':>12} {'agrees w/ Suite':>16} {'ball err @1 s (m, median)':>26} {'ms / sim s':>11}")
    for name, (caught, ball, per_second) in results.items():
        error = np.linalg.norm(ball - reference_ball, axis=1)
        print(
            f"{name:<42} {caught.mean():>12.3f} {np.mean(caught == reference_caught):>16.3f} "
            f"{np.median(error):>26.4f} {1e3 * per_second:>11.2f}"
        )


if __name__ == "__main__":
    main()
