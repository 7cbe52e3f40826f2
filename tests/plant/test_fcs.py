"""The baseline cascaded-PID FCS flying the env: set-point tracking, engagement at trim, NaN inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant.disturbances import GustConfig, SensorNoiseConfig
from plant.env import EnvConfig, FtUavEnv
from plant.fcs import CONTROL_DT_S, make_fcs, nominal_gains
from plant.schedule import Event
from plant.signals import CONTROLLER_INPUT_NAMES
from plant.sim import S

START = {"h_ft": 14000.0, "vt_fps": 300.0, "psi_rad": 0.0}
STEPS = (
    Event(20.0, "setpoint", h_ft=1000.0, psi_rad=math.radians(90.0), vt_fps=30.0, relative=True),
    Event(60.0, "setpoint", h_ft=-1000.0, psi_rad=math.radians(-90.0), vt_fps=-30.0, relative=True),
)
CALM = dict(gusts=GustConfig(enabled=False), sensor_noise=SensorNoiseConfig(enabled=False))


def fly(config: EnvConfig, seed: int = 0, options=START):
    """One FCS episode; returns the tracking errors (h ft, psi deg, vt ft/s) and states per step, and
    the last info."""
    with FtUavEnv(config) as env:
        obs, info = env.reset(seed=seed, options=options)
        tp = env.trim_point
        fcs = make_fcs(tp.controls.as_array(), tp.state.theta_rad)
        errors, states = [], []
        while True:
            action = fcs.update(CONTROL_DT_S, info["controller_inputs"])
            obs, r, terminated, truncated, info = env.step(action)
            s, sp = info["state"], info["setpoints"]
            errors.append((sp.h_ft - s[S["h_ft"]],
                           math.degrees(float(np.angle(np.exp(1j * (sp.psi_rad - s[S["psi_rad"]]))))),
                           sp.vt_fps - s[S["vt_fps"]]))
            states.append(s)
            if terminated or truncated:
                return np.array(errors), np.array(states), info


def test_fcs_tracks_setpoint_steps_in_a_nominal_episode():
    cfg = EnvConfig(randomize=False, scenario="nominal", events=STEPS, episode_steps=1000)
    errors, _, info = fly(cfg)
    assert info["crash_reason"] is None and len(errors) == 1000
    last = np.abs(errors[-100:]).mean(axis=0)  # the last 10 s, 40 s after the return step
    assert last[0] < 150.0 and last[1] < 10.0 and last[2] < 10.0, last
    # before the first step the FCS holds the trim: it is engaged without a transient
    first = np.abs(errors[:199]).max(axis=0)  # errors[k] is after step k + 1; the step fires at step 200
    assert first[0] < 150.0 and first[1] < 10.0 and first[2] < 10.0, first
    # the steps do happen (the episode is not trivially flat)
    assert np.abs(errors[200:210, 0]).max() > 900.0


def test_fcs_first_command_is_the_trim():
    with FtUavEnv(EnvConfig(randomize=False, episode_steps=10, **CALM)) as env:
        obs, info = env.reset(seed=0, options=START)
        tp = env.trim_point
        fcs = make_fcs(tp.controls.as_array(), tp.state.theta_rad)
        np.testing.assert_allclose(fcs.update(CONTROL_DT_S, info["controller_inputs"]), tp.controls.as_array(),
                                   atol=2e-3)


def test_fcs_holds_command_on_non_finite_input():
    with FtUavEnv(EnvConfig(randomize=False, episode_steps=50)) as env:
        obs, info = env.reset(seed=2, options=START)
        tp = env.trim_point
        fcs = make_fcs(tp.controls.as_array(), tp.state.theta_rad)
        twin = make_fcs(tp.controls.as_array(), tp.state.theta_rad)
        inputs = []
        for _ in range(20):
            inputs.append(info["controller_inputs"].copy())
            a = fcs.update(CONTROL_DT_S, inputs[-1])
            twin.update(CONTROL_DT_S, inputs[-1])
            obs, r, terminated, truncated, info = env.step(a)
    held = a.copy()
    for name in ("h_ft", "q_rad_s", "h_ref_ft"):
        for bad in (math.nan, math.inf):
            x = info["controller_inputs"].copy()
            x[CONTROLLER_INPUT_NAMES.index(name)] = bad
            out = fcs.update(CONTROL_DT_S, x)
            assert np.all(np.isfinite(out))
            np.testing.assert_array_equal(out, held)
    # the bad samples left no trace in the filters and integrators
    x = info["controller_inputs"]
    np.testing.assert_array_equal(fcs.update(CONTROL_DT_S, x), twin.update(CONTROL_DT_S, x))


def test_fcs_outputs_stay_in_the_action_range():
    fcs = make_fcs(np.array([0.0, 0.0, 0.0, 0.5]), 0.0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        x = rng.normal(0.0, 1.0, len(CONTROLLER_INPUT_NAMES)) * 1000.0
        out = fcs.update(CONTROL_DT_S, x)
        assert np.all(out >= [-1, -1, -1, 0]) and np.all(out <= [1, 1, 1, 1])


def test_fcs_gain_signs_match_the_airframe():
    g = nominal_gains()
    assert g.k_p_phi > 0.0  # positive aileron rolls right
    assert g.k_p_theta < 0.0 and g.k_d_theta < 0.0  # positive elevator (trailing edge down) pitches down
    assert g.k_p_h > 0.0 and g.k_p_psi > 0.0 and g.k_p_v > 0.0 and g.k_i_v > 0.0


def test_fcs_heading_step_settles_without_bank_limit_cycle():
    ev = (Event(10.0, "setpoint", psi_rad=math.radians(90.0), relative=True),)
    errors, states, info = fly(EnvConfig(randomize=False, events=ev, episode_steps=1200, **CALM))
    assert info["crash_reason"] is None
    late = slice(800, 1200)  # 70-110 s after the step
    assert np.abs(np.degrees(states[late, S["phi_rad"]])).max() < 5.0
    assert np.abs(errors[late, 1]).max() < 2.0


def test_trim_schedule_is_close_to_the_trim_inside_the_envelope():
    """The FCS inside an FMU engages on the schedule (it does not know the trim): within 3e-4 of casadi's."""
    from plant.fcs import nominal_trim_schedule
    from plant.trim import trim

    schedule = nominal_trim_schedule()
    rng = np.random.default_rng(7)
    for h, vt in [(4500.0, 265.0), (23500.0, 355.0), *zip(rng.uniform(5000, 23000, 3), rng.uniform(270, 350, 3),
                                                          strict=True)]:
        tp = trim(float(h), float(vt))
        controls, theta = schedule.at(h, vt)
        np.testing.assert_allclose(controls, tp.controls.as_array(), atol=3e-4)
        assert abs(theta - tp.state.theta_rad) < 3e-4
    # outside the envelope it reads the edge, never an extrapolated cubic
    np.testing.assert_array_equal(schedule.at(1000.0, 500.0)[0], schedule.at(4000.0, 360.0)[0])


