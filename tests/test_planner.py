"""The planner on problems with known answers: quadratic costs, closed-form free energies, H = 1 soft Q."""

import numpy as np
import pytest
from gymnasium import spaces

from sb3_mpq.planner import MPPIPlanner


class QuadraticModel:
    """State-free model: c(s_t, a_t) = 1/2 q |a_t - target|^2 at every step; features are the start state."""

    state_dim = 1
    feature_dim = 1

    def __init__(self, target, q=1.0, bound=50.0):
        self.target = np.asarray(target, dtype=np.float64)
        self.q = q
        self.action_space = spaces.Box(-bound, bound, shape=self.target.shape, dtype=np.float32)
        self.calls = []

    def seed(self, seed=None):
        pass

    def rollout(self, states, actions):
        self.calls.append(actions.copy())
        costs = 0.5 * self.q * ((actions - self.target) ** 2).sum(axis=-1)  # (B, H)
        return costs, states.copy()


def make_planner(model, **kwargs):
    settings = dict(horizon=1, n_samples=2000, noise_cov=1.0, temperature=1.0, step_size=0.5, gamma=1.0, seed=0)
    settings.update(kwargs)
    return MPPIPlanner(model, **settings)


def test_mean_converges_to_the_optimal_distributions_mean():
    # pi*(a) ~ exp(-q (a - a*)^2 / (2 lambda)) N(a; 0, Sigma): its mean is (q a* / lambda) / (q / lambda + 1 / Sigma).
    # Reaching it (not a*) checks the sign and size of the control-cost term.
    target, q, lam, cov = np.array([1.0, -2.0]), 1.0, 1.0, 1.0
    model = QuadraticModel(target, q=q)
    planner = make_planner(model, horizon=3, temperature=lam, noise_cov=cov)
    result = planner.plan(np.zeros((2, 1)), n_iters=30)
    expected = (q * target / lam) / (q / lam + 1 / cov)
    assert result.mean.shape == (2, 3, 2)
    np.testing.assert_allclose(result.mean, np.broadcast_to(expected, result.mean.shape), atol=0.05)


def test_low_temperature_moves_the_mean_to_the_optimum():
    target = np.array([0.7])
    planner = make_planner(QuadraticModel(target), horizon=2, temperature=0.01, n_samples=500, step_size=0.2)
    mean = planner.plan(np.zeros((1, 1)), n_iters=80).mean
    np.testing.assert_allclose(mean, 0.7 * 100 / 101, atol=0.05)  # the prior's pull is 1 % at this temperature


@pytest.mark.parametrize("n_iters", [1, 4])
def test_free_energy_matches_closed_form(n_iters):
    # Two steps of 1/2 q a^2 (one running cost, one terminal Q) under the prior N(0, Sigma):
    # F = -lambda log E[exp(-(c + Q) / lambda)] = 2 * lambda / 2 * log(1 + q Sigma / lambda), whatever the proposal mean
    # (the control cost is the importance weight).
    q, lam, cov = 2.0, 0.5, 1.5
    model = QuadraticModel(np.zeros(1), q=q)
    planner = make_planner(model, horizon=2, temperature=lam, noise_cov=cov, n_samples=40000)

    def terminal_cost(features, actions):
        return 0.5 * q * (actions**2).sum(axis=-1)

    free_energy = planner.free_energy(np.zeros((3, 1)), terminal_cost, n_iters=n_iters)
    expected = lam * np.log(1 + q * cov / lam)
    np.testing.assert_allclose(free_energy, expected, rtol=0.03)


def test_horizon_one_is_soft_q_with_sampled_actions():
    planner = make_planner(QuadraticModel(np.zeros(1)), horizon=1, n_samples=16, temperature=0.3, noise_cov=4.0, seed=3)
    states = np.array([[0.5], [-1.0]])

    def q_function(features, actions):
        return (features[:, 0] - actions[:, 0]) ** 2

    free_energy = planner.free_energy(states, q_function)
    # The same samples by hand: F(s) = -lambda log(1/N sum_n exp(-Q(s, a_n) / lambda)), a_n ~ N(0, Sigma).
    noise = np.random.default_rng(3).standard_normal((2, 16, 1, 1)) * 2.0
    q_values = (states[:, None, 0] - noise[:, :, 0, 0]) ** 2  # (E, N)
    expected = -0.3 * np.log(np.mean(np.exp(-q_values / 0.3), axis=1))
    np.testing.assert_allclose(free_energy, expected, rtol=1e-10)


