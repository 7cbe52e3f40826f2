"""The Gymnasium environment: API conformance, determinism, termination and the fault schedule."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import plant
from plant import parameters
from plant import properties as P
from plant.disturbances import GustConfig, SensorNoiseConfig
from plant.env import EnvConfig, FtUavEnv
from plant.errors import EnvelopeError, InvalidValueError, UnknownScenarioError
from plant.faults import get_scenario
from plant.observation import features
from plant.reward import reward_terms
from plant.schedule import Event
from plant.signals import N_OBS
from plant.sim import S

CALM = dict(gusts=GustConfig(enabled=False), sensor_noise=SensorNoiseConfig(enabled=False))
START = {"h_ft": 14000.0, "vt_fps": 300.0, "psi_rad": 0.0}
CRASH_PREFIXES = ("non_finite_state", "diverging_state", "extreme_rate", "extreme_load_factor", "altitude_floor",
                  "stall", "airspeed_floor")


@pytest.fixture
def make_env():
    envs = []

    def make(**kw) -> FtUavEnv:
        env = FtUavEnv(EnvConfig(**kw))
        envs.append(env)
        return env

    yield make
    for env in envs:
        env.close()


def _trim_action(env) -> np.ndarray:
    return env.trim_point.controls.as_array()


def test_check_env_passes(make_env):
    # the fixed airframe keeps check_env's many resets at one trim each; DR determinism is tested below
    env = make_env(episode_steps=50, randomize=False)
    with warnings.catch_warnings():
        # an unbounded Box is what the observation is; check_env only warns about it
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value.*")
        warnings.filterwarnings("ignore", message=".*render.*")
        check_env(env, skip_render_check=True)


def test_gym_make_builds_the_env_with_overrides():
    env = gym.make(plant.ENV_ID, episode_steps=20, randomize=False)
    try:
        assert isinstance(env.unwrapped, FtUavEnv)
        assert env.unwrapped.config.episode_steps == 20 and not env.unwrapped.config.randomize
        obs, info = env.reset(seed=0)
        assert obs.shape == (N_OBS,) and env.observation_space.contains(obs)
        obs, r, terminated, truncated, info = env.step(env.action_space.sample())
        assert obs.shape == (N_OBS,) and np.isfinite(r)
    finally:
        env.close()


def _rollout(env, seed: int, steps: int = 30):
    obs, info = env.reset(seed=seed)
    a0 = _trim_action(env)
    out = [(obs.copy(), 0.0, info["state"].copy())]
    for k in range(steps):
        a = a0 + np.array([0.05 * math.sin(0.3 * k), 0.02 * math.cos(0.2 * k), 0.0, 0.0])
        obs, r, terminated, truncated, info = env.step(a)
        out.append((obs.copy(), r, info["state"].copy()))
        if terminated or truncated:
            break
    return out


def test_same_seed_same_actions_same_trajectory(make_env):
    a = _rollout(make_env(episode_steps=100, resample_period_s=1.0), seed=5)
    b = _rollout(make_env(episode_steps=100, resample_period_s=1.0), seed=5)
    assert len(a) == len(b)
    for (oa, ra, sa), (ob, rb, sb) in zip(a, b, strict=True):
        np.testing.assert_array_equal(oa, ob)
        np.testing.assert_array_equal(sa, sb)
        assert ra == rb


def test_reset_with_the_same_seed_reproduces_a_used_env(make_env):
    env = make_env(episode_steps=100)
    a = _rollout(env, seed=8, steps=10)
    b = _rollout(env, seed=8, steps=10)
    for (oa, ra, _), (ob, rb, _) in zip(a, b, strict=True):
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb


def test_different_seeds_differ(make_env):
    env = make_env(episode_steps=100)
    o1, i1 = env.reset(seed=1)
    p1 = i1["privileged"].copy()
    o2, i2 = env.reset(seed=2)
    assert not np.array_equal(o1, o2)
    assert not np.array_equal(p1, i2["privileged"])  # another randomized airframe


def test_reset_trims_the_randomized_airframe(make_env):
    env = make_env(episode_steps=100)
    obs, info = env.reset(seed=4, options=START)
    assert info["privileged"] is not None and not np.allclose(info["privileged"], parameters.as_vector({}))
    s = info["state"]
    assert s[S["h_ft"]] == pytest.approx(14000.0, abs=1e-6)
    assert s[S["nz_g"]] == pytest.approx(1.0, abs=0.05)  # JSBSim's Nz is +1 g in level flight
    assert env.trim_point.params == pytest.approx(
        parameters.validate(dict(zip(parameters.PARAMETER_NAMES, info["privileged"], strict=True))))


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_action_terminates_without_writing_it(make_env, bad):
    env = make_env(episode_steps=100, randomize=False)
    env.reset(seed=0)
    env.step(_trim_action(env))
    before = env.sim.get(P.surface_cmd_norm("elevator"))
    obs, r, terminated, truncated, info = env.step(np.array([0.0, bad, 0.0, 0.5]))
    assert terminated and not truncated
    assert info["crash_reason"] == "non_finite_action" and info["crashed"]
    assert r == -1.0 and np.all(np.isfinite(obs))
    assert env.sim.get(P.surface_cmd_norm("elevator")) == before


def test_truncated_at_episode_steps(make_env):
    env = make_env(episode_steps=5, randomize=False, **CALM)
    env.reset(seed=0, options=START)
    flags = [env.step(_trim_action(env))[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]
    assert env.step_count == 5


@pytest.mark.parametrize(
    "action", [[0.0, 1.0, 0.0, 1.0], [0.0, -1.0, 0.0, 0.0], [1.0, 0.0, -1.0, 1.0]],
    ids=["full_down_elevator", "full_up_elevator_idle", "full_aileron_and_rudder"],
)
def test_extreme_actions_never_raise(make_env, action):
    env = make_env(episode_steps=300, randomize=False)
    env.reset(seed=1, options=START)
    for _ in range(300):
        obs, r, terminated, truncated, info = env.step(np.array(action))
        assert np.all(np.isfinite(obs)) and -1.0 <= r <= 0.0
        if terminated:
            assert info["crash_reason"].startswith(CRASH_PREFIXES) and info["crashed"]
            assert r == -1.0
            break
        assert info["crash_reason"] is None
        if truncated:
            break


def test_full_down_elevator_crashes_with_a_reason(make_env):
    env = make_env(episode_steps=300, randomize=False)
    env.reset(seed=3, options=START)
    steps, terminated = 0, False
    while not terminated and steps < 100:
        obs, r, terminated, truncated, info = env.step(np.array([0.0, 1.0, 0.0, 0.5]))
        steps += 1
    assert terminated and steps < 50
    assert info["crash_reason"].startswith(CRASH_PREFIXES)


def test_fault_switches_on_at_fault_time(make_env):
    env = make_env(episode_steps=100, randomize=False, scenario="jammed_rudder", fault_time_s=1.0, **CALM)
    obs, info = env.reset(seed=0, options=START)
    assert info["fault"] == "nominal"
    jam = parameters.PARAMETER_NAMES.index("rudder.jam")
    a = _trim_action(env)
    for step in range(1, 13):
        obs, r, terminated, truncated, info = env.step(a)
        assert info["fault"] == ("jammed_rudder" if step >= 10 else "nominal"), step
        assert info["privileged"][jam] == (1.0 if step >= 10 else 0.0)
    assert env.sim.get(P.surface_pos_norm("rudder")) == pytest.approx(0.6, abs=1e-12)
    assert env.params["rudder.jam_norm"] == get_scenario("jammed_rudder").parameters["rudder.jam_norm"]


def test_fault_time_and_scenario_from_reset_options(make_env):
    env = make_env(episode_steps=100, randomize=False, **CALM)
    env.reset(seed=0, options=START | {"scenario": "landing_gear", "fault_time_s": 0.5})
    faults = [env.step(_trim_action(env))[4]["fault"] for _ in range(6)]
    assert faults == ["nominal"] * 4 + ["landing_gear"] * 2
    assert env.params["gear"] == 1.0


def test_randomized_airframe_is_redrawn_at_the_period(make_env):
    env = make_env(episode_steps=100, resample_period_s=0.5, **CALM)
    obs, info = env.reset(seed=6, options=START)
    first = info["privileged"].copy()
    seen = [env.step(_trim_action(env))[4]["privileged"].copy() for _ in range(6)]
    for k in range(4):
        np.testing.assert_array_equal(seen[k], first)
    assert not np.array_equal(seen[4], first)  # step 5, t = 0.5 s
    np.testing.assert_array_equal(seen[5], seen[4])


def test_setpoint_events_reach_the_observation(make_env):
    ev = (Event(0.3, "setpoint", h_ft=500.0, relative=True),)
    env = make_env(episode_steps=100, randomize=False, events=ev, **CALM)
    env.reset(seed=0, options=START)
    e_h = [env.step(_trim_action(env))[0][0] for _ in range(4)]
    assert abs(e_h[1]) < 5.0 and e_h[2] == pytest.approx(500.0, abs=5.0)


def test_reward_and_observation_are_computed_from_the_step(make_env):
    env = make_env(episode_steps=100, randomize=False, **CALM)
    env.reset(seed=0, options=START)
    prev = _trim_action(env)
    a = prev + np.array([0.05, -0.02, 0.01, 0.1])
    obs, r, terminated, truncated, info = env.step(a)
    s, sp = info["state"], info["setpoints"]
    expected = reward_terms(sp.h_ft - s[S["h_ft"]], float(np.angle(np.exp(1j * (sp.psi_rad - s[S["psi_rad"]])))),
                            sp.vt_fps - s[S["vt_fps"]], s[S["p_rad_s"]], s[S["q_rad_s"]], s[S["r_rad_s"]],
                            s[S["phi_rad"]], a - prev)
    assert r == pytest.approx(expected.total, abs=1e-12)
    assert info["reward_terms"].total == r
    np.testing.assert_array_equal(obs, features(info["controller_inputs"]))
    assert obs[0] == pytest.approx(sp.h_ft - s[S["h_ft"]], abs=1e-9)  # no noise in CALM
    np.testing.assert_array_equal(info["action_prev"], a)


def test_noisy_observation_differs_from_the_truth(make_env):
    env = make_env(episode_steps=100, randomize=False)
    obs, info = env.reset(seed=0, options=START)
    truth = features(np.concatenate([[14000.0, 0.0, 300.0], info["state"][[S[n] for n in (
        "h_ft", "psi_rad", "vt_fps", "alpha_rad", "beta_rad", "phi_rad", "theta_rad", "p_rad_s", "q_rad_s",
        "r_rad_s", "u_fps", "v_fps", "w_fps", "nx_g", "ny_g", "nz_g")]]]))
    assert not np.array_equal(obs, truth)
    np.testing.assert_allclose(obs[3:], truth[3:], rtol=0.15, atol=1e-6)  # 2 % noise, < 7 sigma


def test_bad_reset_options_and_configs_are_refused(make_env):
    env = make_env(episode_steps=10, randomize=False)
    with pytest.raises(InvalidValueError, match="bogus"):
        env.reset(seed=0, options={"bogus": 1})
    with pytest.raises(EnvelopeError, match="altitude"):
        env.reset(seed=0, options={"h_ft": 30000.0})
    with pytest.raises(UnknownScenarioError):
        env.reset(seed=0, options={"scenario": "nope"})
    with pytest.raises(UnknownScenarioError):
        EnvConfig(scenario="nope")
    with pytest.raises(InvalidValueError):
        EnvConfig(episode_steps=0)
    with pytest.raises(InvalidValueError, match="4"):
        env.reset(seed=0, options=START)
        env.step(np.zeros(3))


def test_random_setpoint_events_stay_in_the_envelope():
    from plant.env import SetpointChangeConfig, random_setpoint_events
    from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
    from plant.schedule import Setpoints

    cfg = SetpointChangeConfig()
    rng = np.random.default_rng(0)
    for _ in range(50):
        start = Setpoints(23500.0, 3.0, 355.0)  # near the top corner: changes must be clipped
        events = random_setpoint_events(rng, cfg, start, 100.0)
        times = [e.time_s for e in events]
        assert times == sorted(times) and all(t < 100.0 for t in times)
        assert all(14.9 <= b - a <= 35.1 for a, b in zip([0.0] + times, times, strict=False))
        prev = start
        for e in events:
            assert e.kind == "setpoint" and not e.relative
            assert H_MIN_FT <= e.h_ft <= H_MAX_FT and VT_MIN_FPS <= e.vt_fps <= VT_MAX_FPS
            assert -math.pi <= e.psi_rad < math.pi
            assert abs(e.h_ft - prev.h_ft) <= cfg.dh_ft + 1e-9 and abs(e.vt_fps - prev.vt_fps) <= cfg.dvt_fps + 1e-9
            prev = Setpoints(e.h_ft, e.psi_rad, e.vt_fps)
