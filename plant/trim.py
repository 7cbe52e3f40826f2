"""casadi trim and linearization of the FT-UAV, verified in JSBSim.

The symbolic model is built from the same numbers as the JSBSim aircraft file
(plant/aircraft_data.py) and reads the configuration-dependent quantities (mass, CG, inertia,
density, speed of sound, gravity) from a JSBSim instance set to the configuration, so the two
models agree term by term. Earth rotation enters as an effective gravity (centrifugal and
Coriolis terms at the equator, where the simulator starts); what remains (transport rate, the
oblate gravity field's direction) is removed by a Gauss-Newton polish on JSBSim's own accelerations.

Trim: wings-level (preferred), constant-heading, level flight at (h, V_T):
  unknowns  alpha, beta, phi, theta, elevator, aileron, rudder, throttle (normalized commands)
  equations udot = vdot = wdot = pdot = qdot = rdot = 0, hdot = 0, p = q = r = 0
  objective beta^2 + phi^2 + small control effort: zero sideslip and bank when possible; a jammed
            rudder trims with the least combination of the two.
Stage 1 minimizes the residual inside the control and attitude bounds; a residual left above
tolerance there means no trim exists, reported with the quantities sitting on their bounds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import casadi as ca
import numpy as np

from plant import parameters
from plant import properties as P
from plant.aircraft_data import (
    AIRFRAME,
    DERIVATIVES,
    RHO_SL_SLUG_FT3,
    STALL_ALPHA0_RAD,
    STALL_BLEND_M,
    SURFACES,
)
from plant.envelope import check_flight_condition
from plant.errors import InvalidValueError, TrimError
from plant.faults import get_scenario
from plant.sim import Controls, InitialState, Simulator

TOLERANCES = {
    "udot_ft_s2": 0.05,
    "vdot_ft_s2": 0.05,
    "wdot_ft_s2": 0.05,
    "pdot_deg_s2": 0.5,
    "qdot_deg_s2": 0.5,
    "rdot_deg_s2": 0.5,
}
HDOT_TOL_FPS = 0.05
EARTH_RATE_RAD_S = 7.292115e-5  # WGS84, as JSBSim

LIN_STATE_NAMES = ("u_fps", "v_fps", "w_fps", "p_rad_s", "q_rad_s", "r_rad_s",
                   "phi_rad", "theta_rad", "psi_rad", "h_ft")
LIN_INPUT_NAMES = ("aileron_norm", "elevator_norm", "rudder_norm", "throttle_norm")

_UNKNOWNS = ("alpha_rad", "beta_rad", "phi_rad", "theta_rad", "elevator", "aileron", "rudder", "throttle")
_BOUNDS = {
    "alpha_rad": (math.radians(-10.0), math.radians(14.0)),  # attached-flow branch, below stall
    "beta_rad": (math.radians(-5.0), math.radians(5.0)),
    "phi_rad": (math.radians(-5.0), math.radians(5.0)),
    "theta_rad": (math.radians(-30.0), math.radians(30.0)),
}
# A jammed surface leaves sideslip and bank as the only trim freedoms: allow what a pilot would
# fly in a sustained slip. Without a jam, a trim that needs more than 5 deg of either is refused
# (it would balance pitch or roll with sideslip drag, which no flight manual calls a trim).
_JAMMED_BOUNDS = {"beta_rad": (math.radians(-20.0), math.radians(20.0)),
                  "phi_rad": (math.radians(-45.0), math.radians(45.0))}
_MAX_RAD = {s.name: math.radians(s.max_deflection_deg) for s in SURFACES}


@dataclass(frozen=True)
class Configuration:
    """Configuration-dependent quantities, read from JSBSim."""

    mass_slug: float
    cg_in: tuple[float, float, float]
    inertia: tuple[float, float, float, float]  # ixx, iyy, izz, ixz (slug ft^2)
    rho_slug_ft3: float
    sound_fps: float
    gravity_ft_s2: float
    radius_ft: float = 0.0
    """distance from the Earth's centre (for the centrifugal term; the simulator starts at the equator)"""

    @classmethod
    def layout(cls) -> tuple[tuple[str, int], ...]:
        """(field, width) in vector order: the one layout of ``as_vector`` and ``from_vector``."""
        return tuple((f.name, _TUPLE_WIDTHS.get(f.name, 1)) for f in fields(cls))

    @classmethod
    def size(cls) -> int:
        return sum(width for _, width in cls.layout())

    def as_vector(self) -> list:
        """The fields flattened in ``layout()`` order (tuple fields spread over their width)."""
        out = []
        for name, _ in self.layout():
            value = getattr(self, name)
            out.extend(value if name in _TUPLE_WIDTHS else [value])
        return out

    @classmethod
    def from_vector(cls, v) -> Configuration:
        """The configuration whose ``as_vector()`` is ``v`` (numbers or casadi symbols)."""
        if len(v) != cls.size():
            raise ValueError(f"a Configuration vector has {cls.size()} entries, got {len(v)}")
        kw, i = {}, 0
        for name, width in cls.layout():
            kw[name] = tuple(v[i:i + width]) if name in _TUPLE_WIDTHS else v[i]
            i += width
        return cls(**kw)


