"""The cascaded-PID FCS of plant/fcs.py as ONNX nodes, so that it flies inside a controller FMU.

The FCS+RL controller (training/rl_graph.py) is one step model: the gain-scheduling policy and this
FCS in one graph, the FCS's filters and integrators in the step model's state. It is therefore one
native FMU like every other controller, with no campaign-side FCS to keep in step with it; the
alternative, an FMU that outputs gains for a campaign-side FCS, would fly only in this project's
master. ``fcs_step_onnx`` is the FCS alone (every loop at scale 1) in the same contract.

An FMU reads only the 19 controller inputs, never the episode's trim, so the graph engages the FCS
at its first step on the nominal airframe's trim schedule (plant.fcs.TrimSchedule) read at the
measured altitude and airspeed, as ``plant.fcs.engage_on_schedule`` does in numpy. The arithmetic
is CascadedPidFcs.update's, line for line, in float32; a non-finite input never reaches the graph
(the FMU holds its command and state, as CascadedPidFcs does).

FCS state (FCS_STATE_NAMES, 18 floats, zeros before the first step):
    [engaged, trim aileron, elevator, rudder, throttle, trim pitch, anchor h, anchor V_T,
     filtered h - anchor h, cos psi, sin psi, V_T - anchor V_T, hdot, low-passed r,
     int hdot, int psi, int phi, int V_T]
Altitude and airspeed are filtered as offsets from their first measured values (the anchors): a
float32 altitude near 10,000 ft moves in steps of 0.001 ft, and stored as such it left the altitude
integrator 8e-4 ft from CascadedPidFcs's float64 after 100 s (1.4e-5 of elevator); offsets of a few
hundred feet keep it to 1e-6. The arithmetic is the same function of the inputs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
from plant.fcs import DESIGN_POINT, GAIN_LOOPS, FcsGains, TrimSchedule
from plant.signals import ACTION_HIGH, ACTION_LOW, CONTROL_PERIOD_S, CONTROLLER_INPUT_NAMES, N_ACTION
from training.onnx_graph import GraphBuilder, controller_model

FCS_STATE_NAMES: tuple[str, ...] = (
    "engaged", "trim_aileron", "trim_elevator", "trim_rudder", "trim_throttle", "trim_theta_rad",
    "anchor_h_ft", "anchor_vt_fps",
    "filt_dh_ft", "filt_cos_psi", "filt_sin_psi", "filt_dvt_fps", "filt_hdot_fps", "r_lowpass_rad_s",
    "int_hdot_ft", "int_psi_rad_s", "int_phi_rad_s", "int_vt_ft",
)
N_FCS_STATE = len(FCS_STATE_NAMES)
_S = {n: i for i, n in enumerate(FCS_STATE_NAMES)}
_I = {n: i for i, n in enumerate(CONTROLLER_INPUT_NAMES)}
_LOOP = {k: i for i, keys in enumerate(GAIN_LOOPS.values()) for k in keys}
"""gain name -> its loop's index in GAIN_LOOPS (and in the scales tensor)"""
INTEGRATOR_LIMITS = {"int_hdot_ft": 200.0, "int_psi_rad_s": 2.0, "int_phi_rad_s": 0.5, "int_vt_ft": 100.0}
"""plant/fcs.py CascadedPidFcs.update's integrator clips"""


class _Fcs:
    """Node helpers over one GraphBuilder: scalars, columns, clips and the scaled gains."""

    def __init__(self, g: GraphBuilder, gains: FcsGains, scales: str | None):
        self.g, self.gains, self.scales = g, gains, scales

    def k(self, value: float) -> str:
        return self.g.const(np.float32(value), "k")

    def col(self, x: str, i: int) -> str:
        return self.g.slice(x, i, i + 1, 1)  # (1, 1)

    def clip(self, x: str, lo: float, hi: float) -> str:
        return self.g.op("Min", [self.g.op("Max", [x, self.k(lo)]), self.k(hi)], "clip")  # np.clip(x, lo, hi)

    def gain(self, name: str) -> str:
        """The gain ``name`` times its loop's scale (a constant when there is no scheduler)."""
        k = self.k(getattr(self.gains, name))
        return k if self.scales is None else self.g.op("Mul", [k, self.col(self.scales, _LOOP[name])], name)

    def mul(self, *xs: str) -> str:
        out = xs[0]
        for x in xs[1:]:
            out = self.g.op("Mul", [out, x])
        return out

    def add(self, a: str, b: str) -> str:
        return self.g.op("Add", [a, b])

    def sub(self, a: str, b: str) -> str:
        return self.g.op("Sub", [a, b])

    def blend(self, engaged: str, held: str, fresh: str) -> str:
        """``held`` once engaged, ``fresh`` at the first step (engaged is exactly 0 or 1)."""
        return self.add(self.mul(engaged, held), self.mul(self.sub(self.k(1.0), engaged), fresh))

    def atan2(self, y: str, x: str) -> str:
        """atan2(y, x) in (-pi, pi] from Atan: atan(y / x), moved by +-pi where x < 0."""
        g = self.g
        t = g.op("Atan", [g.op("Div", [y, x])])
        turn = g.op("Where", [g.op("Less", [y, self.k(0.0)]), self.k(-math.pi), self.k(math.pi)])
        return g.op("Where", [g.op("Less", [x, self.k(0.0)]), self.add(t, turn), t], "atan2")


