"""Angle-of-attack limiter around a student: envelope protection inside its step model.

A learned policy can fly into a stall that its teacher avoids. Measured on the shipped DT with the
engine out: it holds altitude in a glide at 12-14 deg of angle of attack and 128 ft/s, where the
anchored teacher glides at 8.5 deg and 143 ft/s, and a gust then takes 2 of 10 flights past the
stall (|alpha| 30 deg) in their last seconds; the FCS loses none. Fly-by-wire control laws keep the
angle of attack below a limit whatever the pilot commands (alpha protection); this module gives a
student the simplest such law, a proportional nose-down elevator above a limit:

    u_elev = clip(u_elev + gain * max(0, alpha - alpha_max))   positive elevator: trailing edge down

with alpha the measured angle of attack among the controller's raw inputs. Below the limit the term
is exactly 0 and the command is the student's to the last bit, so every flight that stays below it
is the flight without the limiter. The limited command is what flies and what the step model keeps
as the next a-token. Negative angles of attack are not limited. Torch-free: the graph part builds
into the students' ONNX step models (training/dt_graph.py, training/export_students.py), the numpy
part is its reference.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from plant.signals import ACTION_HIGH, ACTION_LOW, CONTROLLER_INPUT_NAMES
from training.onnx_graph import GraphBuilder

ALPHA_INPUT = CONTROLLER_INPUT_NAMES.index("alpha_rad")
"""the measured angle of attack's column in the 19 raw controller inputs"""
ELEVATOR = 1
"""the elevator command's column in the action"""


@dataclass(frozen=True)
class AlphaLimit:
    """The limiter: ``alpha_max_deg``, where it starts, and ``gain``, elevator command (normalized, of
    [-1, 1]) per rad of angle of attack above it."""

    alpha_max_deg: float
    gain: float

    def __post_init__(self) -> None:
        for key, lo, hi in (("alpha_max_deg", 0.0, 30.0), ("gain", 0.0, 100.0)):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo < float(v) <= hi:
                raise ValueError(f"alpha_limit {key} {v!r} must be a number in ({lo:g}, {hi:g}]")
            object.__setattr__(self, key, float(v))

    @classmethod
    def from_dict(cls, d: Mapping) -> AlphaLimit:
        if not isinstance(d, Mapping):
            raise ValueError(f"alpha_limit {d!r} must be a mapping with alpha_max_deg and gain")
        unknown, missing = set(d) - {"alpha_max_deg", "gain"}, {"alpha_max_deg", "gain"} - set(d)
        if unknown or missing:
            raise ValueError(f"alpha_limit has unknown keys {sorted(unknown)} or lacks {sorted(missing)}; "
                             "its keys: alpha_max_deg, gain")
        return cls(d["alpha_max_deg"], d["gain"])

    def as_dict(self) -> dict:
        return {"alpha_max_deg": self.alpha_max_deg, "gain": self.gain}

    @property
    def alpha_max_rad(self) -> float:
        """float32, as the graph holds it"""
        return float(np.float32(math.radians(self.alpha_max_deg)))

    # ------------------------------------------------------------------------------ numpy reference
    def command(self, flown: np.ndarray, raw_inputs: np.ndarray) -> np.ndarray:
        """[..., 4] flown command, [..., 19] raw inputs -> the limited command, float32."""
        u = np.array(flown, dtype=np.float32, copy=True)
        alpha = np.asarray(raw_inputs, np.float32)[..., ALPHA_INPUT]
        over = np.maximum(alpha - np.float32(self.alpha_max_rad), np.float32(0.0)) * np.float32(self.gain)
        u[..., ELEVATOR] = u[..., ELEVATOR] + over
        return np.clip(u, np.asarray(ACTION_LOW, np.float32), np.asarray(ACTION_HIGH, np.float32))

    # ------------------------------------------------------------------------------------- graph
    def graph_command(self, g: GraphBuilder, action: str, obs: str) -> str:
        """The limited command [1, 4] from the flown command ``action`` [1, 4] and the raw inputs ``obs``."""
        alpha = g.slice(obs, ALPHA_INPUT, ALPHA_INPUT + 1, 1)
        over = g.op("Relu", [g.op("Sub", [alpha, g.const(np.float32(self.alpha_max_rad), "alpha_max")])])
        row = np.zeros((1, len(ACTION_LOW)), np.float32)
        row[0, ELEVATOR] = self.gain
        u = g.op("Add", [action, g.op("Mul", [over, g.const(row, "alpha_limit_gain")])])
        lo, hi = (g.const(np.asarray(v, np.float32)[None], n) for v, n in ((ACTION_LOW, "alpha_lo"),
                                                                              (ACTION_HIGH, "alpha_hi")))
        return g.op("Min", [g.op("Max", [u, lo]), hi], "alpha_limited")


__all__ = ["ALPHA_INPUT", "ELEVATOR", "AlphaLimit"]
