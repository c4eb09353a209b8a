"""Properties of MPPI's weights, free energy and actions that hold for any costs (hypothesis), and the planner under
numerical faults: inf / NaN costs or Q values, and every sample equally bad."""

import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from sb3_mpq.planner import MPPIPlanner, softmin

temperatures = st.floats(min_value=1e-3, max_value=1e3)
finite_costs = arrays(
    np.float64,
    st.tuples(st.integers(1, 4), st.integers(1, 32)),  # (E, N)
    elements=st.floats(min_value=-1e6, max_value=1e6),
)
faulty_costs = arrays(
    np.float64,
    st.tuples(st.integers(1, 4), st.integers(1, 32)),
    elements=st.one_of(st.floats(min_value=-1e12, max_value=1e12), st.sampled_from([np.inf, -np.inf, np.nan])),
)


@given(costs=faulty_costs, temperature=temperatures)
def test_weights_are_a_distribution_for_any_costs(costs, temperature):
    weights, free_energy, _, _ = softmin(costs, temperature)
    assert np.all(np.isfinite(weights)) and np.all(weights >= 0)
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, rtol=1e-12)
    assert not np.any(np.isnan(free_energy))


@given(costs=finite_costs, temperature=temperatures, shift=st.floats(min_value=-1e3, max_value=1e3))
def test_constant_cost_shift_moves_only_the_free_energy(costs, temperature, shift):
    weights, free_energy, _, _ = softmin(costs, temperature)
    shifted_weights, shifted_free_energy, _, _ = softmin(costs + shift, temperature)
    # Rounding of costs + shift is relative to the costs' size, then divided by the temperature in the exponent.
    tolerance = 1e-9 * (1 + np.abs(costs).max() + abs(shift)) / temperature
    np.testing.assert_allclose(shifted_weights, weights, atol=max(1e-9, 10 * tolerance))
    np.testing.assert_allclose(shifted_free_energy, free_energy + shift, atol=1e-9 * (1 + np.abs(costs).max() + abs(shift)))


@given(costs=finite_costs, temperature=temperatures)
def test_free_energy_lies_between_the_best_cost_and_the_mean_cost(costs, temperature):
    _, free_energy, _, _ = softmin(costs, temperature)
    best, n_samples = costs.min(axis=1), costs.shape[1]
    slack = 1e-9 * (1 + np.abs(costs).max(axis=1))
    assert np.all(free_energy >= best - slack)
    assert np.all(free_energy <= best + temperature * np.log(n_samples) + slack)
    assert np.all(free_energy <= costs.mean(axis=1) + slack)


class RandomCostModel:
    """Costs drawn from ``cost_values`` (inf and NaN included), whatever the actions; records the actions it gets."""

    state_dim = 1
    feature_dim = 1

    def __init__(self, low, high, cost_values, seed=0):
        self.action_space = spaces.Box(np.asarray(low), np.asarray(high), dtype=np.float64)
        self.cost_values = np.asarray(cost_values, dtype=np.float64)
        self.rng = np.random.default_rng(seed)
        self.actions = []

    def seed(self, seed=None):
        pass

    def rollout(self, states, actions):
        self.actions.append(actions.copy())
        costs = self.rng.choice(self.cost_values, size=actions.shape[:2])
        return costs, states.copy()


bounds = st.tuples(st.floats(-100, 100), st.floats(1e-3, 100)).map(lambda lb: (lb[0], lb[0] + lb[1]))


