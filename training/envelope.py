"""Envelope protection around a student: angle-of-attack and bank-angle limiters inside its step model.

A learned policy can fly into a stall or an overbank that its teacher avoids. Measured on the shipped
DT: with the engine out it holds altitude in a glide at 12-14 deg of angle of attack and 128 ft/s,
where the anchored teacher glides at 8.5 deg and 143 ft/s, and a gust then takes 2 of 10 flights past
the stall (|alpha| 30 deg); with the rudder run away to its stop (25 deg of sideslip, a turn it cannot
stop) it reverses the turn when the heading error passes 180 deg, rolls to 60-65 deg of bank against
the sideslip, pulls, and stalls in 6 of 10 flights (the FCS, whose bank command stops at 30 deg, in
1); in a glide with the engine out it holds altitude at the cost of airspeed until the speed falls
through the floor (120 ft/s). Fly-by-wire control laws keep the angle of attack, the bank and the
airspeed inside limits whatever the pilot commands (alpha, bank-angle and low-speed protection); this
module gives a student the simplest such laws, each optional:

    u_elev += alpha_gain * max(0, alpha - alpha_max)                     positive elevator: nose down
    u_ail  -= sign(phi) * (bank_gain * max(0, |phi| - bank_max)
                           + roll_rate_gain * max(0, sign(phi) * p) * [|phi| > bank_max])
    u_elev += speed_gain * max(0, speed_min - V)
    u = clip(u)                                                          positive aileron: roll right

with alpha, phi, p and V the measured angle of attack, bank angle, body roll rate and true airspeed
among the controller's raw inputs: above the bank limit the aileron is pushed back toward wings level
in proportion to the excess, and a roll rate that still increases the bank is damped; below the speed
floor the nose goes down, trading altitude for airspeed. Inside both limits
each term is exactly 0 and the command is the student's to the last bit, so every flight that stays
inside them is the flight without the limiters. The limited command is what flies and what the step
model keeps as the next a-token. Negative angles of attack are not limited. Torch-free: the graph part
builds into the students' ONNX step models (training/dt_graph.py, training/export_students.py), the
numpy part is its reference.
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
PHI_INPUT = CONTROLLER_INPUT_NAMES.index("phi_rad")
"""the measured bank angle's column"""
ROLL_RATE_INPUT = CONTROLLER_INPUT_NAMES.index("p_rad_s")
"""the measured body roll rate's column"""
SPEED_INPUT = CONTROLLER_INPUT_NAMES.index("vt_fps")
"""the measured true airspeed's column"""
AILERON, ELEVATOR = 0, 1
"""the aileron and elevator commands' columns in the action"""

LAWS: dict[str, tuple[str, tuple[str, ...], tuple[str, ...]]] = {
    "alpha": ("alpha_max_deg", ("alpha_gain",), ()),
    "bank": ("bank_max_deg", ("bank_gain",), ("roll_rate_gain",)),
    "speed": ("speed_min_fps", ("speed_gain",), ()),
}
"""each limiter: the threshold key that turns it on, the gains it needs with it, the optional ones"""
KEYS = tuple(k for on, needs, opt in LAWS.values() for k in (on, *needs, *opt))
"""``export.envelope`` keys"""

_BOUNDS = {"alpha_max_deg": (0.0, 30.0), "alpha_gain": (0.0, 100.0), "bank_max_deg": (0.0, 90.0),
           "bank_gain": (0.0, 100.0), "roll_rate_gain": (0.0, 100.0), "speed_min_fps": (0.0, 400.0),
           "speed_gain": (0.0, 1.0)}
_ZERO_OK = frozenset(k for _, _, opt in LAWS.values() for k in opt)
"""optional gains may be 0"""


