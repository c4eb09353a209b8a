"""Writing parameter values into MjModels: one layout's writer (:class:`ParameterWriter`), the planner model's pool
of copies with their draws (:class:`ModelPool`), and the real env's draws per episode or step (:class:`EnvDynamics`).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence

import mujoco
import numpy as np

from mpq_envs.parameters import Parameter, check_redraw_fraction, check_resample, parse_dynamics, sample_parameters


class ParameterWriter:
    """Writes parameter values into MjModels of one layout (the task's model and its copies): the rows and entries
    are looked up once, so that a write is a few array assignments and ``mj_setConst``.

    MuJoCo precomputes constants from the masses (the mass matrix of "simple" bodies, ``dof_M0``, and the
    constraint weights), so a new mass or inertia has no effect on them without ``mj_setConst``.
    """

    def __init__(self, model: mujoco.MjModel, parameters: Sequence[Parameter]):
        self.parameters = list(parameters)
        self._indices = [p.index(model) for p in self.parameters]
        # A scaled parameter's value multiplies its nominal entries, shaped as the entries it is written to.
        self._nominals = [
            None if p.nominal is None else np.reshape(p.nominal, getattr(model, p.field)[index].shape)
            for p, index in zip(self.parameters, self._indices, strict=True)
        ]
        # A geom's collision bounds are derived from its size by the compiler (a box: from its half-sizes).
        self._geom_size_rows = [
            int(row) for p in self.parameters if p.field == "geom_size" for row in np.atleast_1d(p.row(model))
        ]

    def fields(self, model: mujoco.MjModel) -> list[np.ndarray]:
        """The model's arrays of the parameters (views), for callers that write into the same model often."""
        return [getattr(model, p.field) for p in self.parameters]

    def write(
        self,
        model: mujoco.MjModel,
        values: Sequence[float],
        scratch: mujoco.MjData,
        fields: Sequence[np.ndarray] | None = None,
    ) -> None:
        """Write ``values`` (in the order of the parameters), then recompute the model's derived constants
        (``scratch``: any MjData of the model; ``mj_setConst`` uses it as its workspace)."""
        self.write_many([model], [values], scratch, None if fields is None else [fields])

    def write_many(
        self,
        models: Sequence[mujoco.MjModel],
        values: Sequence[Sequence[float]],
        scratch: mujoco.MjData,
        fields: Sequence[Sequence[np.ndarray]] | None = None,
    ) -> None:
        """:meth:`write` row i of ``values`` (n_models, n_parameters) into ``models[i]`` (``fields[i]``: its
        :meth:`fields`). One loop for all models: a batch of draws is dominated by ``mj_setConst`` (a few
        microseconds a model), so the Python around it is kept to the assignments."""
        fields = [self.fields(model) for model in models] if fields is None else fields
        indices, nominals, geom_size_rows = self._indices, self._nominals, self._geom_size_rows
        set_const = mujoco.mj_setConst
        for model, model_fields, row_values in zip(models, fields, values, strict=True):
            for field, index, nominal, value in zip(model_fields, indices, nominals, row_values, strict=True):
                field[index] = value if nominal is None else value * nominal
            for row in geom_size_rows:
                model.geom_rbound[row] = float(np.linalg.norm(model.geom_size[row]))
                model.geom_aabb[row, 3:] = model.geom_size[row]
            set_const(model, scratch)


def write_parameters(
    model: mujoco.MjModel, parameters: Sequence[Parameter], values: dict[str, float], scratch: mujoco.MjData
) -> None:
    """Write the values (by name) into ``model`` once (:class:`ParameterWriter` for repeated writes)."""
    ParameterWriter(model, parameters).write(model, [values[p.name] for p in parameters], scratch)


class ModelPool:
    """MjModel copies with their own parameters, for one MuJoCo rollout each.

    ``models(n)`` hands out ``min(n, max_models)`` distinct copies; when more rollouts than copies are asked for,
    rollout i takes copy i mod max_models, so that any max_models consecutive rollouts (the N samples of one start
    state in a batch of targets) have distinct draws. The copies are made once and reused, so a call costs a few
    array writes and one ``mj_setConst`` per redrawn copy, not model copies.

    With ``redraw_fraction`` 1 (the default) every copy handed out is redrawn: a fresh draw for every rollout of every
    call. A smaller fraction f trades freshness for speed where ``mj_setConst`` rivals the physics (small models,
    large batches): each call picks its copies at random from all it has made and redraws only ``ceil(f * n)`` of
    them (all of them in a call that makes new copies); the others keep the draws of earlier calls. Every rollout's
    parameters are still a draw from the same distribution, but a call shares draws with the calls before it.

    :param model: the template (its layout; its parameter values are overwritten in the copies)
    :param parameters: the parameters each copy draws
    :param max_models: the most copies (a batch of more rollouts shares them)
    :param redraw_fraction: in (0, 1], the fraction of each call's copies that get new values
    """

    def __init__(
        self, model: mujoco.MjModel, parameters: Sequence[Parameter], max_models: int = 512, redraw_fraction: float = 1.0
    ):
        self.redraw_fraction = check_redraw_fraction(redraw_fraction)
        self.template = model
        self.parameters = list(parameters)
        self.max_models = int(max_models)
        self._copies: list[mujoco.MjModel] = []
        self._fields: list[list[np.ndarray]] = []
        self._scratch = mujoco.MjData(model)
        self._writer = ParameterWriter(model, self.parameters)  # the copies share the template's layout

    def _grow(self, n_copies: int) -> bool:
        """At least ``n_copies`` copies; whether new ones were made."""
        grows = len(self._copies) < n_copies
        while len(self._copies) < n_copies:
            model_copy = copy.copy(self.template)  # an independent MjModel (mj_copyModel)
            self._copies.append(model_copy)
            self._fields.append(self._writer.fields(model_copy))  # views, made once
        return grows

    def models_with(self, values: np.ndarray) -> list[mujoco.MjModel]:
        """Copies with the given values (n, n_parameters), one each: at most ``max_models`` of them."""
        n = len(values)
        if n > self.max_models:
            raise ValueError(f"models_with: {n} value rows for a pool of at most {self.max_models} copies")
        self._grow(n)
        self._writer.write_many(self._copies[:n], np.asarray(values).tolist(), self._scratch, self._fields[:n])
        return self._copies[:n]

    def models(self, dynamics: str | dict[str, float], rng: np.random.Generator, n: int) -> list[mujoco.MjModel]:
        n_copies = min(n, self.max_models)
        grows = self._grow(n_copies)
        if self.redraw_fraction == 1.0:
            copies = self._copies[:n_copies]
            self._redraw(copies, self._fields[:n_copies], dynamics, rng)
        else:
            chosen = rng.permutation(len(self._copies))[:n_copies].tolist()
            # A call that makes copies draws all it hands out: the new ones still carry the template's values.
            redrawn = chosen if grows else chosen[: math.ceil(self.redraw_fraction * n_copies)]
            self._redraw([self._copies[i] for i in redrawn], [self._fields[i] for i in redrawn], dynamics, rng)
            copies = [self._copies[i] for i in chosen]
        return (copies * -(-n // n_copies))[:n]  # rollout i: copy i mod n_copies

    def _redraw(
        self,
        copies: list[mujoco.MjModel],
        fields: list[list[np.ndarray]],
        dynamics: str | dict[str, float],
        rng: np.random.Generator,
    ) -> None:
        values = sample_parameters(dynamics, self.parameters, rng, len(copies))
        table = np.stack([values[p.name] for p in self.parameters], axis=1).tolist()  # (n_redrawn, n_parameters)
        self._writer.write_many(copies, table, self._scratch, fields)


class EnvDynamics:
    """A real env's side of its task's parameters: ``dynamics`` and ``resample`` checked, values written into the
    env's MjModel at every reset (:meth:`draw`) and, under domain randomization (``"biased"`` with
    ``resample="step"``), before every step (:meth:`before_step`)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        parameters: Sequence[Parameter],
        dynamics: str | dict[str, float],
        resample: str = "reset",
    ):
        self.resample = check_resample(resample)
        self.dynamics = parse_dynamics(dynamics, parameters)
        self.model, self.parameters = model, list(parameters)
        self._scratch = mujoco.MjData(model)  # mj_setConst's workspace: it must not clobber the env's data
        self._writer = ParameterWriter(model, self.parameters)

    def draw(self, rng: np.random.Generator) -> None:
        if not self.parameters:  # a stock env's own physics: nothing to write, no constants to recompute
            return
        values = sample_parameters(self.dynamics, self.parameters, rng, 1)
        self._writer.write(self.model, [values[p.name][0] for p in self.parameters], self._scratch)

    def before_step(self, rng: np.random.Generator) -> None:
        if self.resample == "step" and self.dynamics == "biased":  # fixed dynamics have nothing to redraw
            self.draw(rng)
