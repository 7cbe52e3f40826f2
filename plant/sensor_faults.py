"""Sensor faults: what a controller reads goes wrong while the aircraft does not.

A sensor fault corrupts one measured signal of the controller inputs (plant.signals
CONTROLLER_INPUTS after the three set-points), after the sensor noise, from the moment its fault
scenario switches on until it switches off. The true state, the metrics, the reward and the
privileged teacher never see it. Kinds, with ``value`` in the signal's own units:

- ``bias``: reads ``x + value``;
- ``drift``: reads ``x + value * (t - t_onset)`` (``value`` per second);
- ``scale``: reads ``x * value``;
- ``stuck``: reads the value it read at the onset, for ever;
- ``noise``: reads ``x + N(0, value)`` (a noise burst), from its own seeded generator, so the
  episode's other random draws stay what they were;
- ``dropout``: reads NaN (the controller's handling of a lost signal is then part of the test: the
  controller FMUs hold their last command, the FCS too).

At a severity s in [0, 1] (FaultScenario.at_severity) bias, drift and noise scale by s, a scale
factor moves from 1 to its value, and stuck and dropout engage for any s > 0. A measured heading is
wrapped back to [-pi, pi) after the fault.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plant.errors import InvalidValueError
from plant.observation import MEASURED_NAMES, wrap_pi

SENSOR_FAULT_KINDS = ("bias", "drift", "scale", "stuck", "noise", "dropout")
_PSI = MEASURED_NAMES.index("psi_rad")


@dataclass(frozen=True)
class SensorFault:
    signal: str
    """a measured controller input: one of plant.observation.MEASURED_NAMES"""
    kind: str
    """one of SENSOR_FAULT_KINDS"""
    value: float = 0.0
    """bias (signal units), drift rate (units per s), scale factor, noise std (units); unused by
    stuck and dropout"""

    def __post_init__(self) -> None:
        if self.signal not in MEASURED_NAMES:
            raise InvalidValueError(f"sensor fault on {self.signal!r}: not a measured signal a controller reads "
                                    f"(one of {', '.join(MEASURED_NAMES)})")
        if self.kind not in SENSOR_FAULT_KINDS:
            raise InvalidValueError(f"sensor fault kind {self.kind!r} is not one of {', '.join(SENSOR_FAULT_KINDS)}")
        if not math.isfinite(self.value):
            raise InvalidValueError(f"sensor fault {self.kind} on {self.signal}: value = {self.value!r} is not finite")
        if self.kind == "noise" and self.value < 0:
            raise InvalidValueError(f"sensor fault noise on {self.signal}: value (the std) = {self.value} is < 0")

    def at_severity(self, severity: float) -> SensorFault:
        s = min(max(float(severity), 0.0), 1.0)
        if self.kind in ("bias", "drift", "noise"):
            return SensorFault(self.signal, self.kind, s * self.value)
        if self.kind == "scale":
            return SensorFault(self.signal, self.kind, 1.0 + s * (self.value - 1.0))
        return self


class SensorFaultBlock:
    """The active sensor faults of one episode: ``switch(faults, t, seed)`` when the fault scenario
    changes, ``apply(measured, t)`` on every measurement."""

    def __init__(self) -> None:
        self.faults: tuple[SensorFault, ...] = ()
        self._onset = 0.0
        self._held: dict[int, float] = {}
        self._rng = np.random.default_rng(0)

    def switch(self, faults: tuple[SensorFault, ...], t_s: float, seed: int) -> None:
        self.faults = tuple(faults)
        self._onset = float(t_s)
        self._held = {}
        self._rng = np.random.default_rng([int(seed), 4242, int(round(t_s * 10))])

    def rescale(self, faults: tuple[SensorFault, ...]) -> None:
        """The same faults at another severity (a ramp): onset, held values and noise stream go on."""
        if tuple(f.signal for f in faults) != tuple(f.signal for f in self.faults):
            raise InvalidValueError("rescale needs the same sensor faults; switch() starts new ones")
        self.faults = tuple(faults)

    def apply(self, measured: np.ndarray, t_s: float) -> np.ndarray:
        if not self.faults:
            return measured
        m = measured.copy()
        for f in self.faults:
            i = MEASURED_NAMES.index(f.signal)
            if f.kind == "bias":
                m[i] += f.value
            elif f.kind == "drift":
                m[i] += f.value * (t_s - self._onset)
            elif f.kind == "scale":
                m[i] *= f.value
            elif f.kind == "stuck":
                m[i] = self._held.setdefault(i, float(m[i]))
            elif f.kind == "noise":
                m[i] += float(self._rng.normal(0.0, f.value))
            else:  # dropout
                m[i] = np.nan
        if any(f.signal == "psi_rad" for f in self.faults) and np.isfinite(m[_PSI]):
            m[_PSI] = float(wrap_pi(m[_PSI]))  # a faulted heading still reads in [-pi, pi)
        return m