_TUPLE_WIDTHS = {"cg_in": 3, "inertia": 4}
"""Configuration's tuple fields and their lengths; every other field is one number."""


def read_configuration(sim: Simulator) -> Configuration:
    return Configuration(
        mass_slug=sim.get(P.MASS_SLUG),
        cg_in=(sim.get(P.CG_X_IN), sim.get(P.CG_Y_IN), sim.get(P.CG_Z_IN)),
        inertia=(sim.get(P.IXX_SLUG_FT2), sim.get(P.IYY_SLUG_FT2), sim.get(P.IZZ_SLUG_FT2),
                 sim.get(P.IXZ_SLUG_FT2)),
        rho_slug_ft3=sim.get(P.RHO_SLUG_FT3),
        sound_fps=sim.get(P.SOUND_FPS),
        gravity_ft_s2=sim.get(P.GRAVITY_FT_S2),
        radius_ft=sim.get(P.RADIUS_FT),
    )


# ------------------------------------------------------------------------------ symbolic model


def _coef(params: Mapping[str, float], name: str) -> float:
    return DERIVATIVES[name][0] * params[f"scale.{name}"]


def forces_moments(x, u, params: Mapping[str, float], cfg: Configuration, adot=0.0):
    """Body forces (lbf) and moments about the CG (ft lbf) for state x (LIN_STATE_NAMES order)
    and effective surface positions / throttle u (normalized), as casadi expressions."""
    g, th = AIRFRAME.geometry, AIRFRAME.thrust
    uu, vv, ww, p, q, r = x[0], x[1], x[2], x[3], x[4], x[5]
    da, de, dr, dt = u[0] * _MAX_RAD["aileron"], u[1] * _MAX_RAD["elevator"], u[2] * _MAX_RAD["rudder"], u[3]
    V = ca.sqrt(uu * uu + vv * vv + ww * ww)
    alpha = ca.atan2(ww, uu)
    beta = ca.asin(vv / V)
    qbar = 0.5 * cfg.rho_slug_ft3 * V * V
    S, b, c = g.wing_area_ft2, g.span_ft, g.chord_ft
    ci2, bi2 = c / (2 * V), b / (2 * V)
    mach = V / cfg.sound_fps
    k = params

    e1 = ca.exp(-STALL_BLEND_M * (alpha - STALL_ALPHA0_RAD))
    e2 = ca.exp(STALL_BLEND_M * (alpha + STALL_ALPHA0_RAD))
    sigma = (1 + e1 + e2) / ((1 + e1) * (1 + e2))
    cl_att = (_coef(k, "CL0") + _coef(k, "CLalpha") * alpha + _coef(k, "CLq") * q * ci2
              + _coef(k, "CLadot") * adot * ci2 + _coef(k, "CLde") * de)
    CL = (1 - sigma) * cl_att + sigma * 2 * ca.fabs(ca.sin(alpha)) * ca.sin(alpha) * ca.cos(alpha)
    CD = (_coef(k, "CD0") + _coef(k, "CDi") * CL * CL + _coef(k, "CDmach") * mach * mach
          + _coef(k, "CDbeta") * beta * beta + _coef(k, "CDde") * de * de + _coef(k, "CDgear") * k["gear"]
          + sigma * 2 * ca.sin(alpha) ** 2)
    CY = _coef(k, "CYb") * beta + _coef(k, "CYp") * p * bi2 + _coef(k, "CYr") * r * bi2 + _coef(k, "CYdr") * dr
    Cl = (_coef(k, "Cl0") + k["bias.Cl0"] + _coef(k, "Clb") * beta + _coef(k, "Clp") * p * bi2
          + _coef(k, "Clr") * r * bi2 + _coef(k, "Clda") * da + _coef(k, "Cldr") * dr)
    Cm = (_coef(k, "Cm0") + k["bias.Cm0"] + _coef(k, "Cmalpha") * alpha + _coef(k, "Cmq") * q * ci2
          + _coef(k, "Cmadot") * adot * ci2 + _coef(k, "Cmde") * de)
    Cn = (_coef(k, "Cn0") + k["bias.Cn0"] + _coef(k, "Cna") * alpha + _coef(k, "Cnb") * beta
          + _coef(k, "Cnp") * p * bi2 + _coef(k, "Cnr") * r * bi2 + _coef(k, "Cnda") * da + _coef(k, "Cndr") * dr)

    # wind axes (-D, Y, -L) -> body (JSBSim's Tw2b)
    fw = ca.vertcat(-qbar * S * CD, qbar * S * CY, -qbar * S * CL)
    sa, caa, sb, cb = ca.sin(alpha), ca.cos(alpha), ca.sin(beta), ca.cos(beta)
    tw2b = ca.vertcat(
        ca.horzcat(caa * cb, -caa * sb, -sa),
        ca.horzcat(sb, cb, 0),
        ca.horzcat(sa * cb, -sa * sb, caa),
    )
    thrust = (dt * th.max_thrust_sl_lbs * (cfg.rho_slug_ft3 / RHO_SL_SLUG_FT3) ** th.density_lapse
              * parameters.thrust_factor(params))
    f_body = tw2b @ fw + ca.vertcat(thrust, 0, 0)
    m_rp = ca.vertcat(qbar * S * b * Cl, qbar * S * c * Cm, qbar * S * b * Cn)
    # aero reference point and thrust line at the nominal CG; arm from the actual CG, body axes (ft)
    arm = ca.vertcat(-(g.cg_x_in - cfg.cg_in[0]) / 12.0, (g.cg_y_in - cfg.cg_in[1]) / 12.0,
                     -(g.cg_z_in - cfg.cg_in[2]) / 12.0)
    m_cg = m_rp + ca.cross(arm, f_body)
    return f_body, m_cg


