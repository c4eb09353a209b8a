"""BallInCupSparse from the MPQ paper: the DeepMind Control Suite ball-in-cup with a sparse cost and biased ball and
string parameters (Table 1), and its batched mujoco.rollout model.

A cup on two motorized slide joints (x, z) swings a ball hanging from it on a string (a length-limited spatial
tendon, 0.3 m). Cost 1 every step, 0 while the ball is in the cup; 4 s episodes (``control_step`` 0.05 s: 80 steps);
the ball starts at a random position every episode, as in the Suite. Every departure from the Control Suite's
``ball_in_cup.xml``:

- physics at 0.01 s with ``implicitfast`` (the Suite: MuJoCo's default 0.002 s Euler), five times fewer physics
  steps for the planner; on 200 starts with random 2 s action sequences it agrees with the Suite's physics on catch
  or no catch in 96.5 % of them, with a median ball offset of 1.1 cm after 1 s
  (``results/archive/bic_physics_step/probe.py``);
- the control step: the paper does not give it. The Suite's is 0.02 s; the default 0.05 s (the authors' own
  pendulum's, and this project's) is the one at which MPQ at H = 4 learned swing-ups and MPPI at H = 4 and soft Q
  did not, on validation starts (docs/RESULTS.md, "BallInCupSparse's control step"); ``control_step`` takes any
  multiple of 0.01 s;
- the ball's mass and inertia set explicitly (Table 1's true values, 0.058 kg and 1.47e-5), and the ball rolls (a
  hinge about y, so its inertia matters in contact with the cup);
- the string has a stiffness (Table 1's third parameter, 0.05) and a width of 0.001 (the Suite: 0.003; drawing only);
- no touch sensor, cameras or materials (nothing here reads them).

The cup itself is the Suite's: five capsules of MuJoCo's default density, 0.065 kg together.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import mujoco
import numpy as np
from gymnasium import spaces

from mpq_envs.mujoco_model import MujocoModel, TaskLayout, divergence_count, get_state
from mpq_envs.mujoco_task import MujocoAssetTaskEnv, frame_skip_of
from mpq_envs.parameters import Parameter

CONTROL_STEP = 0.05  # s, the default env step
PHYSICS_STEP = 0.01  # s, the asset's timestep
ASSET = Path(__file__).resolve().parent / "assets" / "ball_in_cup.xml"


# Table 1 of the paper: true values and the biased uniform ranges. Floors: a positive mass and inertia.
PARAMETERS = (
    Parameter("ball_mass", 0.058, (0.0087, 0.87), 1e-4, "body_mass", ("body", "ball")),
    Parameter("ball_inertia", 1.47e-5, (0.22e-5, 22e-5), 1e-8, "body_inertia", ("body", "ball")),
    Parameter("string_stiffness", 0.05, (0.00375, 1.5), 0.0, "tendon_stiffness", ("tendon", "string")),
)


def build_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSET))


class BallInCupLayout(TaskLayout):
    """Indices of the full physics state [time, qpos (cup_x, cup_z, ball_x, ball_z, ball_roll), qvel (same), ...],
    and the geometry the cost and features need, read from the model (the asset)."""

    def __init__(self, model: mujoco.MjModel):
        super().__init__(model)
        self.cup, self.cup_vel = self.joint(("cup_x", "cup_z"))
        self.ball, self.ball_vel = self.joint(("ball_x", "ball_z"))
        self.cup_height = float(model.body("cup").pos[2])  # world z of the cup body at cup_z = 0: its rim
        self.ball_offset = np.array([0.0, model.body("ball").pos[2]])  # world (x, z) of the ball at ball_x = ball_z = 0
        self.target_offset = np.array([0.0, self.cup_height + model.site("target").pos[2]])
        # The ball must lie wholly inside the target box: its half-sizes in x and z less the ball's radius.
        self.catch_margin = model.site("target").size[[0, 2]] - model.geom("ball").size[0]

    def ball_position(self, states: np.ndarray) -> np.ndarray:
        """World (x, z) of the ball, (..., 2)."""
        return states[..., self.ball] + self.ball_offset

    def target_position(self, states: np.ndarray) -> np.ndarray:
        """World (x, z) of the target in the cup, (..., 2)."""
        return states[..., self.cup] + self.target_offset

    def below_rim(self, states: np.ndarray) -> np.ndarray:
        """The ball's centre lies below the cup's rim, (...,) bool: outside the cup it can only be caught after a swing
        up. The Control Suite's starts put a few balls inside it (4 of the 100 test starts, seeds 2000-2099), won at once:
        results/archive/bic_zero, the zero action's episodes."""
        return self.ball_position(states)[..., 1] < states[..., self.cup[1]] + self.cup_height

    def in_cup(self, states: np.ndarray) -> np.ndarray:
        """The ball lies wholly inside the target box (the Control Suite's test), (...,) bool."""
        offset = np.abs(self.target_position(states) - self.ball_position(states))
        return np.all(offset < self.catch_margin, axis=-1)

    def features(self, states: np.ndarray) -> np.ndarray:
        """The paper's 12 Q-features: ball and target positions and velocities, their offset, cos and sin of the
        angle of the line from the ball to the target, (..., 12)."""
        ball, target = self.ball_position(states), self.target_position(states)
        offset = target - ball
        angle = np.arctan2(offset[..., 1], offset[..., 0])
        return np.concatenate(
            [
                ball,
                target,
                states[..., self.ball_vel],
                states[..., self.cup_vel],
                offset,
                np.stack([np.cos(angle), np.sin(angle)], -1),
            ],
            axis=-1,
        )


