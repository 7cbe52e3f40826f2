"""The flight envelope of the paper ("Experiments"): h in [4,000, 24,000] ft, V_T in [260, 360] ft/s."""

from __future__ import annotations

import math

from plant.errors import EnvelopeError

H_MIN_FT = 4000.0
H_MAX_FT = 24000.0
VT_MIN_FPS = 260.0
VT_MAX_FPS = 360.0


def check_flight_condition(h_ft: float, vt_fps: float, what: str = "initial condition") -> None:
    for name, v, lo, hi, unit in (("altitude", h_ft, H_MIN_FT, H_MAX_FT, "ft"),
                                  ("airspeed", vt_fps, VT_MIN_FPS, VT_MAX_FPS, "ft/s")):
        if not math.isfinite(v):
            raise EnvelopeError(f"{what}: {name} {v!r} is not finite")
        if not lo <= v <= hi:
            raise EnvelopeError(f"{what}: {name} {v:g} {unit} is outside the envelope [{lo:g}, {hi:g}] {unit}")
