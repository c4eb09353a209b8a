"""Online calibration of the planner's biased model from real transitions: the cross-entropy method over its parameter
distribution, scored by k-step predictions.

MPQ's premise is a simulator that is wrong in ways the user cannot measure, yet every real transition says something
about the true masses, frictions and dampings. :class:`ModelCalibration` draws a population of parameter values from
the model's current uniform ranges, resets the batched model to real states, gives it the real actions that
followed, and scores each draw by how far its predicted states fall from the real ones over k steps (each state
entry in units of its spread in the data). The ranges are refit to the best draws (the elites): a uniform range
with their mean and standard deviation, kept inside the prior (the ranges the model started from) and at least
``breadth_floor`` of the prior's width. A model may declare ``parameter_floors()``, each parameter's physical floor
(a damping's 0): a draw below it simulates as the floor, so it is scored and refit as the floor, and a range's mean
stays at or above it (a wide prior reaching below the floor would otherwise refit to a mean the physics never takes).

A parameter the data cannot identify (a pendulum's mass when no torque acts) would still shrink under plain
cross-entropy: the elites are then a random subset of the draws, whose spread is a little smaller each time, and
their mean wanders, until the range sits on a wrong value. So a parameter is refit only where the elites differ
from the whole population more than a random subset would: their variance below the 5 % quantile of a random
subset's (chi-squared), or their mean more than 2.5 standard errors away. Otherwise its range stays as it is.

A model is calibratable when it has ``parameter_ranges()``, ``set_parameter_ranges(ranges)``,
``dynamics_state(states)`` and ``predict_states(values, states, actions)`` (the pendulum's and every
``mpq_envs.mujoco_model.MujocoModel``). There is no SB3 in this module: :class:`sb3_mpq.MPQ` feeds it windows of its
replay buffer after every real episode (``calibrate_model=True``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sb3_mpq.planner import BatchedModel, check_count, check_real


class CalibratableModel(BatchedModel, Protocol):
    """What calibration needs of the planner's model beyond planning (the MuJoCo tasks', the pendulum's, the stock
    envs' with a vectorized reward): its biased ranges read and set, and its predictions at given parameters."""

    dynamics: str | dict[str, float]

    def parameter_ranges(self) -> dict[str, tuple[float, float]]:
        """The uniform ranges that ``"biased"`` draws come from, by parameter name."""
        ...

    def set_parameter_ranges(self, ranges: dict[str, tuple[float, float]]) -> None:
        """Draw ``"biased"`` parameters from these ranges from now on."""
        ...

    def dynamics_state(self, states: np.ndarray) -> np.ndarray:
        """The part of states (..., state_dim) that the dynamics move and a calibration compares."""
        ...

    def predict_states(self, values: dict[str, np.ndarray], states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """The states (P, W, k, state_dim) that P draws (``values``: (P,) per parameter) predict from W real states
        (W, state_dim) under the real actions that followed them (W, k, A)."""
        ...


CALIBRATABLE = ("parameter_ranges", "set_parameter_ranges", "dynamics_state", "predict_states")  # its methods


def check_calibratable(model: object) -> None:
    """Refuse a model that is not a :class:`CalibratableModel` with ``"biased"`` dynamics, saying what it lacks."""
    missing = [name for name in CALIBRATABLE if not callable(getattr(model, name, None))]
    if missing:
        raise TypeError(
            f"calibrate_model needs a planner model with {CALIBRATABLE}; {type(model).__name__} lacks {missing} "
            "(the clone-and-step model of a stock env whose reward is not vectorized cannot predict at given "
            "parameters)"
        )
    if getattr(model, "dynamics", "biased") != "biased":
        raise ValueError(
            f"calibrate_model refits the distribution of biased parameters, but the planner's model has dynamics="
            f"{model.dynamics!r}: plan on model_env_kwargs={{'dynamics': 'biased'}}"
        )


def physical_floors(model) -> dict[str, float]:
    """The physical floors a model declares for its parameters (none: every value simulates as itself)."""
    return model.parameter_floors() if hasattr(model, "parameter_floors") else {}


@dataclass
class Windows:
    """Real transitions for a calibration: W start states (W, state_dim), the k actions that followed each
    (W, k, A) and the k states they reached (W, k, state_dim)."""

    states: np.ndarray
    actions: np.ndarray
    next_states: np.ndarray

    def finite(self) -> tuple[Windows, int]:
        """The windows whose states, actions and next states are all finite, and how many others were dropped: one
        NaN in a real state would make every draw's error NaN."""
        keep = (
            np.isfinite(self.states).all(axis=1)
            & np.isfinite(self.actions).all(axis=(1, 2))
            & np.isfinite(self.next_states).all(axis=(1, 2))
        )
        return Windows(self.states[keep], self.actions[keep], self.next_states[keep]), int((~keep).sum())

    @classmethod
    def of_episodes(cls, episodes: list[tuple[np.ndarray, np.ndarray]], k: int, n: int, rng: np.random.Generator) -> Windows:
        """``n`` of the windows of ``k`` steps inside logged episodes, each ``(states (T + 1, state_dim), actions
        (T, A))``, drawn without replacement (all of them where there are fewer): real data to validate a
        calibration on."""
        starts = [(e, t) for e, (_, actions) in enumerate(episodes) for t in range(len(actions) - k + 1)]
        if not starts:
            raise ValueError(f"no episode has {k} steps for a window of k_steps={k}")
        chosen = [starts[i] for i in sorted(rng.choice(len(starts), size=min(n, len(starts)), replace=False))]
        return cls(
            states=np.stack([episodes[e][0][t] for e, t in chosen]),
            actions=np.stack([episodes[e][1][t : t + k] for e, t in chosen]),
            next_states=np.stack([episodes[e][0][t + 1 : t + k + 1] for e, t in chosen]),
        )


class ModelCalibration:
    """Cross-entropy refit of a calibratable model's uniform parameter ranges (see the module docstring).

    :param population: parameter draws scored per iteration (at least 8)
    :param elite_fraction: the share of the population the ranges are refit to (at least 4 draws)
    :param n_iters: cross-entropy iterations per update
    :param k_steps: length of the predicted windows
    :param n_windows: real windows per update (drawn from all the real data there is)
    :param breadth_floor: the smallest width of a range, as a fraction of its prior's width
    :param smoothing: the share of the way the model's ranges move to each update's estimate (1: the estimate)
    :param seed: seed of the draws
    """

    def __init__(
        self,
        population: int = 64,
        elite_fraction: float = 0.125,
        n_iters: int = 3,
        k_steps: int = 5,
        n_windows: int = 32,
        breadth_floor: float = 0.05,
        smoothing: float = 0.5,
        seed: int | None = None,
    ):
        for name, value in (("population", population), ("n_iters", n_iters), ("k_steps", k_steps), ("n_windows", n_windows)):
            check_count(value, name, "a count of ModelCalibration")
        for name, value in (("elite_fraction", elite_fraction), ("breadth_floor", breadth_floor), ("smoothing", smoothing)):
            check_real(value, name, "a share of ModelCalibration")
        if population < 8 or not 0 < elite_fraction < 1 or n_iters < 1 or k_steps < 1 or n_windows < 1:
            raise ValueError(
                "ModelCalibration needs population >= 8, elite_fraction in (0, 1), n_iters, k_steps and n_windows "
                f">= 1; got {population}, {elite_fraction}, {n_iters}, {k_steps}, {n_windows}"
            )
        if not 0 < breadth_floor <= 1 or not 0 < smoothing <= 1:
            raise ValueError(f"breadth_floor and smoothing must be in (0, 1], got {breadth_floor} and {smoothing}")
        # At least 4 elites: with fewer, no spread tells the informative from a random subset (:meth:`informative`).
        self.population = int(population)
        self.n_elites = min(self.population - 1, max(4, math.ceil(elite_fraction * population)))
        self.n_iters, self.k_steps, self.n_windows = int(n_iters), int(k_steps), int(n_windows)
        self.breadth_floor, self.smoothing = float(breadth_floor), float(smoothing)
        self.rng = np.random.default_rng(seed)
        self.prior: dict[str, tuple[float, float]] | None = None  # the model's ranges before the first update
        self.history: list[dict[str, float]] = []  # what each update returned, in order
        self.n_dropped_windows = 0  # windows with an inf or NaN entry, left out of the updates

    def draw(self, ranges: dict[str, tuple[float, float]], n: int, floors: dict[str, float]) -> dict[str, np.ndarray]:
        """n values of each parameter, uniform in its range, as the physics takes them (one below its floor is it)."""
        return {
            name: np.maximum(self.rng.uniform(low, high, size=n), floors.get(name, -math.inf))
            for name, (low, high) in ranges.items()
        }

    def errors(self, model, values: dict[str, np.ndarray], windows: Windows) -> np.ndarray:
        """Each draw's k-step prediction error (P,): the mean squared difference to the real states, each entry in
        units of its standard deviation over the windows (at least a hundredth of the largest entry's); a draw whose
        simulation diverged scores inf."""
        predicted = model.dynamics_state(model.predict_states(values, windows.states, windows.actions))
        real = model.dynamics_state(windows.next_states)  # (W, k, d)
        spread = real.reshape(-1, real.shape[-1]).std(axis=0)
        # An entry the real data hardly moves (a joint at rest, a block no one touched) is measured in a hundredth of
        # the largest spread, so that a draw predicting a millimetre there does not outweigh every other entry. Not of
        # the median: on FetchPushBlock most entries are still (fingers, head, the block), the median spread is 1e-8,
        # and a block settling 0.1 mm apart scored 1e12.
        scale = np.maximum(spread, 0.01 * spread.max() + 1e-12)
        errors = np.mean(((predicted - real[None]) / scale) ** 2, axis=(1, 2, 3))
        return np.where(np.isfinite(errors), errors, np.inf)

    def prediction_error(self, model, ranges: dict[str, tuple[float, float]], windows: Windows) -> float:
        """The median k-step prediction error of draws from ``ranges``: how well a distribution predicts the data.
        A median, since a few draws whose simulation goes wild (BallInCupSparse's prior: errors of 1e4 and more)
        would make a mean the error of those draws alone."""
        return float(np.median(self.errors(model, self.draw(ranges, self.population, physical_floors(model)), windows)))

    def update(self, model: CalibratableModel, windows: Windows, heldout: Windows | None = None) -> dict[str, float]:
        """Refit the model's ranges to ``windows`` and set them; returns what to log: each parameter's mean and
        standard deviation under the new ranges and the elites' prediction error, and, given ``heldout`` windows
        that no earlier update has seen (the newest episode's), the prediction errors on them of the ranges before
        this update (``heldout_error``) and of the prior (``prior_heldout_error``): what calibration gained on new
        data.

        Each update searches afresh from the prior, so that its estimate depends on the data alone (chained refits
        across updates would compound the small shrinkage of every refit); the first sets the model's ranges, each
        later one moves them a share ``smoothing`` of the way from where they were to its estimate."""
        previous = model.parameter_ranges()
        first = self.prior is None
        if first:
            self.prior = dict(previous)
        windows, dropped = windows.finite()
        self.n_dropped_windows += dropped
        checked: dict[str, float] = {}
        if heldout is not None:
            heldout, dropped = heldout.finite()
            self.n_dropped_windows += dropped
        if heldout is not None and len(heldout.states):
            checked["heldout_error"] = self.prediction_error(model, previous, heldout)
            checked["prior_heldout_error"] = self.prediction_error(model, self.prior, heldout)
        checked["n_dropped_windows"] = self.n_dropped_windows
        if not len(windows.states):  # nothing finite to fit: the ranges stay
            stats = {"prediction_error": math.nan, **checked, **self.range_stats(previous)}
            self.history.append(stats)
            return stats
        ranges, elite_error = dict(self.prior), math.inf
        for _ in range(self.n_iters):
            values = self.draw(ranges, self.population, physical_floors(model))
            errors = self.errors(model, values, windows)
            if not np.isfinite(errors).any():
                break  # every draw diverged: no evidence
            elites = np.argsort(errors)[: self.n_elites]
            elite_error = float(np.mean(errors[elites][np.isfinite(errors[elites])]))
            for name, population in values.items():
                if self.informative(population, population[elites]):
                    ranges[name] = self.refit(name, population[elites])
        if not first:  # the first estimate replaces the prior, which it was searched from
            ranges = {name: self.blend(name, previous[name], ranges[name]) for name in ranges}
        model.set_parameter_ranges(ranges)
        stats = {"prediction_error": elite_error, **checked, **self.range_stats(ranges)}
        self.history.append(stats)
        return stats

    @staticmethod
    def range_stats(ranges: dict[str, tuple[float, float]]) -> dict[str, float]:
        """Each parameter's mean and standard deviation under uniform ``ranges``."""
        stats = {}
        for name, (low, high) in ranges.items():
            stats[f"{name}_mean"], stats[f"{name}_std"] = (low + high) / 2, (high - low) / math.sqrt(12)
        return stats

    def informative(self, population: np.ndarray, elite_values: np.ndarray) -> bool:
        """Whether the elites' values of a parameter differ from the population's more than a random subset's do."""
        n = len(elite_values)
        if n < 2:
            return True
        spread = float(np.std(population, ddof=1))
        if spread == 0:
            return False
        shift = abs(float(np.mean(elite_values)) - float(np.mean(population))) / (spread / math.sqrt(n))
        # The 5 % quantile of chi-squared with n - 1 degrees of freedom over n - 1 (Wilson-Hilferty).
        df = n - 1
        low_quantile = (1 - 2 / (9 * df) - 1.645 * math.sqrt(2 / (9 * df))) ** 3
        return float(np.var(elite_values, ddof=1)) / spread**2 < low_quantile or shift > 2.5

    def refit(self, name: str, elite_values: np.ndarray) -> tuple[float, float]:
        """The uniform range with the elites' mean and standard deviation, within the prior and at least
        ``breadth_floor`` of its width."""
        half = math.sqrt(3) * float(np.std(elite_values))  # a uniform's half-width for that standard deviation
        mean = float(np.mean(elite_values))
        return self.bounded(name, mean - half, mean + half)

    def blend(self, name: str, previous: tuple[float, float], estimate: tuple[float, float]) -> tuple[float, float]:
        low = self.smoothing * estimate[0] + (1 - self.smoothing) * previous[0]
        high = self.smoothing * estimate[1] + (1 - self.smoothing) * previous[1]
        return self.bounded(name, low, high)

    def bounded(self, name: str, low: float, high: float) -> tuple[float, float]:
        """[low, high] within the prior, widened about its middle to ``breadth_floor`` of the prior's width."""
        assert self.prior is not None
        prior_low, prior_high = self.prior[name]
        low, high = max(low, prior_low), min(high, prior_high)
        min_width = self.breadth_floor * (prior_high - prior_low)
        if high - low < min_width:
            middle = min(max((low + high) / 2, prior_low + min_width / 2), prior_high - min_width / 2)
            low, high = middle - min_width / 2, middle + min_width / 2
        return low, high
