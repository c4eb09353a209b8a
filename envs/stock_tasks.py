"""The stock-task suite: five Gymnasium MuJoCo v5 envs, each with the physical parameters a user of that robot would
be unsure of, named as ``MPQ/GymMujoco-v0`` takes them (:func:`mpq_envs.uncertain.uncertain_parameters`), and the
real steps each is trained for.

Every range is a factor of 0.65 to 1.35 on the MJCF's own values (35 % either way), so the biased model is a
distribution around the truth that the real env (``dynamics="true"``) sits in the middle of:

    from mpq_envs.stock_tasks import STOCK_TASKS
    task = STOCK_TASKS["Hopper-v5"]
    env = gym.make("MPQ/GymMujoco-v0", env_id="Hopper-v5", uncertain=task.uncertain)
    model = MPQ("MlpPolicy", env)  # plans on the biased model, learns from the true env
"""

from __future__ import annotations

from dataclasses import dataclass

SPREAD = [0.65, 1.35]


def scaled(field: str, names: str | list[str], column: int | None = None) -> dict:
    entry = {"field": field, "name": names, "range": list(SPREAD), "scale": True}
    return entry if column is None else {**entry, "column": column}


@dataclass(frozen=True)
class StockTask:
    """A stock env of the suite: its uncertain parameters and its budget of real steps."""

    uncertain: dict[str, dict]
    steps: int


STOCK_TASKS: dict[str, StockTask] = {
    "InvertedPendulum-v5": StockTask(
        {"pole_mass": scaled("body_mass", "pole"), "cart_mass": scaled("body_mass", "cart"),
         "joint_damping": scaled("dof_damping", ["slider", "hinge"])},
        steps=5_000,
    ),
    "Reacher-v5": StockTask(  # RK4: the clone-and-step model (docs/mpq.md)
        {"link_mass": scaled("body_mass", ["body0", "body1"]), "joint_damping": scaled("dof_damping", ["joint0", "joint1"])},
        steps=5_000,
    ),
    "Pusher-v5": StockTask(
        {"arm_damping": scaled("dof_damping", ["r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint",
                                               "r_elbow_flex_joint", "r_forearm_roll_joint", "r_wrist_flex_joint",
                                               "r_wrist_roll_joint"]),
         "object_damping": scaled("dof_damping", ["obj_slidex", "obj_slidey"])},
        steps=10_000,
    ),
    "Hopper-v5": StockTask(  # its foot's friction (2.0) holds a planted foot at any of these values: masses instead
        {"torso_mass": scaled("body_mass", "torso"), "leg_masses": scaled("body_mass", ["thigh", "leg", "foot"]),
         "joint_damping": scaled("dof_damping", ["thigh_joint", "leg_joint", "foot_joint"])},
        steps=20_000,
    ),
    "HalfCheetah-v5": StockTask(
        {"torso_mass": scaled("body_mass", "torso"), "floor_friction": scaled("geom_friction", "floor", column=0),
         "joint_damping": scaled("dof_damping", ["bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"])},
        steps=20_000,
    ),
}  # fmt: skip