def dynamics(x, u, params: Mapping[str, float], cfg: Configuration):
    """xdot of the flat-Earth 6-DoF rigid body, with the alpha-dot terms solved exactly."""

    def rates(adot):
        f, m = forces_moments(x, u, params, cfg, adot)
        uu, vv, ww, p, q, r, phi, theta = x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]
        psi = x[8]
        # JSBSim integrates over a rotating Earth. At the equator (where the simulator starts) the
        # centrifugal term (0.11 ft/s^2) and the Coriolis term of the eastward speed (up to 0.05 ft/s^2)
        # both act along the local vertical: fold them into an effective gravity.
        sph, cph, sth, cth, sps, cps = ca.sin(phi), ca.cos(phi), ca.sin(theta), ca.cos(theta), ca.sin(psi), ca.cos(psi)
        v_east = (uu * cth * sps + vv * (sph * sth * sps + cph * cps) + ww * (cph * sth * sps - sph * cps))
        grav = cfg.gravity_ft_s2 - EARTH_RATE_RAD_S**2 * cfg.radius_ft - 2.0 * EARTH_RATE_RAD_S * v_east
        mass = cfg.mass_slug
        ixx, iyy, izz, ixz = cfg.inertia
        gam = ixx * izz - ixz * ixz
        udot = f[0] / mass - grav * ca.sin(theta) + r * vv - q * ww
        vdot = f[1] / mass + grav * ca.cos(theta) * ca.sin(phi) + p * ww - r * uu
        wdot = f[2] / mass + grav * ca.cos(theta) * ca.cos(phi) + q * uu - p * vv
        L, M, N = m[0], m[1], m[2]
        pdot = (izz * L + ixz * N - (ixz * (iyy - ixx - izz) * p + (ixz * ixz + izz * (izz - iyy)) * r) * q) / gam
        qdot = (M - (ixx - izz) * p * r - ixz * (p * p - r * r)) / iyy
        rdot = (ixz * L + ixx * N + (ixz * (iyy - ixx - izz) * r + (ixz * ixz + ixx * (ixx - iyy)) * p) * q) / gam
        phidot = p + ca.tan(theta) * (q * ca.sin(phi) + r * ca.cos(phi))
        thetadot = q * ca.cos(phi) - r * ca.sin(phi)
        psidot = (q * ca.sin(phi) + r * ca.cos(phi)) / ca.cos(theta)
        hdot = uu * ca.sin(theta) - vv * ca.sin(phi) * ca.cos(theta) - ww * ca.cos(phi) * ca.cos(theta)
        return ca.vertcat(udot, vdot, wdot, pdot, qdot, rdot, phidot, thetadot, psidot, hdot)

    # xdot is affine in alphadot: xdot = f0 + g1 * adot, and adot = (u wdot - w udot) / (u^2 + w^2)
    f0 = rates(0.0)
    g1 = rates(1.0) - f0
    uu, ww = x[0], x[2]
    h = lambda xd: (uu * xd[2] - ww * xd[0]) / (uu * uu + ww * ww)  # noqa: E731
    adot = h(f0) / (1 - h(g1))
    return f0 + g1 * adot


