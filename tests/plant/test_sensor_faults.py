"""Sensor faults corrupt only what the controller reads, from the fault's onset, as each kind says."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant.env import EnvConfig, FtUavEnv
from plant.errors import InvalidValueError
from plant.faults import define_scenario
from plant.observation import MEASURED_NAMES
from plant.schedule import Event
from plant.sensor_faults import SensorFault

FAULT_T = 2.0
IDX = {n: 3 + i for i, n in enumerate(MEASURED_NAMES)}  # column in the 19 controller inputs


def _fly(scenario: str, steps: int = 60, seed: int = 5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(controller inputs, true states, times) of a flight on trim controls, fault at FAULT_T."""
    env = FtUavEnv(EnvConfig(scenario=scenario, fault_time_s=FAULT_T, episode_steps=steps))
    try:
        _, info = env.reset(seed=seed, options={"h_ft": 10000.0, "vt_fps": 300.0, "psi_rad": 0.5})
        u = env.trim_point.controls.as_array()
        ins, states, times = [info["controller_inputs"]], [info["state"]], [info["time_s"]]
        for _ in range(steps):
            _, _, term, trunc, info = env.step(u)
            ins.append(info["controller_inputs"])
            states.append(info["state"])
            times.append(info["time_s"])
            if term or trunc:
                break
        return np.array(ins), np.array(states), np.array(times)
    finally:
        env.close()


@pytest.fixture(scope="module")
def nominal():
    return _fly("nominal")


@pytest.mark.parametrize("kind, signal, value", [
    ("bias", "psi_rad", 0.1), ("drift", "h_ft", 5.0), ("scale", "q_rad_s", 3.0), ("stuck", "p_rad_s", 0.0),
    ("noise", "nz_g", 0.2), ("dropout", "vt_fps", 0.0),
])
def test_each_kind_corrupts_only_its_signal_after_the_onset(nominal, kind, signal, value):
    name = f"sf_{kind}_{signal}"
    define_scenario(name, name, {}, sensors=(SensorFault(signal, kind, value),))
    ins, states, t = _fly(name)
    ins0, states0, _ = nominal
    np.testing.assert_array_equal(states, states0)  # the aircraft flies exactly the same: only readings change
    i = IDX[signal]
    before, after = t < FAULT_T - 1e-9, t >= FAULT_T - 1e-9
    np.testing.assert_array_equal(ins[before], ins0[before])
    others = [j for j in range(19) if j != i]
    np.testing.assert_array_equal(ins[after][:, others], ins0[after][:, others])
    got, true = ins[after, i], ins0[after, i]
    if kind == "bias":
        np.testing.assert_allclose((got - true + math.pi) % (2 * math.pi) - math.pi, value, atol=1e-12)
    elif kind == "drift":
        np.testing.assert_allclose(got - true, value * (t[after] - FAULT_T), atol=1e-9)
    elif kind == "scale":
        np.testing.assert_allclose(got, value * true, rtol=1e-12)
    elif kind == "stuck":
        assert np.all(got == got[0]) and got[0] == true[0] and np.ptp(true) > 0
    elif kind == "noise":
        assert 0.1 < np.std(got - true) < 0.3
    else:
        assert np.all(np.isnan(got))


def test_severity_scales_a_sensor_fault(nominal):
    define_scenario("sf_half_bias", "half", {}, severity=0.5, sensors=(SensorFault("alpha_rad", "bias", 0.02),))
    ins, _, t = _fly("sf_half_bias")
    after = t >= FAULT_T - 1e-9
    np.testing.assert_allclose(ins[after, IDX["alpha_rad"]] - nominal[0][after, IDX["alpha_rad"]], 0.01, atol=1e-12)
    assert SensorFault("q_rad_s", "scale", 3.0).at_severity(0.5).value == 2.0
    assert SensorFault("q_rad_s", "stuck").at_severity(0.1).kind == "stuck"


@pytest.mark.parametrize("kw, needle", [
    ({"signal": "h_ref_ft", "kind": "bias"}, "not a measured signal"),
    ({"signal": "airspeed", "kind": "bias"}, "not a measured signal"),
    ({"signal": "h_ft", "kind": "freeze"}, "is not one of bias, drift"),
    ({"signal": "h_ft", "kind": "bias", "value": float("nan")}, "is not finite"),
    ({"signal": "h_ft", "kind": "noise", "value": -1.0}, "is < 0"),
])
def test_bad_sensor_faults_are_refused(kw, needle):
    with pytest.raises(InvalidValueError, match=needle):
        SensorFault(**kw)


def test_a_fault_must_change_something():
    with pytest.raises(InvalidValueError, match="neither parameters nor sensors"):
        define_scenario("sf_empty", "nothing", {})


def test_a_severity_ramp_of_a_drift_keeps_its_onset():
    """Ramped (plant/schedule.py ramp_s): the drift still counts from the fault's onset, at the severity
    in force; a re-onset (switch) would restart it."""
    define_scenario("alpha_drift_ramp", "alpha drifts", {}, sensors=(SensorFault("alpha_rad", "drift", 0.01),))
    env = FtUavEnv(EnvConfig(scenario="nominal", episode_steps=40, randomize=False,
                             events=(Event(1.0, "fault_on", scenario="alpha_drift_ramp", severity=1.0, ramp_s=2.0),)))
    try:
        env.reset(seed=1, options={"h_ft": 10000.0, "vt_fps": 300.0, "psi_rad": 0.0})
        u = env.trim_point.controls.as_array()
        for _ in range(30):
            info = env.step(u)[4]
        faults = env._sensor_faults
        assert faults._onset == pytest.approx(1.1, abs=1e-9)  # the first step at severity > 0 (0 at the onset)
        assert faults.faults[0].value == pytest.approx(0.01)  # the ramp has reached full severity
        assert info["fault"] == "alpha_drift_ramp"
    finally:
        env.close()
    with pytest.raises(InvalidValueError, match="same sensor faults"):
        faults.rescale((SensorFault("vt_fps", "bias", 1.0),))