@settings(max_examples=50, deadline=None)
@given(
    action_bounds=st.lists(bounds, min_size=1, max_size=3),
    noise_cov=st.floats(1e-4, 1e4),
    horizon=st.integers(1, 6),
    n_iters=st.integers(1, 3),
    cost_values=st.lists(st.sampled_from([0.0, 1.0, -5.0, 1e300, np.inf, -np.inf, np.nan]), min_size=1, max_size=4),
    start_mean=st.floats(-1e3, 1e3),
)
def test_planned_actions_are_finite_and_within_bounds(action_bounds, noise_cov, horizon, n_iters, cost_values, start_mean):
    low, high = np.array(action_bounds).T
    model = RandomCostModel(low, high, cost_values)
    planner = MPPIPlanner(model, horizon, 16, noise_cov, temperature=0.1, step_size=0.5, gamma=0.9, seed=0)
    mean = np.full((3, horizon, len(low)), start_mean)  # possibly far outside the bounds
    result = planner.plan(np.zeros((3, 1)), mean, lambda features, actions: np.zeros(len(actions)), n_iters)
    sampled = np.concatenate(model.actions)
    assert np.all(sampled >= low) and np.all(sampled <= high)
    assert np.all(np.isfinite(result.mean)) and np.all(result.mean >= low) and np.all(result.mean <= high)
    assert not np.any(np.isnan(result.free_energy))


def test_nan_and_inf_samples_get_zero_weight_and_are_counted():
    costs = np.array([[1.0, np.nan, 2.0, np.inf], [np.nan, np.nan, np.nan, np.nan]])
    weights, free_energy, nonfinite, invalid = softmin(costs, temperature=1.0)
    assert weights[0, 1] == 0.0 and weights[0, 3] == 0.0 and weights[0, 0] > weights[0, 2] > 0
    np.testing.assert_allclose(weights[1], 0.25)  # all equally bad: uniform, the mean moves by the mean noise
    assert np.isfinite(free_energy[0]) and not np.isnan(free_energy[1])
    assert nonfinite.sum(axis=1).tolist() == [2, 4] and invalid.tolist() == [False, True]


def test_nan_q_values_are_survived_and_counted():
    model = RandomCostModel([-1.0], [1.0], [1.0])
    planner = MPPIPlanner(model, 3, 8, 1.0, temperature=0.1, step_size=0.5, gamma=0.9, seed=0)

    def half_nan_q(features, actions):
        q = np.zeros(len(actions))
        q[::2] = np.nan
        return q

    result = planner.plan(np.zeros((2, 1)), None, half_nan_q, n_iters=2)
    assert result.n_nonfinite.tolist() == [8, 8]  # 4 of 8 samples per state, in each of 2 iterations
    assert not result.invalid_free_energy.any() and np.all(np.isfinite(result.free_energy))
    assert np.all(np.isfinite(result.mean))


extreme_costs = arrays(
    np.float64,
    st.tuples(st.integers(1, 3), st.integers(1, 16)),
    elements=st.one_of(
        st.floats(min_value=-1e308, max_value=1e308),
        st.sampled_from([0.0, 1e-300, 1e307, -1e307, np.finfo(float).max, np.inf, -np.inf, np.nan]),
    ),
)


@given(costs=extreme_costs, temperature=st.one_of(st.floats(5e-324, 1e3), st.sampled_from([5e-324, 1e-308, 1e-300])))
def test_weights_and_free_energy_survive_costs_up_to_1e308_and_temperatures_down_to_the_smallest_float(costs, temperature):
    weights, free_energy, nonfinite, invalid = softmin(costs, temperature)
    assert np.all(np.isfinite(weights)) and np.all(weights >= 0)
    assert np.all(invalid >= nonfinite.all(axis=1)) and np.all(np.isfinite(free_energy))  # flagged, not inf or NaN
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, rtol=1e-12)
    assert not np.any(np.isnan(free_energy))
    finite_rows = ~nonfinite.all(axis=1)
    best = np.where(nonfinite, np.inf, costs).argmin(axis=1)
    assert np.all(weights[finite_rows, best[finite_rows]] == weights[finite_rows].max(axis=1))  # the best weighs most