def _state_from_unknowns(z, h_ft: float, vt_fps: float, psi_rad: float):
    alpha, beta, phi, theta = z[0], z[1], z[2], z[3]
    return ca.vertcat(
        vt_fps * ca.cos(alpha) * ca.cos(beta), vt_fps * ca.sin(beta), vt_fps * ca.sin(alpha) * ca.cos(beta),
        0, 0, 0, phi, theta, psi_rad, h_ft,
    )


def held_position(params: Mapping[str, float], surface: str):
    """Where a surface no command moves sits in steady flight: at its jam, or at the stop of its
    runaway; None for a commanded surface. A floating surface is not modelled here (its position
    follows the flow): a trim with one fails its JSBSim check."""
    if params[f"{surface}.jam"] > 0.5:
        return params[f"{surface}.jam_norm"]
    if params[f"{surface}.runaway"] > 0.5:
        return params[f"{surface}.runaway_norm"]
    return None


def effective_controls(cmd, params: Mapping[str, float]):
    """Surface positions the airframe sees for commands ``cmd``: jams and runaways replace, limits
    clip (the clip is applied through the NLP bounds, so only held surfaces appear here)."""
    out = []
    for i, s in enumerate(("aileron", "elevator", "rudder")):
        held = held_position(params, s)
        out.append(cmd[i] if held is None else held)
    out.append(cmd[3])
    return ca.vertcat(*out)


# ------------------------------------------------------------------------------------- result


