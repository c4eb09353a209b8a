"""Uncertain parameters of any MuJoCo model, named as Table 1 names the paper's, and the stock Gymnasium env that takes
them: biased dynamics, domain randomization and per-rollout draws for ``MPQ/GymMujoco-v0``."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from task_checks import TINY

import mpq_envs  # noqa: F401
from mpq_envs.gym_mujoco import EnvStepModel, GymMujocoModel, make_mujoco_env
from mpq_envs.parameter_writing import EnvDynamics, ParameterWriter
from mpq_envs.uncertain import uncertain_parameters
from sb3_mpq import MPQ

GYM_ENV = "InvertedPendulum-v5"
UNCERTAIN = {
    "pole_mass": {"field": "body_mass", "name": "pole", "range": [0.5, 2.0], "scale": True},
    "hinge_damping": {"field": "dof_damping", "name": "hinge", "range": [0.0, 0.5]},
}
# A ball joint (3 dofs) beside a hinge, for the dof_ fields of joints with several degrees of freedom.
BALL_MJCF = """
<mujoco>
  <worldbody>
    <body name="arm"><joint name="shoulder" type="ball" damping="0.2"/><geom size="0.1" mass="1"/>
      <body name="hand" pos="0 0 -0.3"><joint name="wrist" type="hinge" damping="0.7"/><geom size="0.05" mass="0.2"/></body>
    </body>
  </worldbody>
