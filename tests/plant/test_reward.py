"""The paper's reward, against numbers worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant.reward import (
    WEIGHTS,
    RewardConfig,
    gaussian_kernel,
    geometric_term,
    reward,
    reward_terms,
    tracking_term,
)

E = math.e


def test_weights_are_the_papers_and_sum_to_one():
    assert WEIGHTS == (0.24, 0.2, 0.16, 0.2, 0.2)
    assert sum(WEIGHTS) == pytest.approx(1.0, abs=1e-15)


def test_tracking_term_by_hand():
    assert tracking_term(100.0, 100.0) == pytest.approx(-1.0 + 1.0 / E)  # -0.6321
    assert tracking_term(-100.0, 100.0) == pytest.approx(-0.6321, abs=1e-4)  # |e|
    assert tracking_term(0.0, 100.0) == 0.0
    assert tracking_term(50.0, 100.0, k=2.0) == pytest.approx(-0.6321, abs=1e-4)
    assert tracking_term(1e9, 100.0) == -1.0


def test_geometric_term_by_hand():
    assert geometric_term((0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 1.0)) == 0.0
    # one of four at its lambda: -1 + (e^-1)^(1/4) = -1 + e^-0.25 = -0.2212
    assert geometric_term((2.0, 0.0, 0.0, 0.0), (2.0, 1.0, 1.0, 1.0)) == pytest.approx(-0.2212, abs=1e-4)
    assert geometric_term((-2.0, 0.0, 0.0, 0.0), (2.0, 1.0, 1.0, 1.0)) == pytest.approx(-0.2212, abs=1e-4)


def test_geometric_term_is_the_geometric_mean_of_the_kernels():
    rng = np.random.default_rng(0)
    lams = (0.5, 0.26, 0.5, 0.78)
    for _ in range(50):
        x = rng.normal(0.0, 0.5, 4)
        prod = math.prod(gaussian_kernel(v, lam) for v, lam in zip(x, lams, strict=True))
        assert geometric_term(x, lams) == pytest.approx(-1.0 + prod ** 0.25, rel=1e-12, abs=1e-15)


def test_reward_of_zero_errors_is_zero():
    assert reward(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0, 0.0)) == 0.0


def test_reward_worked_by_hand_one():
    # e_h = 50 ft, e_psi = 5 deg (half their lambdas): -1 + e^-0.5 = -0.39347 each
    # e_vt = -20 ft/s (twice lambda): -1 + e^-2 = -0.86466
    # p = 30 deg/s (its lambda), the rest 0: -1 + e^-0.25 = -0.22120; one command moved by 0.1: -0.22120
    # 0.24 (-0.39347) + 0.2 (-0.39347) + 0.16 (-0.86466) + 0.2 (-0.22120) + 0.2 (-0.22120) = -0.39995
    t = reward_terms(50.0, math.radians(5.0), -20.0, math.radians(30.0), 0.0, 0.0, 0.0, (0.1, 0.0, 0.0, 0.0))
    assert (t.h, t.psi, t.vt, t.att, t.delta) == pytest.approx((-0.39347, -0.39347, -0.86466, -0.22120, -0.22120),
                                                            abs=1e-5)
    assert t.total == pytest.approx(-0.39995, abs=1e-5)


def test_reward_worked_by_hand_two():
    # e_h = -200 ft, e_psi = -20 deg: -0.86466 each; e_vt = 5 ft/s: -0.39347
    # q = 15 deg/s and phi = 45 deg (both at lambda): -1 + e^-0.5 = -0.39347; elevator and throttle moved 0.1: same
    # 0.44 (-0.86466) + 0.16 (-0.39347) + 0.4 (-0.39347) = -0.60080
    t = reward_terms(-200.0, math.radians(-20.0), 5.0, 0.0, math.radians(15.0), 0.0, math.radians(45.0),
                     np.array([0.0, 0.1, 0.0, 0.1]))
    assert t.total == pytest.approx(-0.60080, abs=1e-5)


def test_reward_lies_in_minus_one_to_zero():
    rng = np.random.default_rng(1)
    for scale in (0.01, 1.0, 100.0, 1e6):
        for _ in range(200):
            e = rng.normal(0.0, scale, 11)
            r = reward(e[0] * 100, e[1], e[2] * 10, e[3], e[4], e[5], e[6], e[7:11])
            assert -1.0 <= r <= 0.0


def test_shaping_constants_are_their_documented_values():
    c = RewardConfig()
    assert (c.k, c.lambda_h_ft, c.lambda_vt_fps, c.lambda_delta_norm) == (1.0, 100.0, 10.0, 0.1)
    assert math.degrees(c.lambda_psi_rad) == pytest.approx(10.0)
    assert [math.degrees(x) for x in (c.lambda_p_rad_s, c.lambda_q_rad_s, c.lambda_r_rad_s, c.lambda_phi_rad)] == \
        pytest.approx([30.0, 15.0, 30.0, 45.0])


def test_wrap_angle():
    from plant.observation import wrap_pi

    assert wrap_pi(math.pi) == pytest.approx(-math.pi)
    assert wrap_pi(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_pi(-0.1) == pytest.approx(-0.1)