@dataclass
class TrimResult:
    scenario: str
    h_ft: float
    vt_fps: float
    state: InitialState
    controls: Controls
    alpha_rad: float
    beta_rad: float
    residuals: dict[str, float]
    hdot_fps: float
    A: np.ndarray
    B: np.ndarray
    params: dict[str, float] = field(repr=False, default_factory=dict)
    polish_iterations: int = 0

    def to_json(self, with_matrices: bool = True) -> dict:
        d = {
            "scenario": self.scenario,
            "h_ft": self.h_ft,
            "vt_fps": self.vt_fps,
            "controls": self.controls.as_dict(),
            "state": self.state.as_dict() | {"alpha_rad": self.alpha_rad, "beta_rad": self.beta_rad},
            "residuals": dict(self.residuals),
            "hdot_fps": self.hdot_fps,
            "polish_iterations": self.polish_iterations,
        }
        if with_matrices:
            d["linearization"] = {
                "state_names": list(LIN_STATE_NAMES),
                "input_names": list(LIN_INPUT_NAMES),
                "A": self.A.tolist(),
                "B": self.B.tolist(),
            }
        return d


# ----------------------------------------------------------------------------------- solving


def _bounds(params: Mapping[str, float]) -> tuple[list[float], list[float]]:
    jammed = any(held_position(params, s) is not None for s in ("aileron", "rudder"))
    b = _BOUNDS | (_JAMMED_BOUNDS if jammed else {})
    lo = [b[n][0] for n in _UNKNOWNS[:4]]
    hi = [b[n][1] for n in _UNKNOWNS[:4]]
    for s in ("elevator", "aileron", "rudder"):
        lo.append(params[f"{s}.min_norm"])
        hi.append(params[f"{s}.max_norm"])
    lo.append(0.0)
    hi.append(1.0)
    return lo, hi


def _residual_scale() -> np.ndarray:
    """Residuals in units of their tolerances (rad/s^2 -> deg/s^2 for the angular ones)."""
    tol = np.array(list(TOLERANCES.values()))
    conv = np.array([1, 1, 1, 180 / math.pi, 180 / math.pi, 180 / math.pi])
    return conv / tol


def jsbsim_residuals(sim: Simulator, state: InitialState, controls: Controls,
                     params: Mapping[str, float]) -> tuple[dict[str, float], float]:
    """Initialize JSBSim at the point and read its accelerations (the verification)."""
    sim.initialize(state, controls, params)
    r = {
        "udot_ft_s2": sim.get(P.UDOT_FT_S2),
        "vdot_ft_s2": sim.get(P.VDOT_FT_S2),
        "wdot_ft_s2": sim.get(P.WDOT_FT_S2),
        "pdot_deg_s2": math.degrees(sim.get(P.PDOT_RAD_S2)),
        "qdot_deg_s2": math.degrees(sim.get(P.QDOT_RAD_S2)),
        "rdot_deg_s2": math.degrees(sim.get(P.RDOT_RAD_S2)),
    }
    return r, sim.get(P.HDOT_FPS)


def _unpack(z: np.ndarray, h_ft: float, vt_fps: float, psi_rad: float,
            params: Mapping[str, float]) -> tuple[InitialState, Controls]:
    alpha, beta, phi, theta, de, da, dr, dt = (float(v) for v in z)
    held = {s: held_position(params, s) for s in ("aileron", "elevator", "rudder")}
    dr = dr if held["rudder"] is None else held["rudder"]
    da = da if held["aileron"] is None else held["aileron"]
    de = de if held["elevator"] is None else held["elevator"]
    st = InitialState(
        h_ft=h_ft, u_fps=vt_fps * math.cos(alpha) * math.cos(beta), v_fps=vt_fps * math.sin(beta),
        w_fps=vt_fps * math.sin(alpha) * math.cos(beta), phi_rad=phi, theta_rad=theta, psi_rad=psi_rad,
    )
    return st, Controls(aileron=da, elevator=de, rudder=dr, throttle=dt)


def _describe_saturation(z: np.ndarray, lo: list[float], hi: list[float], residual: np.ndarray) -> str:
    names = {"alpha_rad": "angle of attack", "beta_rad": "sideslip", "phi_rad": "bank angle",
             "theta_rad": "pitch angle", "elevator": "elevator", "aileron": "aileron",
             "rudder": "rudder", "throttle": "throttle"}
    sat = []
    for n, v, a, b in zip(_UNKNOWNS, z, lo, hi, strict=True):
        span = b - a
        if span <= 0:
            continue
        if v <= a + 1e-3 * span:
            sat.append(f"{names[n]} at its lower bound {a:.4g}")
        elif v >= b - 1e-3 * span:
            sat.append(f"{names[n]} at its upper bound {b:.4g}")
    worst = ["udot", "vdot", "wdot", "pdot", "qdot", "rdot", "hdot"][int(np.argmax(np.abs(residual)))]
    what = "; ".join(sat) if sat else "no bound active (no stationary point in reach)"
    return f"{what}; largest remaining imbalance: {worst}"


