"""Dynamics parameters of MuJoCo tasks: true values, the paper's biased distributions (Table 1), per-rollout draws.

A task lists its :class:`Parameter` s; ``dynamics`` is then ``"true"``, ``"biased"`` (uniform over each biased range)
or a dict of explicit values. Any MuJoCo model's parameters can be named the same way, as Table 1 lists the paper's
(:func:`mpq_envs.uncertain.uncertain_parameters`):

    {"pole_mass": {"field": "body_mass", "name": "pole", "range": [0.5, 2.0], "scale": True}}

One rule for values below a parameter's physical floor (a small positive mass, inertia or size; zero for a damping,
friction or stiffness), on every task: an explicit value must be finite and at or above the floor, or it is refused
with an error that names the parameter and its valid range (:func:`check_values`); biased draws below it, which
Table 1's wide ranges make (the caption's reading of FetchPushBlock's, say), are clipped to the floor, a property of
the distribution and documented with it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class Parameter:
    """One scalar (or per-axis) dynamics parameter and where it lives in the MjModel.

    :param name: what ``dynamics={name: value}`` sets
    :param true: the real system's value
    :param biased_range: (low, high) of the uniform biased distribution
    :param floor: physical lower bound: biased draws below it are clipped to it, explicit values below it refused
    :param field: the MjModel array that holds it, e.g. ``"body_mass"`` (None: a parameter of an env that is not a
        MuJoCo model, the pendulum's, drawn and checked the same way)
    :param element: which row of that array: (element kind, name), e.g. ``("body", "ball")``, or (kind, names) for
        one value shared by several rows; for ``dof_`` fields the kind is ``"joint"`` (its degree of freedom)
    :param column: which entry of the row (e.g. 0, the sliding friction of ``geom_friction``); None: all of them
    :param bias_sigma: Table 1's (bias, sigma), where the biased range is given by them (:meth:`scaled`)
    :param nominal: None: the value is written as it is. Otherwise the value is a factor (``true`` is then 1) on these
        nominal entries, the model's own (its rows, or their ``column``, flattened): a scaled inertia keeps its axes'
        ratios, a scaled damping its joints' differences
    """

    name: str
    true: float
    biased_range: tuple[float, float]
    floor: float
    field: str | None = None
    element: tuple[str, str | tuple[str, ...]] | None = None
    column: int | None = None
    bias_sigma: tuple[float, float] | None = None
    nominal: tuple[float, ...] | None = None

    @classmethod
    def scaled(
        cls,
        name: str,
        true: float,
        bias: float,
        sigma: float,
        floor: float,
        field: str,
        element: tuple,
        column=None,
        convention: str = "code",
    ) -> Parameter:
        """The paper's Table 1 form for FetchPushBlock and FrankaDrawerOpen, a uniform draw given by a bias and a
        sigma, read by ``convention`` (:func:`scaled_range`)."""
        return cls(name, true, scaled_range(true, bias, sigma, convention), floor, field, element, column, (bias, sigma))

    def with_convention(self, convention: str) -> Parameter:
        """The same parameter with its biased range read by ``convention`` (unchanged without a bias and sigma)."""
        if self.bias_sigma is None:
            return self
        return dataclasses.replace(self, biased_range=scaled_range(self.true, *self.bias_sigma, convention))

    def at_floor(self, values: np.ndarray) -> np.ndarray:
        """Drawn values as the physics takes them: one below the floor is the floor."""
        return np.maximum(values, self.floor)

    def row(self, model: mujoco.MjModel) -> int | np.ndarray:
        """The field's row (an int) or rows (an array: several names, or a joint with several degrees of freedom)."""
        kind, names = self.element
        ids = [getattr(model, kind)(name).id for name in ((names,) if isinstance(names, str) else names)]
        if self.field.startswith("dof_"):  # every degree of freedom of each joint (a ball joint has 3)
            ids = [dof for joint in ids for dof in joint_dofs(model, joint)]
        return int(ids[0]) if isinstance(names, str) and len(ids) == 1 else np.array(ids)

    def index(self, model: mujoco.MjModel):
        """Where the parameter's entries lie in its field: the row(s), with the column where one is given."""
        row = self.row(model)
        return row if self.column is None else (row, self.column)


def joint_dofs(model: mujoco.MjModel, joint: int) -> range:
    """The degrees of freedom (``dof_`` rows) of a joint: 6 for a free joint, 3 for a ball, 1 for a hinge or slide."""
    start = int(model.jnt_dofadr[joint])
    end = int(model.jnt_dofadr[joint + 1]) if joint + 1 < model.njnt else model.nv
    return range(start, end)


BIAS_CONVENTIONS = ("code", "caption")


def scaled_range(true: float, bias: float, sigma: float, convention: str = "code") -> tuple[float, float]:
    """The uniform range of Table 1's (bias, sigma) parameters, read one of two ways the paper's sources disagree on:

    - ``"code"``, the default, the authors' public MPPI code (mjmpc's ``gym_env_wrapper.py``): mean ``(1 + bias) *
      true``, uniform within ``mean * (1 +- sigma)``; FetchPushBlock's block: 0.74 to 1.96 x true;
    - ``"caption"``, Table 1's caption read literally: mean ``bias * true``, range ``[-sigma, sigma] * true`` about
      it; FetchPushBlock's block: -0.10 to 0.80 x true, so 12 % of its masses and sizes fall on the floor (1 % of true).
    """
    if convention == "code":
        mean = (1 + bias) * true
        return mean * (1 - sigma), mean * (1 + sigma)
    if convention == "caption":
        return true * (bias - sigma), true * (bias + sigma)
    raise ValueError(
        f"bias_convention must be one of {BIAS_CONVENTIONS} (see mpq_envs.parameters.scaled_range), got {convention!r}"
    )


def with_convention(parameters: Sequence[Parameter], convention: str) -> tuple[Parameter, ...]:
    """A task's parameters with their biased ranges read by ``convention`` (``"code"`` or ``"caption"``)."""
    scaled_range(1.0, 0.0, 0.0, convention)  # checks the name even for tasks without scaled parameters
    return tuple(p.with_convention(convention) for p in parameters)


def check_dynamics(dynamics: str | dict[str, float], names: Sequence[str]) -> str | dict[str, float]:
    """Raise a clear error unless ``dynamics`` is ``"true"``, ``"biased"`` or a dict of known parameter names."""
    if isinstance(dynamics, str):
        if dynamics not in ("true", "biased"):
            raise ValueError(f"dynamics must be 'true', 'biased' or a dict of parameters {list(names)}, got {dynamics!r}")
        return dynamics
    if not isinstance(dynamics, dict):
        raise TypeError(f"dynamics must be a str or a dict, got {type(dynamics).__name__}")
    unknown = set(dynamics) - set(names)
    if unknown:
        raise ValueError(f"Unknown parameters {sorted(unknown)}; the known ones are {list(names)}")
    return dynamics


def check_resample(resample: str) -> str:
    """When an env draws ``"biased"`` parameters: once per episode or every step (domain randomization)."""
    if resample not in ("reset", "step"):
        raise ValueError(f"resample must be 'reset' or 'step' (domain randomization), got {resample!r}")
    return resample


def check_redraw_fraction(redraw_fraction: float) -> float:
    """The share of a planning call's parameter draws that are new, in (0, 1]
    (:class:`mpq_envs.parameter_writing.ModelPool`)."""
    if not 0 < redraw_fraction <= 1:
        raise ValueError(
            f"redraw_fraction must be in (0, 1] (1: a fresh parameter draw for every rollout of every planning call; "
            f"smaller: reuse earlier draws, faster for small models), got {redraw_fraction}"
        )
    return float(redraw_fraction)


def check_values(values: dict[str, object], floors: dict[str, float]) -> dict[str, float]:
    """Explicit parameter values as floats, each finite and at or above its physical floor (``floors``, by name);
    anything else is refused with the parameter's name and valid range."""
    checked = {}
    for name, value in values.items():
        try:
            number = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            number = math.nan
        if not (math.isfinite(number) and number >= floors[name]):
            bound = f" >= {floors[name]:g} (its physical floor)" if math.isfinite(floors[name]) else ""
            raise ValueError(f"dynamics[{name!r}] must be a finite number{bound}, got {value!r}")
        checked[name] = number
    return checked


def parse_dynamics(dynamics: str | dict[str, float], parameters: Sequence[Parameter]) -> str | dict[str, float]:
    """Check ``dynamics`` and return ``"true"``, ``"biased"`` or the full dict of explicit values (:func:`check_values`)."""
    dynamics = check_dynamics(dynamics, [p.name for p in parameters])
    if isinstance(dynamics, str):
        return dynamics
    values = {p.name: dynamics.get(p.name, p.true) for p in parameters}
    return check_values(values, {p.name: p.floor for p in parameters})


def sample_parameters(
    dynamics: str | dict[str, float], parameters: Sequence[Parameter], rng: np.random.Generator, n: int
) -> dict[str, np.ndarray]:
    """n values (n,) per parameter: the true ones, the explicit ones, or uniform draws over the biased ranges."""
    values = {}
    for p in parameters:
        if dynamics == "true":
            values[p.name] = np.full(n, p.true)
        elif dynamics == "biased":
            values[p.name] = p.at_floor(rng.uniform(*p.biased_range, size=n))
        else:
            values[p.name] = np.full(n, dynamics[p.name])
    return values
