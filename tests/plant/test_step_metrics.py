"""Step-response metrics of a window of a flight (plant.episode STEP_METRICS), against numbers worked
out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant.episode import overshoot, settling_time_s, step_metric

T = np.arange(0.0, 2.05, 0.1)[:21]
# a climb of 10 ft that overshoots by 3 ft, then settles: error = set-point - altitude
E = np.array([10, 8, 6, 4, 2, 0, -2, -3, -1, 0.5, 0.2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.0])


def test_settling_time_is_the_time_after_which_the_error_stays_in_the_band():
    assert settling_time_s(T, E, 1.0) == pytest.approx(0.8)  # last outside: -3 at 0.7 s; inside from 0.8 s
    assert settling_time_s(T, E, 3.5) == pytest.approx(0.4)  # 4 at 0.3 s is the last outside
    assert settling_time_s(T, E, 20.0) == 0.0  # always inside
    assert settling_time_s(T, np.append(E[:-1], 5.0), 1.0) is None  # outside at the end: not settled
    assert settling_time_s(T, np.where(T > 1.45, np.nan, E), 1.0) is None  # a lost signal is not settled


def test_overshoot_is_the_excursion_past_the_set_point_it_approaches():
    assert overshoot(E) == 3.0
    assert overshoot(-E) == 3.0  # a descent overshooting downward
    assert overshoot(np.array([5.0, 3.0, 1.0, 0.5])) == 0.0  # approaches without passing
    assert overshoot(np.zeros(4)) == 0.0 and overshoot(np.array([np.nan])) is None


def test_step_metric_reads_the_tracked_axis_of_a_trajectory():
    traj = {"time_s": T, "h_ref_ft": np.full(21, 1010.0), "h_ft": 1010.0 - E,
            "psi_ref_rad": np.full(21, math.radians(179.0)), "psi_rad": np.full(21, math.radians(-179.0)),
            "vt_ref_fps": np.full(21, 300.0), "vt_fps": np.full(21, 300.0)}
    assert step_metric(traj, "settling_time_h_s", 1.0) == pytest.approx(0.8)
    assert step_metric(traj, "overshoot_h_ft") == 3.0
    assert step_metric(traj, "settling_time_psi_s", 1.0) is None  # 2 deg off across the wrap, never inside 1
    assert step_metric(traj, "settling_time_psi_s", 2.5) == 0.0
    assert step_metric(traj, "overshoot_vt_fps") == 0.0