def test_huge_finite_costs_or_a_tiny_temperature_plan_finite_actions():
    for cost_values, temperature in (([1e307, 2e307], 0.15), ([1.0, 2.0], 1e-308), ([1e300, -1e300], 5e-324)):
        model = RandomCostModel([-2.0], [2.0], cost_values)
        planner = MPPIPlanner(model, 4, 16, 1.0, temperature=temperature, step_size=0.5, gamma=0.9, seed=0)
        result = planner.plan(np.zeros((2, 1)), n_iters=2)
        assert np.all(np.isfinite(result.mean)) and np.all(np.abs(result.mean) <= 2.0)
        assert np.all(np.isfinite(result.free_energy)) and result.n_nonfinite.sum() == 0


class FaultyModel(RandomCostModel):
    """:class:`RandomCostModel` whose features may be inf or NaN too, for a Q-function that sees them."""

    def rollout(self, states, actions):
        costs, _ = super().rollout(states, actions)
        return costs, self.rng.choice(self.cost_values, size=(len(actions), 1))


magnitudes = st.sampled_from([0.0, 5e-324, 1.0, -1.0, 1e150, -1e150, 1e307, -1e307, 1e308, -1e308, np.inf, -np.inf, np.nan])


@settings(max_examples=120, deadline=None)
@given(
    action_bounds=st.lists(bounds, min_size=1, max_size=2),
    noise_cov=st.sampled_from([1e-150, 1e-4, 1.0, 1e4, 1e150]),
    temperature=st.sampled_from([5e-324, 1e-308, 1e-3, 1.0, 1e150, 1e308]),
    step_size=st.sampled_from([1e-300, 0.5, 1.0, 1e308]),
    horizon=st.integers(1, 4),
    cost_values=st.lists(magnitudes, min_size=1, max_size=4),
    q_values=st.lists(magnitudes, min_size=1, max_size=4),
    nonfinite_states=st.booleans(),
    options=st.fixed_dictionaries(
        {"clip_samples": st.booleans(), "discount_control_cost": st.booleans(), "fresh_free_energy": st.booleans()}
    ),
)
def test_fault_suite_actions_stay_finite_and_in_bounds_and_free_energies_finite_or_flagged(
    action_bounds, noise_cov, temperature, step_size, horizon, cost_values, q_values, nonfinite_states, options
):
    """Any accepted settings, costs and Q-values from 0 to 1e308, inf and NaN, NaN start states: every action the
    planner returns is finite and within the bounds, and every free energy finite, flagged where it is junk."""
    low, high = np.array(action_bounds).T
    model = FaultyModel(low, high, cost_values)
    planner = MPPIPlanner(model, horizon, 8, noise_cov, temperature, step_size, gamma=0.9, seed=0, **options)
    q_rng = np.random.default_rng(1)
    states = np.full((3, 1), np.nan if nonfinite_states else 0.0)
    warm = np.random.default_rng(2).uniform(low, high, size=(3, horizon, len(low)))
    for mean in (None, warm):
        result = planner.plan(states, mean, lambda f, a: q_rng.choice(q_values, size=len(a)), n_iters=2, for_value=True)
        assert np.all(np.isfinite(result.mean)) and np.all(result.mean >= low) and np.all(result.mean <= high)
        assert np.all(np.isfinite(result.free_energy))
        all_samples_failed = result.n_nonfinite == 8 * (3 if options["fresh_free_energy"] else 2)
        assert np.all(result.invalid_free_energy[all_samples_failed])


def test_a_nonfinite_warm_start_is_refused():
    planner = MPPIPlanner(RandomCostModel([-1.0], [1.0], [1.0]), 3, 8, 1.0, temperature=0.1, step_size=0.5, gamma=0.9)
    for bad in (np.nan, np.inf):
        with pytest.raises(ValueError, match="mean .* must be finite"):
            planner.plan(np.zeros((1, 1)), np.full((1, 3, 1), bad))


@pytest.mark.parametrize("noise_cov", [5e-324, 1e-320])
def test_a_noise_cov_whose_inverse_overflows_is_refused(noise_cov):
    with pytest.raises(ValueError, match="finite inverse"):
        MPPIPlanner(RandomCostModel([-1.0], [1.0], [1.0]), 3, 8, noise_cov, temperature=0.1, step_size=0.5, gamma=0.9)