def trim_schedule_nodes(f: _Fcs, h: str, vt: str, schedule: TrimSchedule) -> str:
    """[1, 5] trim commands and pitch at the (1, 1) altitude and airspeed: plant.fcs.trim_schedule_terms
    as nodes, times the schedule's coefficients."""
    g = f.g
    x = g.op("Div", [f.sub(f.clip(h, H_MIN_FT, H_MAX_FT), f.k(DESIGN_POINT[0])), f.k(10000.0)])
    y = g.op("Div", [f.sub(f.clip(vt, VT_MIN_FPS, VT_MAX_FPS), f.k(DESIGN_POINT[1])), f.k(50.0)])
    one = g.const(np.ones((1, 1), np.float32), "one")
    terms = [one, x, y, f.mul(x, x), f.mul(x, y), f.mul(y, y), f.mul(x, x, x), f.mul(x, x, y), f.mul(x, y, y),
             f.mul(y, y, y)]
    return g.op("MatMul", [g.op("Concat", terms, "terms", axis=1), g.const(schedule.coef, "trim_coef")], "trim")


def fcs_nodes(g: GraphBuilder, obs: str, fcs_state: str, gains: FcsGains, schedule: TrimSchedule,
              scales: str | None = None) -> tuple[str, str]:
    """One CascadedPidFcs.update on the raw controller inputs ``obs`` [1, 19] from ``fcs_state`` [1, 18];
    ``scales`` [1, 6]: one factor per loop of GAIN_LOOPS (None: all 1). Returns (command [1, 4],
    fcs_state_out [1, 18])."""
    f = _Fcs(g, gains, scales)
    dt = f.k(CONTROL_PERIOD_S)
    x = {n: f.col(obs, i) for n, i in _I.items()}
    s = {n: f.col(fcs_state, i) for n, i in _S.items()}
    engaged = s["engaged"]

    # low-pass the slow, noisy channels: h, psi (as cos/sin), vt, hdot; the first step starts the filter
    sin, cos = (lambda v: g.op("Sin", [v])), (lambda v: g.op("Cos", [v]))
    cth = cos(x["theta_rad"])
    hdot = f.sub(f.sub(f.mul(x["u_fps"], sin(x["theta_rad"])), f.mul(x["v_fps"], sin(x["phi_rad"]), cth)),
                 f.mul(x["w_fps"], cos(x["phi_rad"]), cth))
    anchors = f.blend(engaged, g.slice(fcs_state, _S["anchor_h_ft"], _S["anchor_vt_fps"] + 1, 1),
                      g.op("Concat", [x["h_ft"], x["vt_fps"]], "first", axis=1))  # (1, 2)
    anchor_h, anchor_vt = f.col(anchors, 0), f.col(anchors, 1)
    raw = g.op("Concat", [f.sub(x["h_ft"], anchor_h), cos(x["psi_rad"]), sin(x["psi_rad"]),
                          f.sub(x["vt_fps"], anchor_vt), hdot], "raw", axis=1)
    prev = f.blend(engaged, g.slice(fcs_state, _S["filt_dh_ft"], _S["filt_hdot_fps"] + 1, 1), raw)
    a = f.k(CONTROL_PERIOD_S / (gains.filter_tau_s + CONTROL_PERIOD_S))
    filt = f.add(prev, f.mul(a, f.sub(raw, prev)))  # (1, 5)
    dh, cpsi, spsi, dvt, hdot_f = (f.col(filt, i) for i in range(5))
    trim = f.blend(engaged, g.slice(fcs_state, _S["trim_aileron"], _S["trim_theta_rad"] + 1, 1),
                   trim_schedule_nodes(f, x["h_ft"], x["vt_fps"], schedule))  # (1, 5)
    trim_da, trim_de, trim_dr, trim_dt, theta_trim = (f.col(trim, i) for i in range(5))

    # longitudinal: altitude -> climb rate -> pitch -> elevator
    e_h = f.sub(f.sub(x["h_ref_ft"], anchor_h), dh)  # h_ref - h_filtered
    hdot_cmd = f.clip(f.mul(f.gain("k_p_h"), e_h), -gains.max_climb_fps, gains.max_climb_fps)
    e_hdot = f.sub(hdot_cmd, hdot_f)
    int_hdot = f.clip(f.add(s["int_hdot_ft"], f.mul(e_hdot, dt)), *_limits("int_hdot_ft"))
    vt_ref = x["vt_ref_fps"]
    theta_cmd = f.clip(f.add(f.add(theta_trim, g.op("Div", [e_hdot, g.op("Max", [vt_ref, f.k(100.0)])])),
                             f.mul(f.gain("k_i_h"), int_hdot)), -gains.max_pitch_rad, gains.max_pitch_rad)
    de = f.sub(f.add(trim_de, f.mul(f.gain("k_p_theta"), f.sub(theta_cmd, x["theta_rad"]))),
               f.mul(f.gain("k_d_theta"), x["q_rad_s"]))

    # lateral: heading -> bank -> aileron; the heading error is atan2 of the set-point's direction seen
    # from the filtered one, which is wrap(psi_ref - atan2(sin, cos)) without a wrap
    c_ref, s_ref = cos(x["psi_ref_rad"]), sin(x["psi_ref_rad"])
    e_psi = f.atan2(f.sub(f.mul(s_ref, cpsi), f.mul(c_ref, spsi)), f.add(f.mul(c_ref, cpsi), f.mul(s_ref, spsi)))
    int_psi = f.clip(f.add(s["int_psi_rad_s"], f.mul(e_psi, dt)), *_limits("int_psi_rad_s"))
    phi_cmd = f.clip(f.add(f.mul(f.gain("k_p_psi"), e_psi), f.mul(f.gain("k_i_psi"), int_psi)),
                     -gains.max_bank_rad, gains.max_bank_rad)
    e_phi = f.sub(phi_cmd, x["phi_rad"])
    int_phi = f.clip(f.add(s["int_phi_rad_s"], f.mul(e_phi, dt)), *_limits("int_phi_rad_s"))
    da = f.sub(f.add(f.add(trim_da, f.mul(f.gain("k_p_phi"), e_phi)), f.mul(f.gain("k_i_phi"), int_phi)),
               f.mul(f.gain("k_d_phi"), x["p_rad_s"]))

    # yaw damper on washed-out yaw rate
    r = x["r_rad_s"]
    washout = f.k(CONTROL_PERIOD_S / (gains.washout_tau_s + CONTROL_PERIOD_S))
    r_lp = f.add(s["r_lowpass_rad_s"], f.mul(washout, f.sub(r, s["r_lowpass_rad_s"])))
    dr = f.add(trim_dr, f.mul(f.gain("k_r"), f.sub(r, r_lp)))

    # airspeed -> throttle
    e_v = f.sub(f.sub(vt_ref, anchor_vt), dvt)  # vt_ref - vt_filtered
    int_v = f.clip(f.add(s["int_vt_ft"], f.mul(e_v, dt)), *_limits("int_vt_ft"))
    dthr = f.add(f.add(trim_dt, f.mul(f.gain("k_p_v"), e_v)), f.mul(f.gain("k_i_v"), int_v))

    command = g.op("Concat", [da, de, dr, dthr], "fcs_command", axis=1)
    lo = g.const(np.asarray([ACTION_LOW], np.float32), "action_low")
    hi = g.const(np.asarray([ACTION_HIGH], np.float32), "action_high")
    command = g.op("Min", [g.op("Max", [command, lo]), hi], "fcs_command_clipped")
    engaged_out = g.const(np.ones((1, 1), np.float32), "engaged")
    state_out = g.op("Concat", [engaged_out, trim, anchors, filt, r_lp, int_hdot, int_psi, int_phi, int_v],
                     "fcs_state", axis=1)
    return command, state_out