class BallInCupModel(MujocoModel):
    """Batched ball-in-cup: cost 1 unless the reached state has the ball in the cup; a parameter draw per rollout
    when ``dynamics="biased"``.

    :param control_step: seconds per env step, a multiple of 0.01 (the env's)
    ``options`` go to :class:`~mpq_envs.mujoco_model.MujocoModel`: ``n_threads``, ``seed``, ``redraw_fraction``."""

    def __init__(self, dynamics: str | dict[str, float] = "biased", control_step: float = CONTROL_STEP, **options):
        model = build_model()
        frame_skip = frame_skip_of(control_step, float(model.opt.timestep))
        super().__init__(model, frame_skip, action_space(), 12, parameters=PARAMETERS, dynamics=dynamics, **options)
        self.layout = BallInCupLayout(model)

    def step_costs(self, next_states, next_sensordata, actions):
        return (~self.layout.in_cup(next_states)).astype(np.float64)

    def features(self, states, sensordata):
        return self.layout.features(states)


def action_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)


class BallInCupSparseEnv(MujocoAssetTaskEnv):
    """The MPQ paper's BallInCupSparse: swing a ball on a string into a cup (module docstring: the model).

    ## Description
    A cup on two motorized slide joints (x, z) swings a ball hanging from it on a 0.3 m string; the task is to catch
    the ball in the cup. The cost is sparse: nothing tells how close a miss was.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``: the cup's x and z actuators.

    ## Observation Space
    ``Dict``: ``"observation"`` (12,), the paper's Q-features (ball and target positions and velocities, their
    offset, the cos and sin of its angle); ``"state"`` (11,), MuJoCo's full physics state, float64, which the
    planner resets its model to.

    ## Rewards
    -1 every step, 0 while the ball is in the cup.

    ## Starting State
    The Control Suite's: the ball anywhere in a box below the cup, not touching it, the cup at rest.
    ``info["ball_below_rim"]`` at reset: the ball starts below the rim, so a catch needs a swing up.

    ## Episode End
    Never terminated; truncated after the registered ``max_episode_steps``, 80 (4 s at the default 0.05 s; at
    another ``control_step`` pass ``max_episode_steps`` to ``gym.make`` for 4 s, e.g. 200 at 0.02 s).
    ``info["is_success"]``: the ball is in the cup; a test reads it at the episode's last step.

    ## Arguments
    :param control_step: seconds per env step, a multiple of the 0.01 s physics step (default 0.05: 80 steps)
    :param dynamics: ``"true"`` (the paper's true parameters, the default), ``"biased"`` (ball mass, inertia and
        string stiffness drawn from Table 1's biased ranges at every reset) or a dict such as ``{"ball_mass": 0.1}``
    :param resample: when ``"biased"`` parameters are drawn: ``"reset"`` (once per episode) or ``"step"`` (every
        step: domain randomization, the simulated experience of the paper's MPQ-DR)
    :param render_mode: ``"rgb_array"`` or None
    :param redraw_fraction: the planner's model's share of new parameter draws per call (:class:`MujocoTaskEnv`)

    ## Version History
    - v1: episodes end at the registered ``max_episode_steps`` (80), as Gymnasium's envs do.
    - v0: the env truncated its own episodes after 4 s at any ``control_step``, and the spec had no
      ``max_episode_steps``; the archived results and the committed agent ran it, first at a 0.02 s control step (its
      default then), later at 0.05 s, with the planner's samples clipped, later unclipped. The id now makes v1, which
      plays the same episodes at the default step, so that those runs' logs and agent load.
    """

    # MPQ's settings on this task (sb3_mpq.defaults): the paper's Table 3, its case study's H = 4, Algorithm 1's
    # schedule. Unclipped samples (the authors' MPPI: only the actuator clips) took MPQ at H = 4 from 0.50 to 0.97 on
    # 40 validation starts after 75 episodes, and MPPI alone from 0.20 to 0.28 (results/archive/bic_mppi_options,
    # bic_mpq_options). Q targets from the acting plans' samples: within noise of re-planning each target on validation
    # starts, in a ninth of the time (results/archive/q_targets/RULE.md).
    mpq_settings: ClassVar[dict[str, Any]] = dict(
        horizon=4, n_samples=36, noise_cov=4.0, temperature=0.15, step_size=0.55, gamma=0.9, n_iters=1, n_target_iters=3,
        q_targets="replay", planner_kwargs={"clip_samples": False},
        # Algorithm 1: M minibatches of K after every episode (the paper gives no M and K) from the first one's end; a
        # Q target is an MPPI run, so SB3's gradient step per env step would train 10 to 100 times slower
        train_freq=(1, "episode"), gradient_steps=20, batch_size=64, learning_starts=80,
    )  # fmt: skip

    model_class = BallInCupModel
    render_camera = "side"

    def __init__(self, control_step: float = CONTROL_STEP, **kwargs: Any):
        super().__init__(ASSET, PHYSICS_STEP, control_step, PARAMETERS, 12, **kwargs)
        self.layout = BallInCupLayout(self.model)
        self.action_space = action_space()

    def model_kwargs(self) -> dict[str, Any]:
        return {"control_step": self.control_step}

    def _get_obs(self) -> dict[str, np.ndarray]:
        state = get_state(self.model, self.data)
        return {"observation": self.layout.features(state), "state": state}

    def reset_model(self) -> dict[str, np.ndarray]:
        self.env_dynamics.draw(self.np_random)
        if not self.start_at_chosen_state():
            # The Control Suite's start: the ball anywhere in a box below the cup, not touching it.
            while True:
                self.data.qpos[self.layout.ball - 1] = self.np_random.uniform([-0.2, 0.2], [0.2, 0.5])
                mujoco.mj_forward(self.model, self.data)
                if self.data.ncon == 0:
                    break
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, bool]:
        state = get_state(self.model, self.data)
        return {"is_success": bool(self.layout.in_cup(state)), "ball_below_rim": bool(self.layout.below_rim(state))}

    def step(self, action):
        self.env_dynamics.before_step(self.np_random)
        diverged = divergence_count(self.data)
        self.do_simulation(np.asarray(action, dtype=np.float64), self.frame_skip)
        obs = self._get_obs()
        in_cup = bool(self.layout.in_cup(obs["state"]))
        info = {"is_success": in_cup, "mujoco_diverged": divergence_count(self.data) > diverged}
        return obs, -float(not in_cup), False, False, info