def test_free_energy_is_finite_for_huge_and_infinite_costs():
    planner = make_planner(QuadraticModel(np.zeros(1)), horizon=2, temperature=0.01, n_samples=8)
    huge = planner.free_energy(np.zeros((2, 1)), lambda f, a: np.full(len(a), 1e8))
    assert np.all(np.isfinite(huge)) and np.all(huge > 1e7)
    result = planner.plan(np.zeros((2, 1)), terminal_cost=lambda f, a: np.full(len(a), np.inf))
    assert np.all(np.isfinite(result.free_energy)) and np.all(np.isfinite(result.mean))
    assert result.n_nonfinite.tolist() == [8, 8] and result.invalid_free_energy.all()


def test_samples_and_mean_stay_within_action_bounds():
    model = QuadraticModel(np.array([10.0]), bound=1.0)
    planner = make_planner(model, horizon=3, noise_cov=25.0, n_samples=64)
    mean = planner.plan(np.zeros((4, 1)), n_iters=5).mean
    sampled = np.concatenate(model.calls)
    assert sampled.min() >= -1.0 and sampled.max() <= 1.0
    assert mean.max() <= 1.0 and mean.max() > 0.9  # pushed against the bound toward the target at 10


def test_one_model_call_per_iteration_for_the_whole_batch():
    model = QuadraticModel(np.zeros(2))
    planner = make_planner(model, horizon=5, n_samples=7)
    planner.plan(np.zeros((3, 1)), n_iters=2)
    assert [call.shape for call in model.calls] == [(21, 5, 2), (21, 5, 2)]


def test_warm_start_shift():
    mean = np.arange(6, dtype=float).reshape(1, 3, 2)
    shifted = MPPIPlanner.shift(mean)
    np.testing.assert_array_equal(shifted[0], [[2, 3], [4, 5], [0, 0]])


def test_seeded_planner_is_reproducible():
    results = []
    for _ in range(2):
        planner = make_planner(QuadraticModel(np.ones(1)), horizon=3, n_samples=10, seed=42)
        results.append(planner.plan(np.zeros((2, 1)), n_iters=3))
    np.testing.assert_array_equal(results[0].mean, results[1].mean)
    np.testing.assert_array_equal(results[0].free_energy, results[1].free_energy)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(temperature=0.0), "temperature"),
        (dict(temperature=-1.0), "temperature"),
        (dict(horizon=0), "horizon"),
        (dict(n_samples=0), "n_samples"),
        (dict(noise_cov=0.0), "noise_cov"),
        (dict(noise_cov=-1.0), "noise_cov"),
        (dict(step_size=0.0), "step_size"),
        (dict(gamma=0.0), "gamma"),
    ],
)
def test_bad_settings_raise_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        make_planner(QuadraticModel(np.zeros(1)), **kwargs)


def test_infinite_action_bounds_are_rejected():
    model = QuadraticModel(np.zeros(1))
    model.action_space = spaces.Box(-np.inf, np.inf, shape=(1,))
    with pytest.raises(ValueError, match="finite"):
        make_planner(model)


def test_smoothed_noise_keeps_sigma_and_correlates_along_the_horizon():
    model = QuadraticModel(np.zeros(1))
    white = make_planner(model, horizon=6, noise_cov=4.0, seed=3).sample_noise((1, 20000, 6, 1))[0, :, :, 0]
    smooth = make_planner(model, horizon=6, noise_cov=4.0, noise_smoothing=0.9, seed=3).sample_noise((1, 20000, 6, 1))
    smooth = smooth[0, :, :, 0]  # (N, H)
    np.testing.assert_allclose(smooth.std(axis=0), 2.0, rtol=0.03)  # every step keeps Sigma = 4
    lag_one = [np.corrcoef(smooth[:, t], smooth[:, t + 1])[0, 1] for t in range(5)]
    np.testing.assert_allclose(lag_one, 0.9, atol=0.02)
    assert abs(np.corrcoef(white[:, 0], white[:, 1])[0, 1]) < 0.03
    with pytest.raises(ValueError, match="noise_smoothing"):
        make_planner(model, noise_smoothing=1.0)


