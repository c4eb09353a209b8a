"""Dynamics parameters of MuJoCo tasks: true values, the paper's biased distributions (Table 1), per-rollout draws.

A task lists its :class:`Parameter` s; ``dynamics`` is then ``"true"``, ``"biased"`` (uniform over each biased range)
or a dict of explicit values. Any MuJoCo model's parameters can be named the same way, as Table 1 lists the paper's
(:func:`uncertain_parameters`):

    {"pole_mass": {"field": "body_mass", "name": "pole", "range": [0.5, 2.0], "scale": True}}

One rule for values below a parameter's physical floor (a small positive mass, inertia or size; zero for a damping,
friction or stiffness), on every task: an explicit value must be finite and at or above the floor, or it is refused
with an error that names the parameter and its valid range (:func:`check_values`); biased draws below it, which
Table 1's wide ranges make (the caption's reading of FetchPushBlock's, say), are clipped to the floor, a property of
the distribution and documented with it.
"""

from __future__ import annotations

import copy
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
    :param field: the MjModel array that holds it, e.g. ``"body_mass"``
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
    field: str
    element: tuple[str, str | tuple[str, ...]]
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
    """The fraction of a planning call's parameter draws that are new (:class:`ModelPool`): in (0, 1]."""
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


# What a name in an uncertain-parameter spec names, by the MjModel field's prefix, and how many of them a model has.
ELEMENT_KINDS = {
    "body_": ("body", "nbody"),
    "geom_": ("geom", "ngeom"),
    "jnt_": ("joint", "njnt"),
    "dof_": ("joint", "nv"),  # a dof is named by its joint
    "tendon_": ("tendon", "ntendon"),
    "actuator_": ("actuator", "nu"),
}
ELEMENT_COUNTS = {"body": "nbody", "geom": "ngeom", "joint": "njnt", "tendon": "ntendon", "actuator": "nu"}
# Physical floors of a spec's values (for "scale": of the factor): above zero for these, at or above it for those.
POSITIVE_FIELDS = frozenset({"body_mass", "body_inertia", "geom_size"})
POSITIVE_FLOOR = 1e-9
NONNEGATIVE_FIELDS = frozenset(
    {"geom_friction", "dof_damping", "dof_frictionloss", "dof_armature", "jnt_stiffness", "jnt_margin",
     "tendon_stiffness", "tendon_damping", "tendon_frictionloss", "tendon_armature", "geom_margin"}
)  # fmt: skip
SPEC_KEYS = ("field", "name", "range", "scale", "column", "floor")
# Fields that MuJoCo derives from the others (mj_setConst, the compiler): a value written there would be overwritten.
DERIVED_FIELDS = frozenset(
    {"body_subtreemass", "body_invweight0", "dof_invweight0", "dof_M0", "tendon_length0", "tendon_invweight0",
     "actuator_length0", "actuator_acc0", "geom_rbound", "geom_aabb"}
)  # fmt: skip


def parameter_fields(model: mujoco.MjModel, prefix: str) -> list[str]:
    """The MjModel's float arrays with one row per element of the prefix's kind: what a spec's "field" may be."""
    count = getattr(model, ELEMENT_KINDS[prefix][1])
    return sorted(
        name
        for name in dir(model)
        if name.startswith(prefix)
        and name not in DERIVED_FIELDS
        and isinstance(array := getattr(model, name), np.ndarray)
        and array.dtype == np.float64
        and array.shape[:1] == (count,)
    )


def default_floor(field: str) -> float:
    if field in POSITIVE_FIELDS:
        return POSITIVE_FLOOR
    return 0.0 if field in NONNEGATIVE_FIELDS else -math.inf


