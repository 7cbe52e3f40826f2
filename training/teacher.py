"""The privileged teacher: gain-scheduled LQR with integral action on h, psi and V_T.

It sees what the paper's teacher sees: the true state and the current physical parameters
(fault and randomization factors), i.e. the MDP. From the casadi trim and linearization of the
true current configuration (plant/trim.py) it designs a discrete LQR (10 Hz, zero-order hold)
for the rigid-body states plus the integrals of the three tracking errors, and re-designs when
the configuration changes or the operating point moves. Large set-point changes are shaped into
ramps (climb rate, turn rate, acceleration limits), so the linear design stays near its point.

Weights: Bryson's rule, each state and input normalized by the largest deviation we accept.
No torch here: the teacher runs in dataset collection and in MIL campaigns alike.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
from plant.errors import TrimError
from plant.observation import wrap_pi
from plant.schedule import Setpoints
from plant.signals import CONTROL_PERIOD_S
from plant.sim import ACTION_HIGH, ACTION_LOW, S
from plant.trim import TrimResult, trim

_LIN = ("u_fps", "v_fps", "w_fps", "p_rad_s", "q_rad_s", "r_rad_s", "phi_rad", "theta_rad", "psi_rad", "h_ft")
_SURF = ("aileron", "elevator", "rudder")


@dataclass(frozen=True)
class TeacherConfig:
    # Bryson maxima (state deviations, then integrals, then inputs)
    max_dev: tuple[float, ...] = (15.0, 10.0, 10.0, 0.6, 0.3, 0.3, 0.5, 0.25, 0.15, 60.0)
    """u v w (ft/s), p q r (rad/s), phi theta psi (rad), h (ft)"""
    max_int: tuple[float, float, float] = (150.0, 0.8, 40.0)
    """integrals of e_h (ft s), e_psi (rad s), e_VT (ft/s s)"""
    max_input: tuple[float, float, float, float] = (0.4, 0.3, 0.4, 0.4)
    climb_rate_fps: float = 30.0
    turn_rate_rad_s: float = math.radians(3.0)
    accel_fps2: float = 2.0
    """reference shaping: ramp rates of the shaped set-points"""
    shaping: str = "ramp"
    """ramp: the shaped set-points ramp from where they were (teacher memory the student cannot
    see); anchored: recomputed every step from the true state, at most ``lead_s`` of ramp ahead of
    it toward the set-point, so the action is a function of state, set-points, parameters and the
    design point (gain schedule) alone: the label a teacher taking over at that state would give
    (DAgger), and one a student can imitate"""
    lead_s: float = 5.0
    """anchored shaping: how far ahead of the state the shaped set-points may lead, in ramp seconds"""
    integral: bool = True
    """integral action on the tracking errors (False: none, the trim of the true configuration alone
    removes steady errors; with anchored shaping the teacher then keeps no memory but its design point)"""
    redesign_dh_ft: float = 1500.0
    redesign_dv_fps: float = 15.0
    """move of the operating point that triggers a re-trim"""


TEACHER_PRESETS: dict[str, TeacherConfig] = {
    "ramp": TeacherConfig(),
    "anchored": TeacherConfig(shaping="anchored", integral=False, lead_s=3.0),
}
"""Named teachers for collection configs and campaigns. ramp: the default expert (ramped set-points
and integral action, both memory of its own flight). anchored: no integrators and set-points shaped
from the true state, so its label at a state does not depend on who flew there: the DAgger
labeller whose actions a student can imitate."""


def teacher_preset(name: str) -> TeacherConfig:
    try:
        return TEACHER_PRESETS[name]
    except KeyError:
        raise ValueError(f"teacher {name!r} is not one of {', '.join(TEACHER_PRESETS)}") from None


@dataclass
class TeacherDebug:
    shaped: Setpoints | None = None
    design_point: tuple[float, float] | None = None
    redesigns: int = 0
    trim_failures: int = 0


def discrete_lqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, dt: float) -> np.ndarray:
    """K of u = -K x for the zero-order-hold discretization of (A, B)."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * dt)
    Ad, Bd = E[:n, :n], E[:n, n:]
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    return np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)


