"""Wind gusts and sensor noise of the paper ("Experiments"), seeded.

Gusts: each NED wind component is a first-order Gauss-Markov process whose stationary law is the
paper's N(0, 2 ft/s); the correlation time (2 s, ours) makes it a gust rather than white noise at
the 10 Hz control rate. Sensor noise: the paper's N(0, 0.02 x) on its observation vector. For every measured signal
that is itself an observation (rates, angles, velocities, load factors) x is the signal. For the
three tracked quantities the paper's observations are the tracking errors, so x is the error:
h_meas = h_ref - e_h (1 + 0.02 n), likewise heading and airspeed. (2 % of the absolute altitude,
400 ft at 20,000 ft, is no altimeter; 2 % of the error is the paper's noise on its e_h.)
Set-points are commands, not measurements: no noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plant.observation import wrap_pi


@dataclass(frozen=True)
class GustConfig:
    std_fps: float = 2.0
    """stationary standard deviation of each wind component, ft/s (paper: 2)"""
    correlation_time_s: float = 2.0
    """correlation time of the Gauss-Markov process, s"""
    enabled: bool = True


class GustModel:
    def __init__(self, config: GustConfig = GustConfig()):
        self.config = config
        self.wind_ned_fps = np.zeros(3)
        self._rng = np.random.default_rng(0)

    def reset(self, rng: np.random.Generator) -> np.ndarray:
        self._rng = rng
        c = self.config
        self.wind_ned_fps = rng.normal(0.0, c.std_fps, 3) if c.enabled else np.zeros(3)
        return self.wind_ned_fps.copy()

    def step(self, dt_s: float) -> np.ndarray:
        """Exact discretization: w' = a w + sigma sqrt(1 - a^2) n, a = exp(-dt / tau)."""
        c = self.config
        if not c.enabled:
            return self.wind_ned_fps
        a = math.exp(-dt_s / c.correlation_time_s)
        self.wind_ned_fps = a * self.wind_ned_fps + c.std_fps * math.sqrt(1.0 - a * a) * self._rng.normal(size=3)
        return self.wind_ned_fps.copy()


@dataclass(frozen=True)
class SensorNoiseConfig:
    rel_std: float = 0.02
    """relative standard deviation of the multiplicative noise (paper: 0.02)"""
    enabled: bool = True


def apply_sensor_noise(measured: np.ndarray, rel_std: float, rng: np.random.Generator,
                       tracked: tuple[tuple[int, float], ...] = ()) -> np.ndarray:
    """x (1 + rel_std n) elementwise; for each (index, reference) in ``tracked`` the error
    reference - x gets the relative noise instead (headings: the wrapped error)."""
    n = rng.normal(size=measured.shape)
    out = measured * (1.0 + rel_std * n)
    for i, ref in tracked:
        err = ref - measured[i]
        if i == TRACKED_HEADING_INDEX:
            err = float(wrap_pi(err))
        out[i] = measured[i] - rel_std * n[i] * err
    return out


TRACKED_HEADING_INDEX = 1
"""index of the heading in the measured-signal vector (plant.observation.MEASURED_NAMES)"""
