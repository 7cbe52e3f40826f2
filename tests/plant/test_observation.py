"""Observation features, controller inputs and crash criteria (pure functions of the state)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant.observation import CrashLimits, controller_inputs, crash_reason, features, measured, wrap_pi
from plant.signals import CONTROLLER_INPUT_NAMES, N_CONTROLLER_INPUTS, N_OBS, OBSERVATION, OBSERVATION_NAMES
from plant.sim import STATE_NAMES, S

LEVEL = dict(h_ft=14000.0, vt_fps=310.0, alpha_rad=0.02, beta_rad=0.0, phi_rad=0.0, theta_rad=0.02,
             psi_rad=0.5, p_rad_s=0.0, q_rad_s=0.0, r_rad_s=0.0, u_fps=309.9, v_fps=0.0, w_fps=6.2,
             nx_g=0.0, ny_g=0.0, nz_g=1.0, hdot_fps=0.0)


def state(**kw) -> np.ndarray:
    d = LEVEL | kw
    return np.array([d[n] for n in STATE_NAMES])


def test_wrap_pi_range():
    x = np.linspace(-20.0, 20.0, 4001)
    w = wrap_pi(x)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(x), atol=1e-12)
    assert float(wrap_pi(math.pi)) == pytest.approx(-math.pi)


def test_measured_signals_are_the_named_states_with_heading_wrapped():
    s = state(psi_rad=2 * math.pi + 0.3)
    m = measured(s)
    names = CONTROLLER_INPUT_NAMES[3:]
    assert len(m) == len(names) == N_CONTROLLER_INPUTS - 3
    for i, n in enumerate(names):
        expected = 0.3 if n == "psi_rad" else s[S[n]]
        assert m[i] == pytest.approx(expected, abs=1e-12), n


def test_features_by_hand():
    s = state(psi_rad=math.radians(170.0))
    ci = controller_inputs((14500.0, math.radians(-170.0), 300.0), measured(s))
    f = features(ci)
    assert f.shape == (N_OBS,)
    assert f[0] == pytest.approx(500.0)  # h_ref - h
    assert math.degrees(f[1]) == pytest.approx(20.0)  # -170 - 170 wrapped: +20 deg, not -340
    assert f[2] == pytest.approx(-10.0)
    idx = {n: i for i, n in enumerate(OBSERVATION_NAMES)}
    for n in OBSERVATION_NAMES[3:]:
        assert f[idx[n]] == s[S[n]], n


def test_features_accept_a_batch():
    ci = np.stack([controller_inputs((1.0 * k, 0.0, 300.0), measured(state())) for k in range(5)])
    f = features(ci.reshape(5, 1, -1))
    assert f.shape == (5, 1, N_OBS)
    np.testing.assert_allclose(f[:, 0, 0], np.arange(5) - 14000.0)


def test_level_flight_is_not_a_crash():
    assert crash_reason(state()) is None


@pytest.mark.parametrize(
    ("kw", "reason"),
    [
        ({"q_rad_s": math.nan}, "non_finite_state: q_rad_s"),
        ({"h_ft": 2e6}, "diverging_state: h_ft"),
        ({"r_rad_s": math.radians(250.0)}, "extreme_rate: |r_rad_s|"),
        ({"nz_g": 6.5}, "extreme_load_factor"),
        ({"nz_g": -3.5}, "extreme_load_factor"),
        ({"h_ft": 2900.0}, "altitude_floor"),
        ({"alpha_rad": math.radians(35.0)}, "stall"),
        ({"vt_fps": 100.0}, "airspeed_floor"),
    ],
)
def test_each_crash_criterion(kw, reason):
    assert crash_reason(state(**kw)).startswith(reason)


def test_load_factor_limits_match_jsbsim_sign():
    # JSBSim's accelerations/Nz is +1 in level flight (measured in test_env), so +6/-3 g is the window
    lim = CrashLimits()
    assert lim.nz_min_g < 0.0 < 1.0 < lim.nz_max_g
    assert crash_reason(state(nz_g=4.4)) is None and crash_reason(state(nz_g=-1.76)) is None


def test_nz_description_states_the_jsbsim_sign():
    desc = next(s.description for s in OBSERVATION if s.name == "nz_g")
    assert "-1" not in desc