# ------------------------------------------------------------------ the trim problem, built once

_STRUCTURAL = (*(f"{s}.{k}" for k in ("jam", "runaway") for s in ("aileron", "elevator", "rudder")), "engine.out")
"""Parameters that change the problem's structure (a jammed or run-away surface's command is replaced
by its position, an engine out removes the thrust): one problem per combination. Every other
parameter, the configuration read from JSBSim and the trim point (h, V_T, psi) are numeric inputs of
the built problem."""
_SYMBOLIC = tuple(n for n in parameters.PARAMETER_NAMES if n not in _STRUCTURAL)
_OPTS = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-12, "ipopt.max_iter": 500}


@dataclass(frozen=True)
class _Problem:
    """The trim NLPs and the linearization of one structure, as casadi Functions of a parameter vector."""

    feasibility: ca.Function
    balance: ca.Function
    residual: ca.Function
    jacobians: ca.Function


def _parameter_vector(full: Mapping[str, float], cfg: Configuration, h_ft: float, vt_fps: float,
                      psi_rad: float) -> np.ndarray:
    return np.array([full[n] for n in _SYMBOLIC] + cfg.as_vector() + [h_ft, vt_fps, psi_rad], dtype=float)


_PROBLEMS: dict[tuple[bool, ...], _Problem] = {}


def _problem(full: Mapping[str, float]) -> _Problem:
    """The problem for ``full``'s structure, built on first use in this process and kept."""
    key = tuple(full[n] > 0.5 for n in _STRUCTURAL)
    if key in _PROBLEMS:
        return _PROBLEMS[key]
    n_sym = len(_SYMBOLIC)
    p = ca.SX.sym("p", n_sym + Configuration.size() + 3)
    params = {n: p[i] for i, n in enumerate(_SYMBOLIC)}
    params |= {n: (1.0 if jammed else 0.0) for n, jammed in zip(_STRUCTURAL, key, strict=True)}
    cfg = Configuration.from_vector([p[n_sym + i] for i in range(Configuration.size())])
    h, vt, psi = p[-3], p[-2], p[-1]

    z = ca.SX.sym("z", len(_UNKNOWNS))
    xdot = dynamics(_state_from_unknowns(z, h, vt, psi), effective_controls(ca.vertcat(z[5], z[4], z[6], z[7]),
                                                                            params), params, cfg)
    scale = np.concatenate([_residual_scale(), [1.0 / HDOT_TOL_FPS]])
    res = ca.vertcat(xdot[0:6], xdot[9]) * ca.DM(scale)
    # stage 1: least residual inside the bounds (with a faint preference for no sideslip and bank)
    f1 = ca.sumsqr(res) + 1e-6 * (z[1] ** 2 + z[2] ** 2)
    # stage 2: exact balance, least sideslip, bank and lateral control
    f2 = ca.sumsqr(ca.vertcat(z[1], z[2])) + 1e-3 * (z[5] ** 2 + z[6] ** 2)
    x, u = ca.SX.sym("x", 10), ca.SX.sym("u", 4)
    xd = dynamics(x, u, params, cfg)
    prob = _Problem(
        feasibility=ca.nlpsol("trim_feas", "ipopt", {"x": z, "p": p, "f": f1}, _OPTS),
        balance=ca.nlpsol("trim", "ipopt", {"x": z, "p": p, "f": f2, "g": res}, _OPTS),
        residual=ca.Function("r", [z, p], [res]),
        jacobians=ca.Function("linearization", [x, u, p], [ca.jacobian(xd, x), ca.jacobian(xd, u)]),
    )
    _PROBLEMS[key] = prob
    return prob