@dataclass(frozen=True)
class Envelope:
    """The limiters: ``alpha_max_deg`` where the angle-of-attack limiter starts and ``alpha_gain``,
    elevator command (normalized, of [-1, 1]) per rad above it; ``bank_max_deg`` where the bank-angle
    limiter starts, ``bank_gain``, aileron command per rad of bank beyond it, and ``roll_rate_gain``,
    aileron command per rad/s of roll rate away from wings level while beyond it; ``speed_min_fps``
    where the low-speed protection starts and ``speed_gain``, nose-down elevator command per ft/s of
    true airspeed below it. A limiter whose threshold is None is off."""

    alpha_max_deg: float | None = None
    alpha_gain: float = 0.0
    bank_max_deg: float | None = None
    bank_gain: float = 0.0
    roll_rate_gain: float = 0.0
    speed_min_fps: float | None = None
    speed_gain: float = 0.0

    def __post_init__(self) -> None:
        for on, needs, opt in LAWS.values():
            for key in (on, *needs, *opt):
                v = getattr(self, key)
                if getattr(self, on) is None:
                    if key == on or v == 0.0:
                        continue
                    raise ValueError(f"envelope {key} {v!r} needs {on} (its limiter is off without it)")
                lo, hi = _BOUNDS[key]
                zero_ok = key in _ZERO_OK
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                        or not ((lo <= float(v)) if zero_ok else (lo < float(v))) or float(v) > hi:
                    raise ValueError(f"envelope {key} {v!r} must be a number in "
                                     f"{'[' if zero_ok else '('}{lo:g}, {hi:g}]")
                object.__setattr__(self, key, float(v))
        if all(getattr(self, on) is None for on, _, _ in LAWS.values()):
            raise ValueError("envelope sets no limiter: give " + ", or ".join(
                f"{on} with {', '.join(needs)}" for on, needs, _ in LAWS.values()))

    @classmethod
    def from_dict(cls, d: Mapping) -> Envelope:
        if not isinstance(d, Mapping):
            raise ValueError(f"envelope {d!r} must be a mapping of {', '.join(KEYS)}")
        unknown = sorted(set(d) - set(KEYS))
        if unknown:
            raise ValueError(f"envelope has unknown keys {unknown}; its keys: {', '.join(KEYS)}")
        for on, needs, opt in LAWS.values():
            missing = [k for k in (on, *needs) if k not in d]
            given = [k for k in (on, *needs) if k in d]
            if given and missing:
                raise ValueError(f"envelope gives {given} but lacks {missing}")
            for k in opt:
                if k in d and on not in d:
                    raise ValueError(f"envelope {k} needs {on} and {', '.join(needs)} (it acts beyond that limit)")
        return cls(**{k: d[k] for k in KEYS if k in d})

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for on, needs, opt in LAWS.values() if getattr(self, on) is not None
                for k in (on, *needs, *opt)}

    @property
    def alpha_max_rad(self) -> float:
        """float32, as the graph holds it"""
        return float(np.float32(math.radians(self.alpha_max_deg)))

    @property
    def bank_max_rad(self) -> float:
        """float32, as the graph holds it"""
        return float(np.float32(math.radians(self.bank_max_deg)))

    def near_limits(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Export checks: ``raw`` [1, 19] with the angle of attack and the bank (either sign, a roll rate
        either way) within 0.1 rad, and the airspeed within 20 ft/s, either side of the limiters'
        thresholds, in place; returns it."""
        if self.alpha_max_deg is not None:
            raw[:, ALPHA_INPUT] = self.alpha_max_rad + 0.1 * rng.uniform(-1, 1)
        if self.bank_max_deg is not None:
            raw[:, PHI_INPUT] = rng.choice([-1.0, 1.0]) * (self.bank_max_rad + 0.1 * rng.uniform(-1, 1))
            raw[:, ROLL_RATE_INPUT] = 0.3 * rng.uniform(-1, 1)
        if self.speed_min_fps is not None:
            raw[:, SPEED_INPUT] = self.speed_min_fps + 20.0 * rng.uniform(-1, 1)
        return raw

    # ------------------------------------------------------------------------------ numpy reference
    def command(self, flown: np.ndarray, raw_inputs: np.ndarray) -> np.ndarray:
        """[..., 4] flown command, [..., 19] raw inputs -> the limited command, float32."""
        f32 = np.float32
        u = np.array(flown, dtype=f32, copy=True)
        raw = np.asarray(raw_inputs, f32)
        if self.alpha_max_deg is not None:
            over = np.maximum(raw[..., ALPHA_INPUT] - f32(self.alpha_max_rad), f32(0.0))
            u[..., ELEVATOR] = u[..., ELEVATOR] + over * f32(self.alpha_gain)
        if self.bank_max_deg is not None:
            phi, p = raw[..., PHI_INPUT], raw[..., ROLL_RATE_INPUT]
            s = np.sign(phi).astype(f32)
            over = np.maximum(np.abs(phi) - f32(self.bank_max_rad), f32(0.0))
            rate = np.maximum(s * p, f32(0.0)) * np.sign(over).astype(f32)
            u[..., AILERON] = u[..., AILERON] - s * (over * f32(self.bank_gain) + rate * f32(self.roll_rate_gain))
        if self.speed_min_fps is not None:
            under = np.maximum(f32(self.speed_min_fps) - raw[..., SPEED_INPUT], f32(0.0))
            u[..., ELEVATOR] = u[..., ELEVATOR] + under * f32(self.speed_gain)
        return np.clip(u, np.asarray(ACTION_LOW, f32), np.asarray(ACTION_HIGH, f32))

    # ------------------------------------------------------------------------------------- graph
    def graph_command(self, g: GraphBuilder, action: str, obs: str) -> str:
        """The limited command [1, 4] from the flown command ``action`` [1, 4] and the raw inputs ``obs``."""
        n = len(ACTION_LOW)
        u = action
        if self.alpha_max_deg is not None:
            alpha = g.slice(obs, ALPHA_INPUT, ALPHA_INPUT + 1, 1)
            over = g.op("Relu", [g.op("Sub", [alpha, g.const(np.float32(self.alpha_max_rad), "alpha_max")])])
            row = np.zeros((1, n), np.float32)
            row[0, ELEVATOR] = self.alpha_gain
            u = g.op("Add", [u, g.op("Mul", [over, g.const(row, "alpha_gain")])])
        if self.bank_max_deg is not None:
            phi = g.slice(obs, PHI_INPUT, PHI_INPUT + 1, 1)
            p = g.slice(obs, ROLL_RATE_INPUT, ROLL_RATE_INPUT + 1, 1)
            s = g.op("Sign", [phi], "bank_sign")
            over = g.op("Relu", [g.op("Sub", [g.op("Abs", [phi]), g.const(np.float32(self.bank_max_rad), "bank_max")])])
            rate = g.op("Mul", [g.op("Relu", [g.op("Mul", [s, p])]), g.op("Sign", [over])], "roll_away")
            mag = g.op("Add", [g.op("Mul", [over, g.const(np.float32(self.bank_gain), "bank_gain")]),
                               g.op("Mul", [rate, g.const(np.float32(self.roll_rate_gain), "roll_rate_gain")])])
            row = np.zeros((1, n), np.float32)
            row[0, AILERON] = 1.0
            u = g.op("Sub", [u, g.op("Mul", [g.op("Mul", [s, mag]), g.const(row, "bank_row")])])
        if self.speed_min_fps is not None:
            vt = g.slice(obs, SPEED_INPUT, SPEED_INPUT + 1, 1)
            under = g.op("Relu", [g.op("Sub", [g.const(np.float32(self.speed_min_fps), "speed_min"), vt])])
            row = np.zeros((1, n), np.float32)
            row[0, ELEVATOR] = self.speed_gain
            u = g.op("Add", [u, g.op("Mul", [under, g.const(row, "speed_gain")])])
        lo, hi = (g.const(np.asarray(v, np.float32)[None], name) for v, name in ((ACTION_LOW, "envelope_lo"),
                                                                                 (ACTION_HIGH, "envelope_hi")))
        return g.op("Min", [g.op("Max", [u, lo]), hi], "envelope_limited")


__all__ = ["AILERON", "ALPHA_INPUT", "ELEVATOR", "KEYS", "LAWS", "PHI_INPUT", "ROLL_RATE_INPUT", "SPEED_INPUT",
           "Envelope"]