def test_the_authors_noise_filter_correlates_the_noise_in_time_without_preserving_its_variance():
    planner = make_planner(QuadraticModel([0.0]), horizon=6, noise_cov=4.0, noise_filter=(0.25, 0.8, 0.0))
    noise = planner.sample_noise((1, 20000, 6, 1))[0, :, :, 0]  # (N, H)
    std = noise.std(axis=0)
    np.testing.assert_allclose(std[:2], 2.0, rtol=0.03)  # t = 0, 1 untouched (mjmpc filters from index 2)
    assert std[-1] < 0.8 * std[0]  # 0.25 w_t + 0.8 eps_{t-1}: the variance shrinks towards 0.0625 / 0.36 of Sigma
    correlation = np.corrcoef(noise[:, 4], noise[:, 5])[0, 1]
    assert correlation > 0.8  # white noise: 0
    with pytest.raises(ValueError, match="give one of them"):
        make_planner(QuadraticModel([0.0]), noise_filter=(0.25, 0.8, 0.0), noise_smoothing=0.5)
    with pytest.raises(ValueError, match="three finite coefficients"):
        make_planner(QuadraticModel([0.0]), noise_filter=(0.25, 0.8))


def test_unclipped_samples_still_roll_out_within_the_bounds_and_move_the_mean_by_the_unclipped_noise():
    # The cost is lowest beyond the upper bound: clipped noise can never push the mean past it in one step, the
    # unclipped noise of samples that hit the bound moves it further towards the bound.
    moves = {}
    for clip in (True, False):
        model = QuadraticModel([5.0], bound=1.0)
        planner = make_planner(model, horizon=2, noise_cov=4.0, step_size=1.0, temperature=0.5, clip_samples=clip)
        moves[clip] = planner.plan(np.zeros((1, 1))).mean[0, 0, 0]
        assert np.abs(np.concatenate(model.calls)).max() <= 1.0  # the actuator's limit holds either way
    assert moves[False] > moves[True]


def test_a_discounted_control_cost_weighs_later_steps_less():
    model = QuadraticModel([0.0])
    mean = np.array([[[1.0], [1.0], [1.0]]])  # (E, H, A)
    costs = {}
    for discount in (False, True):
        planner = make_planner(model, horizon=3, gamma=0.5, n_samples=4, discount_control_cost=discount)
        planner.seed(0)
        samples, last_costs, eps = planner.draw_samples(np.zeros((4, 1)), mean)
        costs[discount] = planner.sample_costs(samples, None, last_costs)
    per_step = 0.5 * (1.0 + 2 * eps[0, :, :, 0])  # lambda = 1, Sigma = 1: 1/2 u (u + 2 eps) per step, (N, H)
    np.testing.assert_allclose(costs[True] - costs[False], (per_step * ([1, 0.5, 0.25] - np.ones(3))).sum(axis=1)[None])


def test_a_fresh_free_energy_samples_again_after_the_update_only_for_values():
    model = QuadraticModel([1.0])
    planner = make_planner(model, horizon=2, n_samples=50, fresh_free_energy=True)
    planner.plan(np.zeros((3, 1)), n_iters=2)
    assert len(model.calls) == 2  # acting: no extra batch
    planner.free_energy(np.zeros((3, 1)), n_iters=2)
    assert len(model.calls) == 5  # a value: one more batch of samples, around the updated mean
    np.testing.assert_allclose(
        planner.free_energy(np.zeros((1, 1)), n_iters=3),
        make_planner(QuadraticModel([1.0]), horizon=2, n_samples=50).free_energy(np.zeros((1, 1)), n_iters=3),
        rtol=0.2,
    )  # the same quantity, estimated from other samples