_CONFIGURATIONS: dict[tuple[float, ...], Configuration] = {}
_CONFIGURATIONS_KEPT = 64


def _configuration(full: Mapping[str, float], h_ft: float) -> Configuration:
    """JSBSim's configuration for the airframe ``full`` at altitude ``h_ft``, read from a fresh JSBSim
    and kept per process (the teacher's retries of a failed trim ask again at the same altitude).

    Its mass properties follow the parameters, its atmosphere and gravity the altitude; none of it
    depends on the airspeed, heading or attitude of the initial state (tests/plant/test_trim.py)."""
    key = (float(h_ft), *(full[n] for n in parameters.PARAMETER_NAMES))
    cfg = _CONFIGURATIONS.get(key)
    if cfg is None:
        with Simulator() as sim:
            sim.initialize(InitialState(h_ft=h_ft, u_fps=CONFIGURATION_U_FPS), Controls(), full)
            cfg = read_configuration(sim)
        if len(_CONFIGURATIONS) >= _CONFIGURATIONS_KEPT:
            _CONFIGURATIONS.pop(next(iter(_CONFIGURATIONS)))
        _CONFIGURATIONS[key] = cfg
    return cfg


CONFIGURATION_U_FPS = 300.0
"""Airspeed of the JSBSim state the configuration is read at (any flyable value reads the same)."""


def trim(
    h_ft: float,
    vt_fps: float,
    scenario: str = "nominal",
    params: Mapping[str, float] | None = None,
    psi_rad: float = 0.0,
    check_envelope: bool = True,
    polish: bool = True,
) -> TrimResult:
    """Trim the FT-UAV at (h, V_T) in ``scenario`` (applied on ``params``, e.g. a randomized
    airframe) and linearize there. Raises TrimError if no trim exists, EnvelopeError outside the
    envelope."""
    if check_envelope:
        check_flight_condition(h_ft, vt_fps)
    elif not (math.isfinite(h_ft) and math.isfinite(vt_fps)) or vt_fps <= 50 or h_ft < 0:
        raise InvalidValueError(f"trim point h={h_ft!r} ft, V_T={vt_fps!r} ft/s is not a flyable condition")
    if not math.isfinite(psi_rad):
        raise InvalidValueError(f"heading psi_rad = {psi_rad!r} is not finite")
    full = parameters.validate(parameters.compose(parameters.validate(params or {}),
                                                  get_scenario(scenario).parameters))

    cfg = _configuration(full, h_ft)
    with Simulator() as sim:  # every JSBSim check below initializes it afresh
        prob = _problem(full)
        pv = _parameter_vector(full, cfg, h_ft, vt_fps, psi_rad)
        lo, hi = _bounds(full)
        z0 = np.array([0.02, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.5])
        z0 = np.clip(z0, lo, hi)

        sol1 = prob.feasibility(x0=z0, lbx=lo, ubx=hi, p=pv)
        z1 = np.array(sol1["x"]).ravel()
        r1 = np.array(prob.residual(z1, pv)).ravel()
        if np.max(np.abs(r1)) > 0.5:
            raise TrimError(
                f"no trim for scenario {scenario!r} at h={h_ft:g} ft, V_T={vt_fps:g} ft/s: "
                f"{_describe_saturation(z1, lo, hi, r1)}"
            )
        sol2 = prob.balance(x0=z1, lbx=lo, ubx=hi, lbg=-1e-6, ubg=1e-6, p=pv)
        z2 = np.array(sol2["x"]).ravel()
        if not prob.balance.stats()["success"]:
            z2 = z1

        iters = 0
        if polish:
            z2, iters = _polish(sim, z2, lo, hi, h_ft, vt_fps, psi_rad, full)
        st, ctl = _unpack(z2, h_ft, vt_fps, psi_rad, full)
        residuals, hdot = jsbsim_residuals(sim, st, ctl, full)

    bad = {k: v for k, v in residuals.items() if abs(v) > TOLERANCES[k]}
    if bad or abs(hdot) > HDOT_TOL_FPS:
        raise TrimError(
            f"trim for scenario {scenario!r} at h={h_ft:g} ft, V_T={vt_fps:g} ft/s does not verify in JSBSim: "
            f"residuals {bad or {}} hdot {hdot:.3g} ft/s; "
            f"{_describe_saturation(z2, lo, hi, _normalized(residuals, hdot))}"
        )
    A, B = linearize(st, ctl, full, cfg)
    return TrimResult(scenario, h_ft, vt_fps, st, ctl, float(z2[0]), float(z2[1]), residuals, hdot, A, B,
                      full, iters)