</mujoco>
"""


def stock_model() -> mujoco.MjModel:
    return gym.make(GYM_ENV).unwrapped.model


def test_the_true_values_are_the_mjcfs_and_scaled_values_multiply_them():
    model = stock_model()
    mass, inertia, damping = model.body_mass[2], model.body_inertia[2].copy(), model.dof_damping[1]
    pole_mass, hinge_damping, pole_inertia = uncertain_parameters(
        model, {**UNCERTAIN, "pole_inertia": {"field": "body_inertia", "name": "pole", "range": [0.5, 2], "scale": True}}
    )
    assert pole_mass.true == 1.0 and pole_mass.nominal == (mass,)  # a factor on the MJCF's mass
    assert hinge_damping.true == damping and hinge_damping.nominal is None  # the value itself
    ParameterWriter(model, [pole_mass, hinge_damping, pole_inertia]).write(model, [2.0, 0.3, 0.5], mujoco.MjData(model))
    assert model.body_mass[2] == 2.0 * mass and model.dof_damping[1] == 0.3
    np.testing.assert_allclose(model.body_inertia[2], 0.5 * inertia)  # the axes keep their ratios


def test_a_dof_field_covers_every_degree_of_freedom_of_its_joints():
    model = mujoco.MjModel.from_xml_string(BALL_MJCF)
    (damping,) = uncertain_parameters(
        model, {"damping": {"field": "dof_damping", "name": ["shoulder", "wrist"], "range": [1, 2], "scale": True}}
    )
    ParameterWriter(model, [damping]).write(model, [3.0], mujoco.MjData(model))
    np.testing.assert_allclose(model.dof_damping, [0.6, 0.6, 0.6, 2.1])  # 3 shoulder dofs and the wrist, each x 3


@pytest.mark.parametrize(
    "entry, error, match",
    [
        ({"field": "body_mas", "name": "pole", "range": [1, 2]}, ValueError, r"the body fields .*'body_mass'"),
        ({"field": "mass", "name": "pole", "range": [1, 2]}, ValueError, r"starts with one of \['body_', 'geom_'"),
        ({"field": "dof_damping", "name": "hing", "range": [1, 2]}, ValueError, r"no joint named \['hing'\]; .*'hinge'"),
        ({"field": "body_mass", "name": "pole", "range": [-1, 2]}, ValueError, r"at or above 1e-09 \(its physical floor\)"),
        ({"field": "body_mass", "name": "pole", "range": [2, 1]}, ValueError, "low <= high"),
        ({"field": "body_mass", "name": "pole", "range": "heavy"}, ValueError, r"'range' must be \[low, high\]"),
        ({"field": "body_inertia", "name": "pole", "range": [1, 2]}, ValueError, "'scale': true .* or 'column'"),
        ({"field": "geom_friction", "name": "cpole", "range": [1, 2], "column": 3}, ValueError, "from 0 to 2"),
        ({"field": "body_mass", "name": "pole", "rang": [1, 2]}, ValueError, r"unknown keys \['rang'\], missing"),
        ({"field": "body_mass", "name": "pole", "range": [1, 2], "scale": "yes"}, TypeError, "true or false"),
        ("pole", TypeError, "must be a dict with keys"),
        ({"field": "body_mass", "name": "pole", "range": "12"}, ValueError, r"'range' must be \[low, high\].*got '12'"),
        ({"field": "body_mass", "name": "pole", "range": [1, 2], "floor": float("nan")}, ValueError, "'floor' must be"),
        ({"field": "body_mass", "name": "pole", "range": [1, 2], "floor": "abc"}, ValueError, r"'x': 'floor' must be"),
        ({"field": "body_mass", "name": "world", "range": [1, 2]}, ValueError, "the world body has no mass"),
    ],
)
def test_a_bad_spec_is_refused_with_what_is_valid(entry, error, match):
    with pytest.raises(error, match=match):
        uncertain_parameters(stock_model(), {"x": entry})


def test_two_parameters_on_the_same_entries_are_refused_and_on_other_columns_allowed():
    mass = {"field": "body_mass", "name": "pole", "range": [0.5, 2], "scale": True}
    with pytest.raises(ValueError, match="'a' and 'b' both set body_mass of the same element"):
        uncertain_parameters(stock_model(), {"a": mass, "b": {**mass, "name": ["cart", "pole"]}})
    friction = {"field": "geom_friction", "name": "cpole", "range": [0.5, 1.0]}
    sliding, torsional = uncertain_parameters(stock_model(), {"a": {**friction, "column": 0}, "b": {**friction, "column": 1}})
    assert (sliding.column, torsional.column) == (0, 1)
    with pytest.raises(ValueError, match="both set geom_friction"):
        uncertain_parameters(stock_model(), {"a": {**friction, "column": 0}, "b": {**friction, "scale": True}})


def test_an_explicit_value_below_the_floor_is_refused_with_its_name():
    with pytest.raises(ValueError, match=r"dynamics\['pole_mass'\] must be a finite number >= 1e-09"):
        gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN, dynamics={"pole_mass": 0.0})
    with pytest.raises(ValueError, match=r"Unknown parameters \['cart_mass'\]; the known ones are \['pole_mass'"):
        gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN, dynamics={"cart_mass": 1.0})


@settings(max_examples=25, deadline=None)
@given(low=st.floats(0.0, 10.0), width=st.floats(0.0, 10.0), scale=st.booleans())
def test_biased_draws_lie_in_the_named_range(low, width, scale):
    model = stock_model()
    nominal = model.dof_damping[1]
    spec = {"damping": {"field": "dof_damping", "name": "hinge", "range": [low, low + width], "scale": scale}}
    dynamics = EnvDynamics(model, uncertain_parameters(model, spec), "biased")
    rng = np.random.default_rng(0)
    for _ in range(5):
        dynamics.draw(rng)
        value = model.dof_damping[1] / (nominal if scale else 1.0)
        assert low - 1e-12 <= value <= low + width + 1e-12


def test_the_stock_env_draws_per_episode_or_per_step_and_keeps_its_start_states():
    env = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN, dynamics="biased")
    masses = []
    for seed in (0, 1, 0):
        obs, _ = env.reset(seed=seed)
        masses.append(env.unwrapped.model.body_mass[2])
        stock_obs, _ = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV).reset(seed=seed)
        np.testing.assert_array_equal(obs["state"], stock_obs["state"])  # the draws have their own generator
    assert masses[0] != masses[1] and masses[0] == masses[2]  # a draw per episode, reproduced by its seed
    randomized = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN, dynamics="biased", resample="step")
    randomized.reset(seed=0)
    stepped = [randomized.step(np.zeros(1)) and randomized.unwrapped.model.body_mass[2] for _ in range(3)]
    assert len(set(stepped)) == 3  # domain randomization: a draw every step


def planner_model(model_class, parameters, dynamics, seed=None):
    """The stock env's model through ``mujoco.rollout`` or clone-and-step, on one thread."""
    if model_class is GymMujocoModel:
        return GymMujocoModel(make_mujoco_env(GYM_ENV, None), 1, seed, parameters, dynamics)
    return EnvStepModel(GYM_ENV, None, 1, parameters, dynamics, seed)


