"""The paper's "industry FCS": a cascaded-PID autopilot in the style of common UAV autopilots.

Loops (outer -> inner):
  altitude error -> climb-rate command -> pitch command -> elevator (pitch attitude + q damping)
  heading error  -> bank command -> aileron (roll attitude + p damping)
  airspeed error -> throttle (PI)
  yaw damper: washed-out yaw rate -> rudder
Sensors are low-pass filtered first (the paper's 2 % multiplicative noise is large on altitude).

Gains: successive loop closure (Beard and McLain, *Small Unmanned Aircraft*, 2012, ch. 6) on the
casadi linearization of the nominal airframe at the design point h = 14,000 ft, V_T = 310 ft/s
(the envelope centre). Each inner loop gets a natural frequency from its actuator authority,
each outer loop a bandwidth a factor W below it. The same gains fly every scenario: the FCS is
never tuned per fault (the paper's baseline).

Two additions serve the FCS with an RL gain scheduler (the paper's "FCS+RL", training/rl_env.py):
``GAIN_LOOPS`` groups the gains by loop and ``scaled_gains`` multiplies each loop's gains by one factor;
``TrimSchedule`` engages the FCS where the trim is not known (inside a controller FMU, which reads only
the 19 controller inputs): the nominal airframe's trim as a cubic in altitude and airspeed, fitted to
casadi trims over the envelope, read at the first measured altitude and airspeed.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from plant.aircraft_data import SURFACES
from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
from plant.errors import InvalidValueError
from plant.observation import wrap_pi
from plant.signals import ACTION_HIGH, ACTION_LOW, CONTROL_PERIOD_S, CONTROLLER_INPUT_NAMES

_I = {n: i for i, n in enumerate(CONTROLLER_INPUT_NAMES)}
G_FT_S2 = 32.174
DESIGN_POINT = (14000.0, 310.0)
_MAX_RAD = {s.name: math.radians(s.max_deflection_deg) for s in SURFACES}


@dataclass(frozen=True)
class FcsGains:
    """Loop gains. Surfaces in normalized command units; angles rad; rates rad/s."""

    k_p_phi: float
    k_d_phi: float
    k_p_psi: float
    k_i_psi: float
    k_p_theta: float
    k_d_theta: float
    k_p_h: float
    k_i_h: float
    k_p_v: float
    k_i_v: float
    k_r: float
    k_i_phi: float = 0.0
    max_bank_rad: float = math.radians(30.0)
    max_pitch_rad: float = math.radians(15.0)
    max_climb_fps: float = 30.0
    washout_tau_s: float = 1.0
    filter_tau_s: float = 0.5
    """sensor low-pass time constant for altitude, airspeed and heading"""
    design_point: tuple[float, float] = DESIGN_POINT


def design_gains(A: np.ndarray, B: np.ndarray, vt_fps: float, zeta: float = 0.8) -> FcsGains:
    """Successive loop closure on the linear model (LIN_STATE_NAMES / LIN_INPUT_NAMES order)."""
    # roll: phi'' = -a1 phi' + a2 da (da normalized); saturate aileron at 60 % for a 30 deg error
    a_phi1, a_phi2 = -A[3, 3], B[3, 0]
    k_p_phi = 0.6 / math.radians(30.0) * np.sign(a_phi2)
    w_phi = math.sqrt(abs(a_phi2 * k_p_phi))
    k_d_phi = max((2 * zeta * w_phi - a_phi1) / a_phi2, 0.0)  # the airframe's own roll damping may suffice
    # heading from bank, bandwidth W = 20 below roll (W = 10 left a bank-to-bank limit cycle: the
    # bank command saturated for 4 deg of heading error)
    w_psi = w_phi / 20.0
    k_p_psi = 2 * zeta * w_psi * vt_fps / G_FT_S2
    k_i_psi = w_psi**2 * vt_fps / G_FT_S2 * 0.1
    # pitch: theta'' = -a1 theta' - a2 theta + a3 de; elevator at 50 % for a 10 deg error
    a_th1 = -A[4, 4]
    a_th2 = -A[4, 2] * vt_fps  # M_alpha from M_w
    a_th3 = B[4, 1]
    k_p_theta = 0.5 / math.radians(10.0) * np.sign(a_th3)
    w_th = math.sqrt(abs(a_th2 + k_p_theta * a_th3))
    k_d_theta = (2 * zeta * w_th - a_th1) / a_th3
    k_dc = k_p_theta * a_th3 / (a_th2 + k_p_theta * a_th3)
    # climb rate from pitch (hdot = V theta), bandwidth W = 10 below pitch; altitude -> climb rate
    w_h = w_th / 10.0
    k_p_h = w_h / 3.0  # altitude loop a factor 3 below the climb-rate loop: hdot_cmd = k_p_h e_h
    k_i_h = 2 * zeta * w_h / (k_dc * vt_fps)  # climb-rate error -> pitch, integral form below
    # airspeed: u' = -a1 u + a2 dT
    a_v1, a_v2 = -A[0, 0], B[0, 3]
    w_v = 0.5
    k_p_v = (2 * zeta * w_v - a_v1) / a_v2
    k_i_v = w_v**2 / a_v2
    # yaw damper: rudder against washed-out yaw rate, Dutch-roll damping target
    k_r = 0.5 / math.radians(20.0)  # 50 % rudder for 20 deg/s of yaw-rate transient
    # roll-attitude integrator (as in PX4's rate loops): removes the steady bank error left by a roll
    # moment bias, with its zero a decade below the roll loop
    k_i_phi = k_p_phi * w_phi / 10.0
    return FcsGains(k_p_phi, k_d_phi, k_p_psi, k_i_psi, k_p_theta, k_d_theta, k_p_h, k_i_h, k_p_v, k_i_v, k_r,
                    k_i_phi)


@functools.lru_cache(maxsize=1)
def nominal_gains() -> FcsGains:
    from plant.trim import trim

    tp = trim(*DESIGN_POINT)
    return design_gains(tp.A, tp.B, DESIGN_POINT[1])


GAIN_LOOPS: dict[str, tuple[str, ...]] = {
    "roll": ("k_p_phi", "k_d_phi", "k_i_phi"),
    "heading": ("k_p_psi", "k_i_psi"),
    "pitch": ("k_p_theta", "k_d_theta"),
    "altitude": ("k_p_h", "k_i_h"),
    "airspeed": ("k_p_v", "k_i_v"),
    "yaw_damper": ("k_r",),
}
"""The FCS's loops and the FcsGains each one owns; a gain scheduler scales each loop by one factor, so the
ratios within a loop (its damping, its integrator zero) stay as designed."""


def scaled_gains(gains: FcsGains, scales) -> FcsGains:
    """``gains`` with every gain of loop i of GAIN_LOOPS multiplied by ``scales[i]``; limits, filters and
    the design point unchanged."""
    scales = np.asarray(scales, dtype=float).reshape(-1)
    if scales.shape != (len(GAIN_LOOPS),):
        raise InvalidValueError(f"scales: expected one per loop ({', '.join(GAIN_LOOPS)}), got shape {scales.shape}")
    return replace(gains, **{k: getattr(gains, k) * float(s)
                             for s, keys in zip(scales, GAIN_LOOPS.values(), strict=True) for k in keys})


TRIM_SCHEDULE_GRID = 6
"""trim points per axis of the envelope the schedule is fitted to (6 x 6 casadi trims, about 2 s)"""


def trim_schedule_terms(h_ft, vt_fps) -> np.ndarray:
    """The cubic's terms [..., 10]: 1, x, y, x^2, x y, y^2, x^3, x^2 y, x y^2, y^3 with x = (h - 14,000 ft) /
    10,000 ft and y = (V_T - 310 ft/s) / 50 ft/s, h and V_T clipped to the envelope first."""
    x = (np.clip(np.asarray(h_ft, dtype=float), H_MIN_FT, H_MAX_FT) - DESIGN_POINT[0]) / 10000.0
    y = (np.clip(np.asarray(vt_fps, dtype=float), VT_MIN_FPS, VT_MAX_FPS) - DESIGN_POINT[1]) / 50.0
    one = np.ones_like(x)
    return np.stack([one, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y], axis=-1)


@dataclass(frozen=True)
class TrimSchedule:
    """The nominal airframe's trim over the envelope: ``coef`` [10, 5] maps trim_schedule_terms to the
    four normalized trim commands and the trim pitch (rad). Fitted to a 6 x 6 grid of trims, it is within
    3e-4 of the casadi trim anywhere inside the envelope (tests/plant/test_fcs.py), so the FCS engages on
    it nearly as bumplessly as on the true trim of the nominal airframe."""

    coef: np.ndarray

    def at(self, h_ft: float, vt_fps: float) -> tuple[np.ndarray, float]:
        """(trim commands [4], trim pitch rad) at altitude h and airspeed V_T."""
        out = trim_schedule_terms(h_ft, vt_fps) @ self.coef
        return out[:4].copy(), float(out[4])


@functools.lru_cache(maxsize=1)
def nominal_trim_schedule() -> TrimSchedule:
    """The schedule fitted (least squares) to casadi trims of the nominal airframe on the envelope's grid."""
    from plant.trim import trim

    rows, targets = [], []
    for h in np.linspace(H_MIN_FT, H_MAX_FT, TRIM_SCHEDULE_GRID):
        for vt in np.linspace(VT_MIN_FPS, VT_MAX_FPS, TRIM_SCHEDULE_GRID):
            tp = trim(float(h), float(vt))
            rows.append(trim_schedule_terms(h, vt))
            targets.append([*tp.controls.as_array(), tp.state.theta_rad])
    coef, *_ = np.linalg.lstsq(np.array(rows), np.array(targets), rcond=None)
    return TrimSchedule(coef)