def uncertain_parameter(model: mujoco.MjModel, name: str, entry: dict) -> Parameter:
    """One entry of :func:`uncertain_parameters`' spec as a :class:`Parameter` of ``model``, or a clear error."""
    where = f"uncertain parameter {name!r}"
    if not isinstance(entry, dict):
        raise TypeError(f"{where} must be a dict with keys {SPEC_KEYS}, got {entry!r}")
    unknown = sorted(set(entry) - set(SPEC_KEYS))
    missing = [key for key in ("field", "name", "range") if key not in entry]
    if unknown or missing:
        raise ValueError(f"{where}: unknown keys {unknown}, missing keys {missing}; the keys are {SPEC_KEYS}")
    field = entry["field"]
    prefix = next((prefix for prefix in ELEMENT_KINDS if str(field).startswith(prefix)), None)
    if prefix is None or field not in parameter_fields(model, prefix):
        valid = parameter_fields(model, prefix) if prefix else list(ELEMENT_KINDS)
        what = f"the {ELEMENT_KINDS[prefix][0]} fields of this model are" if prefix else "a field starts with one of"
        raise ValueError(f"{where}: {field!r} is not an MjModel field it can set; {what} {valid}")
    kind = ELEMENT_KINDS[prefix][0]
    names = entry["name"]
    names = (names,) if isinstance(names, str) else tuple(names)
    known = [getattr(model, kind)(i).name for i in range(getattr(model, ELEMENT_COUNTS[kind]))]
    if not names or any(element not in known for element in names):
        named = [element for element in known if element]
        raise ValueError(f"{where}: no {kind} named {sorted(set(names) - set(known)) or names}; this model's are {named}")
    if kind == "body" and "world" in names:
        raise ValueError(f"{where}: the world body has no mass or inertia to be unsure of; name a moving body")
    element = (kind, names[0] if len(names) == 1 else names)
    scale = entry.get("scale", False)
    if not isinstance(scale, bool):
        raise TypeError(f"{where}: 'scale' must be true or false, got {scale!r}")
    width = getattr(model, field).shape[1] if getattr(model, field).ndim > 1 else 1
    column = entry.get("column")
    if column is not None and (isinstance(column, bool) or not isinstance(column, int) or not 0 <= column < width):
        raise ValueError(f"{where}: 'column' of {field} must be an int from 0 to {width - 1}, got {column!r}")
    floor = entry.get("floor", default_floor(field))
    if isinstance(floor, bool) or not isinstance(floor, (int, float, np.integer, np.floating)) or math.isnan(floor):
        raise ValueError(f"{where}: 'floor' must be a number (the physical floor of its values), got {floor!r}")
    floor = float(floor)
    low, high = check_range(where, entry["range"], floor)
    probe = Parameter(name, 1.0, (low, high), floor, field, element, column)
    nominal = np.array(getattr(model, field)[probe.index(model)], dtype=np.float64).ravel()
    if scale:
        return dataclasses.replace(probe, nominal=tuple(nominal.tolist()))
    if not np.all(nominal == nominal[0]):
        raise ValueError(
            f"{where}: {field} of {names} has {nominal.size} different entries {nominal.tolist()}, and one value would "
            f"replace them all: give 'scale': true to scale them together"
            + (f", or 'column' (0 to {width - 1}) for one entry of each row" if width > 1 and column is None else "")
        )
    return dataclasses.replace(probe, true=float(nominal[0]))


def check_range(where: str, bounds: object, floor: float) -> tuple[float, float]:
    numbers = isinstance(bounds, (list, tuple, np.ndarray)) and all(
        isinstance(bound, (int, float, np.integer, np.floating)) and not isinstance(bound, (bool, np.bool_))
        for bound in bounds
    )
    try:  # a string such as "12" is refused, not read as [1, 2]
        low, high = (float(bound) for bound in bounds) if numbers else (math.nan, math.nan)  # type: ignore[union-attr]
    except ValueError:
        low = high = math.nan
    if not (math.isfinite(low) and math.isfinite(high) and floor <= low <= high):
        above = f", at or above {floor:g} (its physical floor)" if math.isfinite(floor) else ""
        raise ValueError(f"{where}: 'range' must be [low, high], finite, low <= high{above}; got {bounds!r}")
    return low, high


def uncertain_parameters(model: mujoco.MjModel, spec: dict[str, dict]) -> tuple[Parameter, ...]:
    """Parameters of any MuJoCo model, named as Table 1 names the paper's: ``{name: entry}``, where an entry is

    - ``"field"``: an MjModel array with a row per body, geom, joint, dof, tendon or actuator, e.g. ``"body_mass"``,
      ``"geom_friction"``, ``"dof_damping"`` (a ``dof_`` field is named by its joint: all of the joint's dofs);
    - ``"name"``: the element's name in the MJCF, or a list of names that share the value;
    - ``"range"``: [low, high] of the uniform biased draw;
    - ``"scale"`` (default false): the range (and an explicit value in ``dynamics``) is a factor on the model's own
      values, which keeps their ratios (an inertia's axes); otherwise it is the value itself, whose true value is the
      model's;
    - ``"column"`` (optional): one entry of each row (0: the sliding friction of ``geom_friction``);
    - ``"floor"`` (optional): the physical floor that explicit values must respect; by default above 0 for masses,
      inertias and sizes, at or above 0 for frictions, dampings and stiffnesses, none otherwise.

    The true values are read from ``model`` now, so give it with the MJCF's own values.
    """
    if not isinstance(spec, dict) or not spec:
        raise TypeError(
            "uncertain must be a non-empty dict {name: {'field': ..., 'name': ..., 'range': [low, high]}}, e.g. "
            f"{{'pole_mass': {{'field': 'body_mass', 'name': 'pole', 'range': [0.5, 2.0], 'scale': True}}}}; got {spec!r}"
        )
    parameters = tuple(uncertain_parameter(model, str(name), entry) for name, entry in spec.items())
    for i, p in enumerate(parameters):  # two writing the same entries: the first would be inert, yet calibrated
        for q in parameters[:i]:
            same_rows = set(np.atleast_1d(p.row(model)).tolist()) & set(np.atleast_1d(q.row(model)).tolist())
            if p.field == q.field and same_rows and (p.column is None or q.column is None or p.column == q.column):
                raise ValueError(
                    f"uncertain parameters {q.name!r} and {p.name!r} both set {p.field} of the same element: the later "
                    "write would replace the other's values. Name each entry once (or give each its own 'column')."
                )
    return parameters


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
