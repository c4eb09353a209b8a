"""The shared part of the MuJoCo tasks' envs: their dynamics (true, biased, explicit; drawn per episode or, for
domain randomization, per step), the Dict observation space, a chosen start state (``reset(options={"state": s})``),
the planner's model (:meth:`MujocoTaskEnv.make_model`), rendering and closing. A task on its own MJCF asset is also a
Gymnasium ``MujocoEnv`` (``reset_model``, ``_get_obs``, ``do_simulation``); FetchPushBlock wraps Gymnasium-Robotics'
env instead."""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco import MujocoEnv

from mpq_envs.mujoco_model import MujocoModel, get_state, set_state
from mpq_envs.parameter_writing import EnvDynamics
from mpq_envs.parameters import Parameter, check_redraw_fraction, with_convention

RENDER_SIZE = (240, 320)  # height, width


def frame_skip_of(control_step: float, physics_step: float) -> int:
    """Physics steps per env step: ``control_step`` must be a positive multiple of the model's ``physics_step``."""
    frame_skip = round(float(control_step) / physics_step) if np.isfinite(control_step) else 0
    if frame_skip < 1 or abs(frame_skip * physics_step - control_step) > 1e-9:
        multiples = ", ".join(f"{k * physics_step:g}" for k in (2, 5, 10))
        raise ValueError(
            f"control_step must be a positive multiple of the physics step {physics_step:g} s ({multiples}, ...), "
            f"got {control_step}"
        )
    return frame_skip


class MujocoTaskEnv(gym.Env):
    """Base of the MuJoCo task envs. Subclasses set ``model_class`` (their batched model, built by
    :meth:`make_model` with the env's dynamics and :meth:`model_kwargs`) and call ``super().__init__`` with their
    MjModel, MjData and parameters.

    :param model: the env's MjModel (its parameters are written at every draw)
    :param data: its MjData
    :param parameters: the task's dynamics parameters (:mod:`mpq_envs.parameters`)
    :param feature_dim: size of ``observation["observation"]``, the Q-features
    :param state_dim: size of ``observation["state"]`` (None: MuJoCo's full physics state)

    The keyword arguments every task takes, passed on by its constructor (as Gymnasium's MuJoCo envs pass theirs to
    ``MujocoEnv``):

    :param dynamics: ``"true"``, ``"biased"`` or a dict of explicit values
    :param resample: ``"reset"`` (a draw per episode) or ``"step"`` (per step: domain randomization)
    :param render_mode: ``"rgb_array"`` or None
    :param redraw_fraction: for the planner's model under ``"biased"`` dynamics, the fraction of each planning call's
        parameter draws that are new, in (0, 1] (:class:`mpq_envs.parameter_writing.ModelPool`)
    :param bias_convention: how Table 1's bias and sigma give a parameter's biased range, for the env and (through
        :meth:`model_kwargs`) its model: ``"code"`` (the default, the authors') or ``"caption"``
        (:func:`mpq_envs.parameters.scaled_range`); parameters given as a range are unchanged
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 25}
    model_class: ClassVar[type[MujocoModel]]
    render_camera: ClassVar[str | int] = -1  # the camera renders look through (-1: MuJoCo's free camera)

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        parameters: Sequence[Parameter],
        feature_dim: int,
        state_dim: int | None = None,
        *,
        dynamics: str | dict[str, float] = "true",
        resample: str = "reset",
        render_mode: str | None = None,
        redraw_fraction: float = 1.0,
        bias_convention: str = "code",
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.redraw_fraction = check_redraw_fraction(redraw_fraction)
        self.model, self.data = model, data
        self.bias_convention = bias_convention
        self.env_dynamics = EnvDynamics(model, with_convention(parameters, bias_convention), dynamics, resample)
        self.parameters = self.env_dynamics.parameters  # the task's Parameter list, as MujocoStateObservation's
        self.dynamics, self.resample = self.env_dynamics.dynamics, self.env_dynamics.resample
        state_dim = len(get_state(model, data)) if state_dim is None else state_dim
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(-np.inf, np.inf, shape=(feature_dim,), dtype=np.float64),
                "state": spaces.Box(-np.inf, np.inf, shape=(state_dim,), dtype=np.float64),
            }
        )
        self._renderer: mujoco.Renderer | None = None
        self._models: weakref.WeakSet[MujocoModel] = weakref.WeakSet()  # closed with the env: their thread pools
        self._chosen_start: np.ndarray | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """``options["state"]``: the episode starts there (a full physics state, as ``observation["state"]``) instead of
        at the task's draw; :meth:`start_at_chosen_state` puts it."""
        self._chosen_start = None if options is None else options.get("state")
        return super().reset(seed=seed, options=options)

    def start_at_chosen_state(self) -> bool:
        """In a task's reset: put the start state ``reset`` was given, if any, and say whether it was."""
        if self._chosen_start is None:
            return False
        set_state(self.model, self.data, self._chosen_start)
        return True

    def true_parameters(self) -> dict[str, float]:
        """The real system's value of each dynamics parameter (what a calibration should find)."""
        return {p.name: p.true for p in self.parameters}

    def model_kwargs(self) -> dict[str, Any]:
        """The task's own arguments of its model (a time scale, a parameter convention)."""
        return {}

    def make_model(self, seed: int | None = None) -> MujocoModel:
        """The planner's batched model of this task, with this env's dynamics (``"biased"``: a draw per rollout);
        :meth:`close` closes it too (its rollout threads)."""
        model = self.model_class(self.dynamics, seed=seed, redraw_fraction=self.redraw_fraction, **self.model_kwargs())
        self._models.add(model)
        return model

    def scene_option(self) -> mujoco.MjvOption | None:
        """What the renderer shows beyond MuJoCo's defaults (None: the defaults)."""
        return None

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, *RENDER_SIZE)
        self._renderer.update_scene(self.data, camera=self.render_camera, scene_option=self.scene_option())
        return self._renderer.render()

    def close(self) -> None:
        for model in list(self._models):
            model.close()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()


