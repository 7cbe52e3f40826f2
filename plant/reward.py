"""Reward of the paper ("Privileged Agent Training"), as pure functions.

    r = 0.24 r_h + 0.2 r_psi + 0.16 r_VT + 0.2 r_att + 0.2 r_delta
    r_x     = -1 + exp(-k |e_x / lambda_x|)                 (tracking)
    r_att   = -1 + (rhat_p rhat_q rhat_r rhat_phi)^(1/4)    (attitude)
    r_delta = -1 + (prod over the four commands of rhat_{Delta delta})^(1/4)
    rhat_x  = exp(-(x / lambda_x)^2)

Each step's reward lies in [-1, 0]; a 1,000-step episode's return in [-1000, 0].
The shaping constants are ours (the paper tunes its own "by trial and error"); each is the size of
an error or rate that costs about 63 % of that term (k = 1):
- lambda_h = 100 ft, lambda_psi = 10 deg, lambda_VT = 10 ft/s: tracking tolerances a flight-test
  engineer would call "off the set-point" for this class of aircraft.
- lambda_p = lambda_r = 30 deg/s, lambda_q = 15 deg/s, lambda_phi = 45 deg: rates and a bank that
  mark an aggressive, uncomfortable manoeuvre.
- lambda_delta = 0.1 for each normalized command per 0.1 s step (1 full range per second).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

WEIGHTS = (0.24, 0.2, 0.16, 0.2, 0.2)
"""lambda_1..lambda_5 of the paper: h, psi, V_T, attitude, control."""


@dataclass(frozen=True)
class RewardConfig:
    k: float = 1.0
    lambda_h_ft: float = 100.0
    lambda_psi_rad: float = math.radians(10.0)
    lambda_vt_fps: float = 10.0
    lambda_p_rad_s: float = math.radians(30.0)
    lambda_q_rad_s: float = math.radians(15.0)
    lambda_r_rad_s: float = math.radians(30.0)
    lambda_phi_rad: float = math.radians(45.0)
    lambda_delta_norm: float = 0.1


def tracking_term(error: float, lam: float, k: float = 1.0) -> float:
    return -1.0 + math.exp(-k * abs(error / lam))


def gaussian_kernel(x: float, lam: float) -> float:
    return math.exp(-((x / lam) ** 2))


def geometric_term(values: tuple[float, ...] | np.ndarray, lambdas: tuple[float, ...]) -> float:
    """-1 + (prod rhat)^(1/n): computed in log space, exactly the geometric mean."""
    s = sum((float(v) / lam) ** 2 for v, lam in zip(values, lambdas, strict=True))
    return -1.0 + math.exp(-s / len(lambdas))


@dataclass(frozen=True)
class RewardTerms:
    h: float
    psi: float
    vt: float
    att: float
    delta: float

    @property
    def total(self) -> float:
        w = WEIGHTS
        return w[0] * self.h + w[1] * self.psi + w[2] * self.vt + w[3] * self.att + w[4] * self.delta


def reward_terms(
    e_h_ft: float,
    e_psi_rad: float,
    e_vt_fps: float,
    p_rad_s: float,
    q_rad_s: float,
    r_rad_s: float,
    phi_rad: float,
    delta_action: tuple[float, ...] | np.ndarray,
    cfg: RewardConfig = RewardConfig(),
) -> RewardTerms:
    """All five terms; ``delta_action`` is the change of the four normalized commands."""
    ld = cfg.lambda_delta_norm
    return RewardTerms(
        h=tracking_term(e_h_ft, cfg.lambda_h_ft, cfg.k),
        psi=tracking_term(e_psi_rad, cfg.lambda_psi_rad, cfg.k),
        vt=tracking_term(e_vt_fps, cfg.lambda_vt_fps, cfg.k),
        att=geometric_term(
            (p_rad_s, q_rad_s, r_rad_s, phi_rad),
            (cfg.lambda_p_rad_s, cfg.lambda_q_rad_s, cfg.lambda_r_rad_s, cfg.lambda_phi_rad),
        ),
        delta=geometric_term(tuple(delta_action), (ld, ld, ld, ld)),
    )


def reward(*args, **kwargs) -> float:
    return reward_terms(*args, **kwargs).total
