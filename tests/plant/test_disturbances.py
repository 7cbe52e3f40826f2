"""Gusts and sensor noise: the paper's N(0, 2 ft/s) and N(0, 0.02 x), seeded."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant.disturbances import TRACKED_HEADING_INDEX, GustConfig, GustModel, apply_sensor_noise
from plant.observation import MEASURED_NAMES


def _gust_run(seed: int, steps: int) -> np.ndarray:
    g = GustModel()
    out = [g.reset(np.random.default_rng(seed))]
    out += [g.step(0.1) for _ in range(steps)]
    return np.array(out)


def test_gust_is_stationary_with_the_papers_std():
    w = _gust_run(seed=11, steps=40000)  # 4,000 s, about 1,000 correlation times
    assert w.std(axis=0) == pytest.approx([2.0, 2.0, 2.0], rel=0.08)
    assert np.abs(w.mean(axis=0)).max() < 0.3
    # the first 100 s already have the stationary spread (started from the stationary law)
    assert w[:1000].std() == pytest.approx(2.0, rel=0.25)


def test_gust_correlation_time_is_two_seconds():
    w = _gust_run(seed=12, steps=40000)[:, 0]
    w = w - w.mean()
    rho = [np.dot(w[:-k], w[k:]) / np.dot(w, w) for k in (1, 20)]
    assert rho[0] == pytest.approx(math.exp(-0.05), abs=0.01)
    assert rho[1] == pytest.approx(math.exp(-1.0), abs=0.08)


def test_gust_is_reproducible_and_can_be_disabled():
    np.testing.assert_array_equal(_gust_run(3, 50), _gust_run(3, 50))
    assert not np.array_equal(_gust_run(3, 50), _gust_run(4, 50))
    g = GustModel(GustConfig(enabled=False))
    assert np.all(g.reset(np.random.default_rng(0)) == 0.0)
    assert np.all(g.step(0.1) == 0.0)


def test_sensor_noise_is_relative_with_std_two_percent():
    x = np.array([1.0, -5.0, 300.0, 0.02, 0.0])
    rng = np.random.default_rng(0)
    draws = np.array([apply_sensor_noise(x, 0.02, rng) for _ in range(20000)])
    rel = (draws[:, :4] - x[:4]) / x[:4]
    assert rel.std(axis=0) == pytest.approx([0.02] * 4, rel=0.03)
    assert np.abs(rel.mean(axis=0)).max() < 0.001
    assert np.all(draws[:, 4] == 0.0)  # multiplicative: a zero signal is exact


def test_sensor_noise_is_reproducible():
    x = np.linspace(-1.0, 1.0, 16)
    a = apply_sensor_noise(x, 0.02, np.random.default_rng(9))
    b = apply_sensor_noise(x, 0.02, np.random.default_rng(9))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, x)


def test_tracked_signals_get_noise_on_their_error():
    assert MEASURED_NAMES[:3] == ("h_ft", "psi_rad", "vt_fps")
    assert MEASURED_NAMES[TRACKED_HEADING_INDEX] == "psi_rad"
    # h = 20,000 ft, 100 ft below its set-point: 2 % of the error (2 ft), not of the altitude (400 ft)
    x = np.array([20000.0, math.pi - 0.05, 300.0, 0.1])
    refs = ((0, 20100.0), (1, -math.pi + 0.05), (2, 310.0))  # heading error across +-pi: wrapped 0.1 rad
    rng = np.random.default_rng(2)
    d = np.array([apply_sensor_noise(x, 0.02, rng, refs) for _ in range(20000)]) - x
    assert d.std(axis=0) == pytest.approx([2.0, 0.002, 0.2, 0.002], rel=0.03)


def _flying_north(wind=None):
    from plant.sim import Controls, InitialState, Simulator

    sim = Simulator()
    sim.initialize(InitialState(h_ft=10000.0, u_fps=300.0), Controls(elevator=0.02), {}, wind)
    return sim


def test_set_wind_changes_the_airspeed():
    from plant import properties as P

    with _flying_north() as sim:
        sim.set_wind(np.array([-10.0, 0.0, 0.0]))  # 10 ft/s from the north: a headwind
        assert sim.get(P.WIND_NORTH_FPS) == -10.0
        sim.advance()
        assert sim.get(P.VT_FPS) == pytest.approx(310.0, abs=0.5)


def test_initialize_keeps_the_wind_it_is_given():
    from plant import properties as P

    with _flying_north(np.array([-10.0, 5.0, 2.0])) as sim:
        assert [sim.get(p) for p in (P.WIND_NORTH_FPS, P.WIND_EAST_FPS, P.WIND_DOWN_FPS)] == [-10.0, 5.0, 2.0]