def integral_lqr(tp: TrimResult, A: np.ndarray, B: np.ndarray, config: TeacherConfig,
                 max_int_beta: float | None = None) -> np.ndarray:
    """K (4 x 13) of the discrete LQR over the rigid-body states (A, B of the trim point ``tp``) plus the
    integrals z of h - h_ref, psi - psi_ref and dV, Bryson weights from ``config``; with ``max_int_beta``
    (rad s) a fourth integral, of the sideslip beta = v / V, and K is 4 x 14."""
    st, v = tp.state, tp.vt_fps
    n = 13 if max_int_beta is None else 14
    Aa, Ba = np.zeros((n, n)), np.zeros((n, 4))
    Aa[:10, :10], Ba[:10] = A, B
    Aa[10, 9] = 1.0  # z_h' = h - h_ref
    Aa[11, 8] = 1.0  # z_psi' = psi - psi_ref
    Aa[12, 0:3] = np.array([st.u_fps, st.v_fps, st.w_fps]) / v  # z_V' = dV
    maxima = config.max_dev + config.max_int
    if max_int_beta is not None:
        Aa[13, 1] = 1.0 / v  # z_beta' = beta = v / V (small angles)
        maxima = maxima + (max_int_beta,)
    Q = np.diag(1.0 / np.square(np.array(maxima)))
    R = np.diag(1.0 / np.square(np.array(config.max_input)))
    return discrete_lqr(Aa, Ba, Q, R, CONTROL_PERIOD_S)


