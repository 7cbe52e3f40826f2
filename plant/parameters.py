"""The physical parameters of the plant: one flat, named vector that faults, domain randomization
and the privileged teacher all speak.

Names:
- ``scale.<Coefficient>``: multiplies one aerodynamic derivative (default 1);
- ``bias.Cl0|Cm0|Cn0``: adds to the coefficient (default 0);
- ``cg.x|cg.y|cg.z``: scales the CG coordinate measured from a datum one reference length from the
  nominal CG (plant/aircraft_data.py, Mass), default 1; ``weight``: scales the gross weight;
- ``gear``: landing gear position, 0 retracted, 1 deployed;
- ``<surface>.min_norm|max_norm``: travel limits of a surface in normalized units (default -1, 1);
- ``<surface>.jam``: 1 jams the surface at ``<surface>.jam_norm``;
- ``<surface>.rate_scale|lag_scale``: scale the actuator's rate limit and its lag bandwidth (1/tau),
  default 1: actuator degradation (a weak or sluggish servo);
- ``<surface>.float``: 1 disconnects the actuator: the surface floats free with the local flow
  (plant/aircraft_data.py FLOAT_RATIO, float_flow_angle);
- ``<surface>.runaway``: 1 replaces the command by ``<surface>.runaway_norm`` ahead of the actuator:
  the surface runs away to that stop at the actuator's rate (a hardover);
- ``engine.thrust_scale``: scales the thrust (default 1); ``engine.out``: 1 removes it.

Switches (jam, float, runaway, engine.out) engage above 0.5; a fault at a partial severity engages
them for any severity > 0 (plant.faults.FaultScenario.at_severity).

Every write into JSBSim is derived here from a validated dict, never from raw user strings.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from plant import properties as P
from plant.aircraft_data import AIRFRAME, BIASED, DERIVATIVES
from plant.aircraft_data import SURFACES as _SURFACE_DATA
from plant.errors import InvalidValueError, UnknownParameterError

SURFACES = P.SURFACE_NAMES


def _defaults() -> dict[str, float]:
    d: dict[str, float] = {f"scale.{n}": 1.0 for n in DERIVATIVES}
    d.update({f"bias.{n}": 0.0 for n in BIASED})
    d.update({"cg.x": 1.0, "cg.y": 1.0, "cg.z": 1.0, "weight": 1.0, "gear": 0.0})
    for s in SURFACES:
        d.update({f"{s}.min_norm": -1.0, f"{s}.max_norm": 1.0, f"{s}.jam": 0.0, f"{s}.jam_norm": 0.0})
    for s in SURFACES:  # after the original names: the privileged vector's first entries keep their places
        d.update({f"{s}.rate_scale": 1.0, f"{s}.lag_scale": 1.0, f"{s}.float": 0.0, f"{s}.runaway": 0.0,
                  f"{s}.runaway_norm": 0.0})
    d.update({"engine.thrust_scale": 1.0, "engine.out": 0.0})
    return d


DEFAULTS: dict[str, float] = _defaults()
PARAMETER_NAMES: tuple[str, ...] = tuple(DEFAULTS)
N_PARAMETERS = len(PARAMETER_NAMES)

# Parameters a scale or bias composes on (fault x randomization); the rest are set outright.
MULTIPLICATIVE = frozenset(n for n in PARAMETER_NAMES if n.startswith(("scale.", "cg.")) or n == "weight"
                           or n.endswith(("rate_scale", "lag_scale", "thrust_scale")))
ADDITIVE = frozenset(n for n in PARAMETER_NAMES if n.startswith("bias."))
SWITCHES = frozenset(n for n in PARAMETER_NAMES if n.endswith((".jam", ".float", ".runaway")) or n == "engine.out")
"""on above 0.5; a partial fault engages them for any severity > 0"""
_SURFACE_BY_NAME = {s.name: s for s in _SURFACE_DATA}

_RANGES: dict[str, tuple[float, float]] = {
    "weight": (0.65, 1.2),
    "gear": (0.0, 1.0),
    "engine.thrust_scale": (0.0, 1.5),
    "engine.out": (0.0, 1.0),
    # a degraded servo: down to a hundredth of its rate (0.6 deg/s) or its lag bandwidth (0.2 rad/s)
    **{f"{s}.{k}": (0.01, 1.0) for s in SURFACES for k in ("rate_scale", "lag_scale")},
    **{f"{s}.{k}": (0.0, 1.0) for s in SURFACES for k in ("float", "runaway")},
}


def check_name(name: str) -> None:
    if name not in DEFAULTS:
        raise UnknownParameterError(name, PARAMETER_NAMES)


def validate(params: Mapping[str, float]) -> dict[str, float]:
    """Return a full parameter dict (defaults filled in); refuse unknown names and bad values."""
    full = dict(DEFAULTS)
    for name, value in params.items():
        check_name(name)
        v = float(value)
        if not math.isfinite(v):
            raise InvalidValueError(f"physical parameter {name!r} = {value!r} is not finite")
        lo, hi = _RANGES.get(name, (-10.0, 10.0))
        if name.endswith(("min_norm", "max_norm", "jam_norm", "runaway_norm")):
            lo, hi = -1.0, 1.0
        if not lo <= v <= hi:
            raise InvalidValueError(f"physical parameter {name!r} = {v} is outside [{lo}, {hi}]")
        full[name] = v
    for s in SURFACES:
        if full[f"{s}.min_norm"] > full[f"{s}.max_norm"]:
            raise InvalidValueError(
                f"{s}.min_norm = {full[f'{s}.min_norm']} exceeds {s}.max_norm = {full[f'{s}.max_norm']}"
            )
    return full


def compose(base: Mapping[str, float], overlay: Mapping[str, float]) -> dict[str, float]:
    """Apply ``overlay`` (a fault) on ``base`` (a randomized airframe): scales multiply, biases
    add, everything else is replaced."""
    out = dict(base)
    for name, value in overlay.items():
        check_name(name)
        if name in MULTIPLICATIVE:
            out[name] = out.get(name, DEFAULTS[name]) * value
        elif name in ADDITIVE:
            out[name] = out.get(name, DEFAULTS[name]) + value
        else:
            out[name] = value
    return out


def as_vector(params: Mapping[str, float]) -> list[float]:
    """The privileged vector, in PARAMETER_NAMES order."""
    full = validate(params)
    return [full[n] for n in PARAMETER_NAMES]


def mass_properties(params: Mapping[str, float]) -> dict[str, float]:
    """Ballast weight and location that realize the weight scale and CG coordinates.

    Total weight W = s_W W0; the empty airframe (f W0) stays at the nominal CG, so the ballast
    of weight W - f W0 sits where the combined CG lands at cg0 + (s_i - 1) L_i.
    """
    m, g = AIRFRAME.mass, AIRFRAME.geometry
    w_total = params["weight"] * m.weight_lbs
    w_empty = m.empty_fraction * m.weight_lbs
    w_ballast = w_total - w_empty
    cg0 = (g.cg_x_in, g.cg_y_in, g.cg_z_in)
    refs = (m.cg_ref_x_in, m.cg_ref_y_in, m.cg_ref_z_in)
    target = [c + (params[f"cg.{ax}"] - 1.0) * r for c, r, ax in zip(cg0, refs, "xyz", strict=True)]
    loc = [(w_total * t - w_empty * c) / w_ballast for t, c in zip(target, cg0, strict=True)]
    return {
        P.BALLAST_WEIGHT_LBS: w_ballast,
        P.BALLAST_X_IN: loc[0],
        P.BALLAST_Y_IN: loc[1],
        P.BALLAST_Z_IN: loc[2],
    }


def property_writes(params: Mapping[str, float]) -> dict[str, float]:
    """JSBSim property -> value for a validated full parameter dict."""
    w: dict[str, float] = {}
    for n in DERIVATIVES:
        w[P.aero_scale(n)] = params[f"scale.{n}"]
    for n in BIASED:
        w[P.aero_bias(n)] = params[f"bias.{n}"]
    w[P.GEAR_POS_NORM] = params["gear"]
    for s in SURFACES:
        w[P.surface_limit_min_norm(s)] = params[f"{s}.min_norm"]
        w[P.surface_limit_max_norm(s)] = params[f"{s}.max_norm"]
        w[P.surface_jam_active(s)] = params[f"{s}.jam"]
        w[P.surface_jam_pos_norm(s)] = params[f"{s}.jam_norm"]
        data = _SURFACE_BY_NAME[s]
        w[P.surface_rate_limit_norm_s(s)] = data.rate_limit_norm_s * params[f"{s}.rate_scale"]
        w[P.surface_lag_rad_s(s)] = data.lag_rad_s * params[f"{s}.lag_scale"]
        w[P.surface_float_active(s)] = params[f"{s}.float"]
        w[P.surface_runaway_active(s)] = params[f"{s}.runaway"]
        w[P.surface_runaway_pos_norm(s)] = params[f"{s}.runaway_norm"]
    w[P.THRUST_SCALE] = thrust_factor(params)
    w.update(mass_properties(params))
    return w


def thrust_factor(params: Mapping[str, float]) -> float:
    """What multiplies the engine's thrust: the thrust scale, or 0 with the engine out."""
    return 0.0 if params["engine.out"] > 0.5 else params["engine.thrust_scale"]
