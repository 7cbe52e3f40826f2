"""Observation, controller inputs and crash criteria, as pure functions of the state vector.

Data path of one step: true state -> measured signals (16, CONTROLLER_INPUTS[3:]) -> sensor noise
-> controller inputs (set-points + measured, 19) -> observation features (17, the paper's). The
student sees exactly the controller inputs; ``features`` is the same function the exported
controller graphs compute inside (training/onnx_graph.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plant.envelope import H_MIN_FT
from plant.signals import CONTROLLER_INPUT_NAMES, N_CONTROLLER_INPUTS, N_OBS, OBSERVATION_NAMES
from plant.sim import STATE_NAMES, S

MEASURED_NAMES = CONTROLLER_INPUT_NAMES[3:]
_MEASURED_IDX = np.array([S[n] for n in MEASURED_NAMES])
_PSI_IN = CONTROLLER_INPUT_NAMES.index("psi_rad")
_I = {n: i for i, n in enumerate(CONTROLLER_INPUT_NAMES)}
# observation features 3.. are measured signals, by name
_FEATURE_IDX = np.array([_I[n] for n in OBSERVATION_NAMES[3:]])


def wrap_pi(x):
    """Wrap an angle (scalar or array) to [-pi, pi)."""
    return (np.asarray(x) + np.pi) % (2.0 * np.pi) - np.pi


def lyapunov_state(h_ref_ft, psi_ref_rad, vt_ref_fps, h_ft, psi_rad, vt_fps, phi_rad, p_rad_s, q_rad_s, r_rad_s
                   ) -> np.ndarray:
    """The state of the Lyapunov function (plant.signals.LYAPUNOV_STATE_NAMES), [..., 7], from the
    set-points and the true state (scalars or arrays of one length): set-point minus state, the
    heading error wrapped to [-pi, pi), then phi, p, q, r."""
    return np.stack(np.broadcast_arrays(
        np.asarray(h_ref_ft) - h_ft, wrap_pi(np.asarray(psi_ref_rad) - psi_rad), np.asarray(vt_ref_fps) - vt_fps,
        phi_rad, p_rad_s, q_rad_s, r_rad_s), axis=-1).astype(np.float64)


def measured(state: np.ndarray) -> np.ndarray:
    """The 16 measured signals (CONTROLLER_INPUTS order after the set-points); heading wrapped."""
    m = state[_MEASURED_IDX].copy()
    m[_PSI_IN - 3] = float(wrap_pi(m[_PSI_IN - 3]))
    return m


def controller_inputs(setpoints: tuple[float, float, float], measured_signals: np.ndarray) -> np.ndarray:
    """h_ref, psi_ref, vt_ref followed by the measured signals: the 19 inputs of a controller FMU."""
    out = np.empty(N_CONTROLLER_INPUTS)
    out[:3] = setpoints
    out[3:] = measured_signals
    return out


def features(inputs: np.ndarray) -> np.ndarray:
    """The paper's 17 observation features from the 19 controller inputs (any leading shape)."""
    x = np.asarray(inputs, dtype=float)
    out = np.empty(x.shape[:-1] + (N_OBS,))
    out[..., 0] = x[..., _I["h_ref_ft"]] - x[..., _I["h_ft"]]
    out[..., 1] = wrap_pi(x[..., _I["psi_ref_rad"]] - x[..., _I["psi_rad"]])
    out[..., 2] = x[..., _I["vt_ref_fps"]] - x[..., _I["vt_fps"]]
    out[..., 3:] = x[..., _FEATURE_IDX]
    return out


@dataclass(frozen=True)
class CrashLimits:
    """Loss-of-control criteria; crossing any ends the episode with its reason recorded."""

    max_rate_rad_s: float = math.radians(200.0)
    """extreme body rate (any axis), the rate of a spin or tumble"""
    nz_min_g: float = -3.0
    nz_max_g: float = 6.0
    """load factor beyond the structural limits of a utility-category airframe (FAR 23: +4.4/-1.76,
    with a 1.5 safety factor, rounded out)"""
    h_floor_ft: float = H_MIN_FT - 1000.0
    """altitude floor: the envelope floor less 1,000 ft of allowance for transients"""
    max_alpha_rad: float = math.radians(30.0)
    """deep stall"""
    min_vt_fps: float = 120.0
    """airspeed far below stall (about 150 ft/s at the lightest weight): no longer flying"""
    max_state_abs: float = 1e6
    """divergence guard for any state component"""


def crash_reason(state: np.ndarray, limits: CrashLimits = CrashLimits()) -> str | None:
    """The first crash criterion the state meets, or None."""
    if not np.all(np.isfinite(state)):
        bad = [STATE_NAMES[i] for i in np.flatnonzero(~np.isfinite(state))]
        return f"non_finite_state: {', '.join(bad)}"
    if np.max(np.abs(state)) > limits.max_state_abs:
        return f"diverging_state: {STATE_NAMES[int(np.argmax(np.abs(state)))]}"
    for ax in ("p_rad_s", "q_rad_s", "r_rad_s"):
        if abs(state[S[ax]]) > limits.max_rate_rad_s:
            return f"extreme_rate: |{ax}| = {abs(state[S[ax]]):.3g} rad/s"
    nz = state[S["nz_g"]]
    if not limits.nz_min_g <= nz <= limits.nz_max_g:
        return f"extreme_load_factor: nz = {nz:.3g} g"
    if state[S["h_ft"]] < limits.h_floor_ft:
        return f"altitude_floor: h = {state[S['h_ft']]:.0f} ft < {limits.h_floor_ft:.0f} ft"
    if abs(state[S["alpha_rad"]]) > limits.max_alpha_rad:
        return f"stall: |alpha| = {math.degrees(abs(state[S['alpha_rad']])):.1f} deg"
    if state[S["vt_fps"]] < limits.min_vt_fps:
        return f"airspeed_floor: vt = {state[S['vt_fps']]:.0f} ft/s"
    return None