@dataclass
class LqrTeacher:
    """Controller shape: ``reset(trim, params)``, ``act(state, setpoints, params) -> action``."""

    config: TeacherConfig = field(default_factory=TeacherConfig)
    debug: TeacherDebug = field(default_factory=TeacherDebug)

    def reset(self, trim_point: TrimResult, params: Mapping[str, float]) -> None:
        self.debug = TeacherDebug()
        self._params = dict(params)
        s = trim_point.state
        self._shaped = Setpoints(s.h_ft, s.psi_rad, trim_point.vt_fps)
        self._z = np.zeros(3)
        self._design(trim_point, self._params)

    # ----------------------------------------------------------------------------- design
    def _design(self, tp: TrimResult, params: Mapping[str, float]) -> None:
        c = self.config
        A, B = tp.A.copy(), tp.B.copy()
        for j, s in enumerate(_SURF):  # a jammed, run-away or floating surface does nothing: design without it
            if any(params.get(f"{s}.{k}", 0.0) > 0.5 for k in ("jam", "runaway", "float")):
                B[:, j] = 0.0
        st = tp.state
        self._K = integral_lqr(tp, A, B, c)
        self._trim = tp
        self._x_trim = np.array([st.u_fps, st.v_fps, st.w_fps, 0.0, 0.0, 0.0, st.phi_rad, st.theta_rad,
                                 st.psi_rad, st.h_ft])
        self._u_trim = tp.controls.as_array()
        self.debug.design_point = (tp.h_ft, tp.vt_fps)
        self._attempt = (tp.h_ft, tp.vt_fps)
        self.debug.redesigns += 1

    def _maybe_redesign(self, params: Mapping[str, float]) -> None:
        c = self.config
        h_d, v_d = self._attempt  # the last point designed or tried: a failed trim is not retried each step
        sh = self._shaped
        moved = abs(sh.h_ft - h_d) > c.redesign_dh_ft or abs(sh.vt_fps - v_d) > c.redesign_dv_fps
        changed = params != self._params
        if not (moved or changed):
            return
        h = float(np.clip(sh.h_ft, H_MIN_FT, H_MAX_FT))
        v = float(np.clip(sh.vt_fps, VT_MIN_FPS, VT_MAX_FPS))
        self._params = dict(params)
        self._attempt = (h, v)
        for hh, vv in ((h, v), (h, float(np.clip(v - 30.0, VT_MIN_FPS, VT_MAX_FPS))), (h, VT_MIN_FPS)):
            try:
                self._design(trim(hh, vv, "nominal", params, psi_rad=sh.psi_rad), params)
                break
            except TrimError:
                self.debug.trim_failures += 1
        # else: no trim in the new configuration; keep flying the last design (its gains still stabilize).
        # Either way the requested point is the one tried: a fallback design (or a failure) is not
        # retried every step.
        self._attempt = (h, v)

    # -------------------------------------------------------------------------------- act
    def _shape(self, sp: Setpoints) -> None:
        c, dt, sh = self.config, CONTROL_PERIOD_S, self._shaped
        step = lambda cur, tgt, rate: cur + float(np.clip(tgt - cur, -rate * dt, rate * dt))  # noqa: E731
        dpsi = float(wrap_pi(sp.psi_rad - sh.psi_rad))
        self._shaped = Setpoints(
            step(sh.h_ft, sp.h_ft, c.climb_rate_fps),
            float(wrap_pi(sh.psi_rad + np.clip(dpsi, -c.turn_rate_rad_s * dt, c.turn_rate_rad_s * dt))),
            step(sh.vt_fps, sp.vt_fps, c.accel_fps2),
        )
        self.debug.shaped = self._shaped

    def _anchor(self, state: np.ndarray, sp: Setpoints) -> None:
        c, lead = self.config, self.config.lead_s
        h, psi, v = float(state[S["h_ft"]]), float(state[S["psi_rad"]]), float(state[S["vt_fps"]])
        toward = lambda cur, tgt, rate: cur + float(np.clip(tgt - cur, -rate * lead, rate * lead))  # noqa: E731
        dpsi = float(np.clip(wrap_pi(sp.psi_rad - psi), -c.turn_rate_rad_s * lead, c.turn_rate_rad_s * lead))
        self._shaped = Setpoints(toward(h, sp.h_ft, c.climb_rate_fps), float(wrap_pi(psi + dpsi)),
                                 toward(v, sp.vt_fps, c.accel_fps2))
        self.debug.shaped = self._shaped

    def act(self, state: np.ndarray, setpoints: Setpoints, params: Mapping[str, float]) -> np.ndarray:
        if self.config.shaping == "anchored":
            self._anchor(state, setpoints)
        elif self.config.shaping == "ramp":
            self._shape(setpoints)
        else:
            raise ValueError(f"teacher shaping {self.config.shaping!r} is not ramp or anchored")
        self._maybe_redesign(params)
        sh = self._shaped
        x = np.array([state[S[n]] for n in _LIN])
        scale = sh.vt_fps / self._trim.vt_fps  # body velocities of the trim, at the shaped airspeed
        dx = x - self._x_trim
        dx[0:3] = x[0:3] - self._x_trim[0:3] * scale
        dx[8] = float(wrap_pi(x[8] - sh.psi_rad))
        dx[9] = x[9] - sh.h_ft
        dv = state[S["vt_fps"]] - sh.vt_fps
        dt = CONTROL_PERIOD_S
        lim = np.array(self.config.max_int) * 3.0
        if self.config.integral:
            self._z = np.clip(self._z + np.array([dx[9], dx[8], dv]) * dt, -lim, lim)
        u = self._u_trim - self._K @ np.concatenate([dx, self._z])
        return np.clip(u, ACTION_LOW, ACTION_HIGH)


class TeacherController:
    """The teacher in the workflows controller shape: reads the true state and the physical
    parameters from ``plant_info`` (it is privileged), never the noisy inputs."""

    name = "teacher"

    def __init__(self, config: TeacherConfig | None = None, name: str = "teacher"):
        self.name = name
        self._teacher = LqrTeacher(config or TeacherConfig())
        self._trim: TrimResult | None = None

    def reset(self, trim_point: TrimResult) -> None:
        self._trim = trim_point
        self._started = False

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray:
        from plant.parameters import PARAMETER_NAMES

        params = dict(zip(PARAMETER_NAMES, (float(v) for v in plant_info["privileged"]), strict=True))
        if not self._started:
            assert self._trim is not None, "reset() first"
            self._teacher.reset(self._trim, params)
            self._started = True
        return self._teacher.act(plant_info["state"], plant_info["setpoints"], params)

    def close(self) -> None:
        pass