def _limits(name: str) -> tuple[float, float]:
    return -INTEGRATOR_LIMITS[name], INTEGRATOR_LIMITS[name]


def fcs_provenance(gains: FcsGains, schedule: TrimSchedule) -> dict[str, Any]:
    """What an FCS graph was built from: its gains and its trim schedule's coefficients."""
    from dataclasses import asdict

    return {"fcs_gains": asdict(gains), "trim_schedule_coef": np.asarray(schedule.coef).tolist()}


def fcs_from_provenance(prov: Mapping[str, Any]) -> tuple[FcsGains, TrimSchedule]:
    """The inverse of fcs_provenance (a checkpoint's FCS, rebuilt as it was trained)."""
    g = dict(prov["fcs_gains"])
    g["design_point"] = tuple(g["design_point"])
    return FcsGains(**g), TrimSchedule(np.asarray(prov["trim_schedule_coef"], dtype=float))


def fcs_step_onnx(gains: FcsGains | None = None, schedule: TrimSchedule | None = None, *,
                  controller_id: str = "fcs_onnx", provenance: Mapping[str, Any] | None = None):
    """The FCS alone as a contract step model: obs [1, 19], state [1, 4 + 18] = [last command, FCS state]."""
    from plant.fcs import nominal_gains, nominal_trim_schedule

    gains, schedule = gains or nominal_gains(), schedule or nominal_trim_schedule()
    g = GraphBuilder()
    command, fcs_state = fcs_nodes(g, "obs", g.slice("state", N_ACTION, N_ACTION + N_FCS_STATE, 1), gains, schedule)
    g.op("Identity", [command], output="action")
    g.op("Concat", [command, fcs_state], output="state_out", axis=1)
    return controller_model(g, state_size=N_ACTION + N_FCS_STATE, controller_id=controller_id,
                            provenance={**dict(provenance or {}), "kind": "fcs", **fcs_provenance(gains, schedule)},
                            graph_name="fcs_step")


__all__ = ["FCS_STATE_NAMES", "N_FCS_STATE", "fcs_from_provenance", "fcs_nodes", "fcs_provenance", "fcs_step_onnx",
           "trim_schedule_nodes"]