class MujocoAssetTaskEnv(MujocoTaskEnv, MujocoEnv):
    """A task on its own MJCF asset, by Gymnasium's ``MujocoEnv`` conventions: ``MujocoEnv`` loads the asset
    (``_initialize_simulation``, which a task may override to edit the spec), steps it (``do_simulation`` with
    ``frame_skip`` physics steps, ``dt``) and resets it (``mj_resetData``, then the task's ``reset_model`` and
    ``_get_reset_info``); :class:`MujocoTaskEnv` adds the dynamics, the Dict observation and the planner's model.

    :param xml_file: the task's MJCF asset
    :param physics_step: its ``<option timestep>``, seconds (checked against the loaded model)
    :param control_step: seconds per env step, a multiple of ``physics_step``
    :param parameters, feature_dim, state_dim, kwargs: as :class:`MujocoTaskEnv`'s
    """

    def __init__(
        self,
        xml_file: str,
        physics_step: float,
        control_step: float,
        parameters: Sequence[Parameter],
        feature_dim: int,
        state_dim: int | None = None,
        **kwargs: Any,
    ):
        self.control_step = float(control_step)
        frame_skip = frame_skip_of(control_step, physics_step)
        self.metadata = {**self.metadata, "render_fps": round(1 / (frame_skip * physics_step))}
        MujocoEnv.__init__(self, str(xml_file), frame_skip, None, render_mode=kwargs.get("render_mode"))
        if self.model.opt.timestep != physics_step:
            raise ValueError(f"{xml_file} steps its physics every {self.model.opt.timestep} s, not {physics_step}")
        MujocoTaskEnv.__init__(self, self.model, self.data, parameters, feature_dim, state_dim, **kwargs)