@dataclass
class FcsDebug:
    """Internal signals for plots."""

    hdot_cmd_fps: float = 0.0
    theta_cmd_rad: float = 0.0
    phi_cmd_rad: float = 0.0
    r_washout_rad_s: float = 0.0
    int_hdot: float = 0.0
    int_psi: float = 0.0
    int_v: float = 0.0
    int_phi: float = 0.0


@dataclass
class CascadedPidFcs:
    gains: FcsGains = field(default_factory=nominal_gains)
    trim: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 0.5]))
    theta_trim_rad: float = 0.0
    debug: FcsDebug = field(default_factory=FcsDebug)

    def reset(self, trim_controls: np.ndarray, theta_trim_rad: float = 0.0) -> None:
        """Engage at trim: the integrators start so the first command equals the trim."""
        self.trim = np.asarray(trim_controls, dtype=float).copy()
        self.theta_trim_rad = float(theta_trim_rad)
        self.debug = FcsDebug()
        self._filt: np.ndarray | None = None
        self._r_lp = 0.0
        self._last = self.trim.copy()

    def update(self, dt_s: float, inputs: np.ndarray) -> np.ndarray:
        """One step on the 19 controller inputs; returns the four normalized commands."""
        g, d = self.gains, self.debug
        x = np.asarray(inputs, dtype=float)
        if not np.all(np.isfinite(x)):
            return self._last.copy()  # hold the last command on a sensor fault
        # low-pass the slow, noisy channels: h, psi (as sin/cos), vt, hdot
        hdot = (x[_I["u_fps"]] * math.sin(x[_I["theta_rad"]])
                - x[_I["v_fps"]] * math.sin(x[_I["phi_rad"]]) * math.cos(x[_I["theta_rad"]])
                - x[_I["w_fps"]] * math.cos(x[_I["phi_rad"]]) * math.cos(x[_I["theta_rad"]]))
        raw = np.array([x[_I["h_ft"]], math.cos(x[_I["psi_rad"]]), math.sin(x[_I["psi_rad"]]),
                        x[_I["vt_fps"]], hdot])
        if getattr(self, "_filt", None) is None:
            self._filt = raw
        a = dt_s / (g.filter_tau_s + dt_s)
        self._filt = self._filt + a * (raw - self._filt)
        h, cpsi, spsi, vt, hdot_f = self._filt
        psi = math.atan2(spsi, cpsi)

        # longitudinal: altitude -> climb rate -> pitch -> elevator
        e_h = x[_I["h_ref_ft"]] - h
        d.hdot_cmd_fps = float(np.clip(g.k_p_h * e_h, -g.max_climb_fps, g.max_climb_fps))
        e_hdot = d.hdot_cmd_fps - hdot_f
        d.int_hdot = float(np.clip(d.int_hdot + e_hdot * dt_s, -200.0, 200.0))
        vt_ref = x[_I["vt_ref_fps"]]
        d.theta_cmd_rad = float(np.clip(self.theta_trim_rad + e_hdot / max(vt_ref, 100.0)
                                        + g.k_i_h * d.int_hdot, -g.max_pitch_rad, g.max_pitch_rad))
        de = self.trim[1] + g.k_p_theta * (d.theta_cmd_rad - x[_I["theta_rad"]]) - g.k_d_theta * x[_I["q_rad_s"]]

        # lateral: heading -> bank -> aileron
        e_psi = float(wrap_pi(x[_I["psi_ref_rad"]] - psi))
        d.int_psi = float(np.clip(d.int_psi + e_psi * dt_s, -2.0, 2.0))
        d.phi_cmd_rad = float(np.clip(g.k_p_psi * e_psi + g.k_i_psi * d.int_psi, -g.max_bank_rad, g.max_bank_rad))
        e_phi = d.phi_cmd_rad - x[_I["phi_rad"]]
        d.int_phi = float(np.clip(d.int_phi + e_phi * dt_s, -0.5, 0.5))
        da = self.trim[0] + g.k_p_phi * e_phi + g.k_i_phi * d.int_phi - g.k_d_phi * x[_I["p_rad_s"]]

        # yaw damper on washed-out yaw rate (turn rate passes, Dutch roll is damped)
        r = x[_I["r_rad_s"]]
        self._r_lp += dt_s / (g.washout_tau_s + dt_s) * (r - self._r_lp)
        d.r_washout_rad_s = r - self._r_lp
        dr = self.trim[2] + g.k_r * d.r_washout_rad_s

        # airspeed -> throttle
        e_v = vt_ref - vt
        d.int_v = float(np.clip(d.int_v + e_v * dt_s, -100.0, 100.0))
        dt = self.trim[3] + g.k_p_v * e_v + g.k_i_v * d.int_v

        out = np.clip(np.array([da, de, dr, dt]), ACTION_LOW, ACTION_HIGH)
        self._last = out
        return out


def make_fcs(trim_controls: np.ndarray, theta_trim_rad: float) -> CascadedPidFcs:
    fcs = CascadedPidFcs()
    fcs.reset(trim_controls, theta_trim_rad)
    return fcs


def engage_on_schedule(inputs: np.ndarray, gains: FcsGains | None = None,
                       schedule: TrimSchedule | None = None) -> CascadedPidFcs:
    """The FCS engaged where the trim is not known: at the schedule's trim for the measured altitude and
    airspeed of ``inputs`` (the 19 controller inputs of its first step)."""
    controls, theta = (schedule or nominal_trim_schedule()).at(inputs[_I["h_ft"]], inputs[_I["vt_fps"]])
    fcs = CascadedPidFcs(gains or nominal_gains())
    fcs.reset(controls, theta)
    return fcs


CONTROL_DT_S = CONTROL_PERIOD_S