@pytest.mark.parametrize("model_class", [GymMujocoModel, EnvStepModel])
def test_the_biased_model_draws_per_rollout_and_explicit_values_reproduce_the_env(model_class):
    env = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN, dynamics="biased")
    obs, _ = env.reset(seed=0)
    model = planner_model(model_class, env.get_wrapper_attr("parameters"), "biased", seed=0)
    starts, actions = np.repeat(obs["state"][None], 6, axis=0), np.full((6, 5, 1), 0.5)
    model.seed(0)
    _, features, _ = model.rollout(starts, actions)
    assert len(np.unique(features[:, 1])) == 6  # the same start and actions, a pole of another mass each
    model.seed(0)
    np.testing.assert_array_equal(model.rollout(starts, actions)[1], features)  # the seed gives the same draws
    values = {"pole_mass": 1.7, "hinge_damping": 0.4}
    real = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN, dynamics=values)
    obs, _ = real.reset(seed=3)
    gentle = np.full((1, 5, 1), 0.1)  # the pole stays up: no termination within the 5 steps
    explicit = planner_model(model_class, real.get_wrapper_attr("parameters"), values)
    costs, features, _ = explicit.rollout(obs["state"][None], gentle)
    rewards = []
    for t in range(5):
        if t == 4:
            np.testing.assert_allclose(features[0], obs["observation"], rtol=0, atol=1e-12)  # s_{H-1}
        obs, reward, terminated, *_ = real.step(gentle[0, t])
        rewards.append(reward)
        assert not terminated
    np.testing.assert_allclose(costs[0], -np.array(rewards))
    heavier = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN, dynamics={"pole_mass": 1.0})
    start = heavier.reset(seed=3)[0]["state"][None]
    assert not np.allclose(heavier.get_wrapper_attr("make_model")().rollout(start, gentle)[1], features)


def test_mpq_trains_on_a_stock_env_with_two_named_uncertain_parameters_and_calibrates_them(tmp_path):
    """The public API alone: the real env keeps its own physics, the planner rolls out the biased one and refits it
    to the real episodes, save/load keeps the spec and the calibrated ranges."""
    env = gym.make("MPQ/GymMujoco-v0", env_id=GYM_ENV, uncertain=UNCERTAIN)
    model = MPQ("MlpPolicy", env, seed=0, calibrate_model=True, calibration_kwargs={"population": 16}, **TINY)
    assert env.get_wrapper_attr("dynamics") == "true" and model.planner.model.dynamics == "biased"
    model.learn(60)  # the pole falls within tens of steps of these tiny plans: several real episodes
    assert model.num_timesteps == 60 and model._n_updates == 60 - TINY["learning_starts"]
    assert len(model.calibration.history) >= 2 and model.calibrated_ranges != model.calibration.prior
    model.save(tmp_path / "mpq")
    loaded = MPQ.load(tmp_path / "mpq")
    assert loaded.planner.model.dynamics == "biased"
    assert [p.name for p in loaded.planner.model.parameters] == ["pole_mass", "hinge_damping"]
    assert loaded.planner.model.parameter_ranges() == model.calibrated_ranges