def _normalized(residuals: Mapping[str, float], hdot: float) -> np.ndarray:
    return np.array([*(residuals[k] / TOLERANCES[k] for k in TOLERANCES), hdot / HDOT_TOL_FPS])


def _polish(sim, z, lo, hi, h_ft, vt_fps, psi_rad, params, max_iter: int = 6):
    """Gauss-Newton on JSBSim's own accelerations, finite-difference Jacobian, min-norm steps."""
    free = [i for i, (a, b) in enumerate(zip(lo, hi, strict=True)) if b - a > 1e-9]
    jam_index = {"elevator": 4, "aileron": 5, "rudder": 6}
    free = [i for i in free if not any(held_position(params, s) is not None and i == j for s, j in jam_index.items())]

    def f(zz):
        st, ctl = _unpack(zz, h_ft, vt_fps, psi_rad, params)
        r, hd = jsbsim_residuals(sim, st, ctl, params)
        return np.array(list(r.values()) + [hd])

    inv_tol = 1.0 / np.array([*TOLERANCES.values(), HDOT_TOL_FPS])  # JSBSim residuals are in deg/s^2
    r = f(z) * inv_tol
    it = 0
    for it in range(1, max_iter + 1):
        if np.max(np.abs(r)) < 0.1:  # a tenth of every tolerance
            return z, it - 1
        J = np.zeros((len(r), len(free)))
        for k, i in enumerate(free):
            dz = np.zeros_like(z)
            dz[i] = 1e-6
            J[:, k] = (f(z + dz) * inv_tol - r) / 1e-6
        step, *_ = np.linalg.lstsq(J, -r, rcond=None)
        zn = z.copy()
        zn[free] += step
        zn = np.clip(zn, lo, hi)
        rn = f(zn) * inv_tol
        if np.linalg.norm(rn) >= np.linalg.norm(r):
            break
        z, r = zn, rn
    return z, it


def linearize(state: InitialState, controls: Controls, params: Mapping[str, float],
              cfg: Configuration) -> tuple[np.ndarray, np.ndarray]:
    """A = d xdot / dx, B = d xdot / du of the casadi model at the point (LIN_* order).
    u are the effective surface positions and throttle (actuator dynamics not included)."""
    full = parameters.validate(params)
    s = state
    x0 = [s.u_fps, s.v_fps, s.w_fps, s.p_rad_s, s.q_rad_s, s.r_rad_s, s.phi_rad, s.theta_rad, s.psi_rad, s.h_ft]
    A, B = _problem(full).jacobians(x0, controls.as_array(), _parameter_vector(full, cfg, s.h_ft, 0.0, s.psi_rad))
    return np.array(A), np.array(B)


def model_xdot(state: InitialState, controls: Controls, params: Mapping[str, float],
               cfg: Configuration) -> np.ndarray:
    """xdot of the casadi model (for tests and the teacher's prediction)."""
    x = ca.SX.sym("x", 10)
    u = ca.SX.sym("u", 4)
    fn = ca.Function("f", [x, u], [dynamics(x, u, params, cfg)])
    s = state
    x0 = [s.u_fps, s.v_fps, s.w_fps, s.p_rad_s, s.q_rad_s, s.r_rad_s, s.phi_rad, s.theta_rad, s.psi_rad, s.h_ft]
    return np.array(fn(x0, controls.as_array())).ravel()
