"""Naming the uncertain parameters of any MuJoCo model by its MJCF names, as Table 1 names the paper's: a spec entry
per parameter (the MjModel field, the elements it applies to, its range, and whether the range scales the model's own
values), checked against the model and turned into :class:`~mpq_envs.parameters.Parameter` s.

    {"pole_mass": {"field": "body_mass", "name": "pole", "range": [0.5, 2.0], "scale": True}}
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from mpq_envs.parameters import Parameter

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