def test_scaled_gains_scale_each_loop_alone():
    from dataclasses import asdict

    from plant.errors import InvalidValueError
    from plant.fcs import GAIN_LOOPS, scaled_gains

    g = nominal_gains()
    assert scaled_gains(g, np.ones(len(GAIN_LOOPS))) == g
    for i, (loop, keys) in enumerate(GAIN_LOOPS.items()):
        scales = np.ones(len(GAIN_LOOPS))
        scales[i] = 2.0
        changed = {k for k, v in asdict(scaled_gains(g, scales)).items() if v != asdict(g)[k]}
        assert changed == {k for k in keys if getattr(g, k) != 0.0}, loop
        assert all(getattr(scaled_gains(g, scales), k) == 2.0 * getattr(g, k) for k in keys)
    with pytest.raises(InvalidValueError, match="one per loop"):
        scaled_gains(g, [1.0, 2.0])


def test_fcs_engaged_on_the_schedule_starts_at_the_trim():
    from plant.fcs import engage_on_schedule

    with FtUavEnv(EnvConfig(randomize=False, episode_steps=10, **CALM)) as env:
        obs, info = env.reset(seed=0, options={"h_ft": 9000.0, "vt_fps": 280.0, "psi_rad": 1.0})
        fcs = engage_on_schedule(info["controller_inputs"])
        np.testing.assert_allclose(fcs.update(CONTROL_DT_S, info["controller_inputs"]),
                                   env.trim_point.controls.as_array(), atol=3e-3)
