"""Integral action around a student: leaky integrals of its tracking errors, added to its command
through fixed gains, inside its step model.

The anchored teacher labels with the trim of the true airframe, which a student must infer from
its history; where it infers it wrong it flies with a standing offset (the shipped DT held 2 deg of
bank and 1.2 deg of sideslip after semi-wing damage, its aileron 0.18 from the label). The teacher's
own design has integral states for that (training.teacher.LqrTeacher._design), which the anchored
teacher leaves at zero so that its label is a function of the state. This module gives the student
those integrators, running along its own flight, with the teacher's integral gains of the design
airframe. The label teacher is then the anchored teacher plus the same integral term, and the
network still learns the anchored label (the integral term is known, not learned); in closed loop
the integrators remove what is left of a wrong trim.

    e     = (h_ref - h, wrap(psi_ref - psi), vt_ref - vt, -beta)   the errors, sideslip's set-point 0
    I_t   = a I_{t-1} + dt e_t [|e_t| < limit]                      a = exp(-dt / tau), per error
    u_t   = clip(network_t + gains @ I_t)                           flown, and the next a-token

An error integrates only while it is below its limit (conditional integration: no wind-up through
a set-point change of hundreds of feet), and the leak bounds every integral by tau * dt * limit / dt.
With ``gate: all`` the gate is joint: every error integrates only while all four are inside their
limits, so that a large sideslip (a stuck rudder, an upset) freezes the altitude and airspeed
integrals too. While an integral's gate is closed it leaks with ``release_tau_s`` (bleed-off, a
standard anti-windup), so that through an upset the term fades and the network flies alone:

    open_t = [|e_t| < limit]  (gate each)  or  all_i [|e_t,i| < limit_i]  (gate all)
    I_t    = a I_{t-1} + dt e_t  where open_t,  else  a_r I_{t-1}        a_r = exp(-dt / release_tau)
Torch-free: the graph part builds into the students' ONNX step models (training/dt_graph.py), the
numpy part is its reference.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from plant.signals import ACTION_HIGH, ACTION_LOW, CONTROL_PERIOD_S, N_ACTION
from training.onnx_graph import GraphBuilder, controller_features

INTEGRAL_GATES: tuple[str, ...] = ("each", "all")
"""each: an error integrates while it is inside its limit; all: while all four are inside theirs"""
INTEGRAL_ERRORS: tuple[str, ...] = ("e_h_ft", "e_psi_rad", "e_vt_fps", "e_beta_rad")
"""the integrated errors; the first three are OBSERVATION's first features, e_beta = -beta_rad"""
N_INTEGRALS = len(INTEGRAL_ERRORS)
_BETA_FEATURE = 5
"""beta_rad's column in the 17 OBSERVATION features"""

TEACHER_MAX_INT_BETA = 0.3
"""Bryson maximum of the sideslip integral (rad s) in the design of the gains (teacher_integral_gains)"""


@dataclass(frozen=True)
class IntegralAction:
    """The integral term of a student's step model."""

    gains: tuple[tuple[float, ...], ...]
    """(4 commands, 4 integrals): aileron, elevator, rudder, throttle per ft s, rad s, ft/s s, rad s."""
    limits: tuple[float, ...]
    """per error (ft, rad, ft/s, rad): it integrates only while its magnitude is below this."""
    tau_s: float
    """leak time constant, s."""
    gate: str = "each"
    """INTEGRAL_GATES: per error, or joint (all four inside their limits)."""
    release_tau_s: float | None = None
    """leak time constant while an integral's gate is closed, s (None: tau_s, the plain leak)."""

    def __post_init__(self) -> None:
        g = np.asarray(self.gains, dtype=np.float64)
        if g.shape != (N_ACTION, N_INTEGRALS) or not np.all(np.isfinite(g)):
            raise ValueError(f"integral_action gains must be {N_ACTION} x {N_INTEGRALS} finite numbers, got shape "
                             f"{g.shape}")
        lim = tuple(float(x) for x in self.limits)
        if len(lim) != N_INTEGRALS or not all(0.0 < x < math.inf for x in lim):
            raise ValueError(f"integral_action limits {list(self.limits)!r} must be {N_INTEGRALS} positive finite "
                             f"numbers ({', '.join(INTEGRAL_ERRORS)})")
        if not 0.0 < float(self.tau_s) < math.inf:
            raise ValueError(f"integral_action tau_s {self.tau_s!r} must be positive and finite")
        if self.gate not in INTEGRAL_GATES:
            raise ValueError(f"integral_action gate {self.gate!r} is not one of {', '.join(INTEGRAL_GATES)}")
        if self.release_tau_s is not None:
            if not (isinstance(self.release_tau_s, (int, float)) and 0.0 < float(self.release_tau_s) < math.inf):
                raise ValueError(f"integral_action release_tau_s {self.release_tau_s!r} must be positive and finite "
                                 f"(or absent: the plain leak)")
            object.__setattr__(self, "release_tau_s", float(self.release_tau_s))
        object.__setattr__(self, "gains", tuple(tuple(float(x) for x in row) for row in g))
        object.__setattr__(self, "limits", lim)
        object.__setattr__(self, "tau_s", float(self.tau_s))

    @classmethod
    def from_dict(cls, d: Mapping) -> IntegralAction:
        unknown = set(d) - {"gains", "limits", "tau_s", "gate", "release_tau_s"}
        if unknown:
            raise ValueError(f"integral_action has unknown keys {sorted(unknown)}; known: gains, limits, tau_s, "
                             f"gate, release_tau_s")
        missing = {"gains", "limits", "tau_s"} - set(d)
        if missing:
            raise ValueError(f"integral_action lacks {sorted(missing)}")
        return cls(d["gains"], d["limits"], d["tau_s"], d.get("gate", "each"), d.get("release_tau_s"))

    def as_dict(self) -> dict:
        """The dict of DTConfig.integral_action; the plain gate's defaults are left out, so that a step
        model made before the gate keys existed keeps its metadata."""
        d = {"gains": [list(r) for r in self.gains], "limits": list(self.limits), "tau_s": self.tau_s}
        if self.gate != "each":
            d["gate"] = self.gate
        if self.release_tau_s is not None:
            d["release_tau_s"] = self.release_tau_s
        return d

    @property
    def leak(self) -> float:
        """a = exp(-dt / tau), float32 as the graph holds it."""
        return float(np.float32(math.exp(-CONTROL_PERIOD_S / self.tau_s)))

    @property
    def release_leak(self) -> float:
        """a_r = exp(-dt / release_tau) while the gate is closed, float32 (the plain leak without one)."""
        tau = self.tau_s if self.release_tau_s is None else self.release_tau_s
        return float(np.float32(math.exp(-CONTROL_PERIOD_S / tau)))

    # ------------------------------------------------------------------------------ numpy reference
    def errors(self, raw_inputs: np.ndarray) -> np.ndarray:
        """[..., 19] raw controller inputs -> [..., 4] integrated errors, float32 as the graph computes them."""
        f = controller_features(raw_inputs)
        return np.concatenate([f[..., 0:3], -f[..., _BETA_FEATURE:_BETA_FEATURE + 1]], axis=-1)

    def leak_step(self, previous: np.ndarray, raw_inputs: np.ndarray) -> np.ndarray:
        """I_t from I_{t-1} and the raw controller inputs of step t ([..., 4], [..., 19]), float32."""
        e = self.errors(raw_inputs).astype(np.float32)
        prev = np.asarray(previous, np.float32)
        inside = np.abs(e) < np.asarray(self.limits, dtype=np.float32)
        if self.gate == "all":
            inside = np.broadcast_to(np.all(inside, axis=-1, keepdims=True), e.shape)
        integrated = np.float32(self.leak) * prev + np.float32(CONTROL_PERIOD_S) * np.where(inside, e, np.float32(0.0))
        return np.where(inside, integrated, np.float32(self.release_leak) * prev).astype(np.float32)

    def integrate(self, raw_inputs: np.ndarray, starts: Sequence[int] | None = None) -> np.ndarray:
        """The integrals I_t along flights of raw inputs (N, 19), from zero at each flight's first row
        (``starts``: the first rows and the end, as training.dataset's; None: one flight), float32."""
        raw = np.asarray(raw_inputs)
        bounds = [0, len(raw)] if starts is None else list(starts)
        out = np.empty((len(raw), N_INTEGRALS), dtype=np.float32)
        for s, t in zip(bounds[:-1], bounds[1:], strict=True):
            acc = np.zeros(N_INTEGRALS, dtype=np.float32)
            for i in range(s, t):
                acc = self.leak_step(acc, raw[i])
                out[i] = acc
        return out

    def command(self, network: np.ndarray, integrals: np.ndarray) -> np.ndarray:
        """The flown command: clip(network + gains @ I) to the actuator ranges, float32."""
        g = np.asarray(self.gains, dtype=np.float32)
        u = np.asarray(network, np.float32) + np.asarray(integrals, np.float32) @ g.T
        return np.clip(u, np.asarray(ACTION_LOW, np.float32), np.asarray(ACTION_HIGH, np.float32))

    def step(self, network: np.ndarray, previous: np.ndarray, raw_inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One control step of the term as the step model runs it: (I_t, the flown command) from the
        network's command, I_{t-1} and the raw controller inputs of step t, float32. The reference the
        exports are checked against, and the label probe's (workflows.label_gap)."""
        integrals = self.leak_step(previous, raw_inputs)
        return integrals, self.command(network, integrals)

    # ------------------------------------------------------------------------------------- graph
    def graph_integrals(self, g: GraphBuilder, obs: str, previous: str) -> str:
        """I_t [1, 4] from the raw inputs ``obs`` [1, 19] and I_{t-1} ``previous`` [1, 4]."""
        f = g.raw_features(obs)
        e = g.op("Concat", [g.slice(f, 0, 3, 1), g.op("Neg", [g.slice(f, _BETA_FEATURE, _BETA_FEATURE + 1, 1)])],
                 "integral_errors", axis=1)
        inside = g.op("Less", [g.op("Abs", [e]), g.const(np.asarray(self.limits, np.float32)[None], "integral_limit")])
        if self.gate == "all":  # every column open only while all are: min over the row of the 0/1 mask
            all_in = g.op("ReduceMin", [g.op("Cast", [inside], to=1)], keepdims=1, axes=[1])
            wide = g.op("Mul", [all_in, g.const(np.ones((1, N_INTEGRALS), np.float32), "integral_ones")])
            inside = g.op("Greater", [wide, g.const(np.float32(0.5))])
        gated = g.op("Where", [inside, e, g.const(np.float32(0.0))])
        leaked = g.op("Mul", [previous, g.const(np.float32(self.leak), "integral_leak")])
        integrated = g.op("Add", [leaked, g.op("Mul", [gated, g.const(np.float32(CONTROL_PERIOD_S), "dt")])])
        if self.release_tau_s is None:
            return g.op("Identity", [integrated], "integrals")
        released = g.op("Mul", [previous, g.const(np.float32(self.release_leak), "integral_release")])
        return g.op("Where", [inside, integrated, released], "integrals")

    def graph_command(self, g: GraphBuilder, network: str, integrals: str) -> str:
        """clip(network + I @ gains.T) [1, 4]: the flown command."""
        gt = np.asarray(self.gains, np.float32).T.copy()  # (4 integrals, 4 commands)
        u = g.op("Add", [network, g.op("MatMul", [integrals, g.const(gt, "integral_gains")])])
        lo, hi = (g.const(np.asarray(v, np.float32)[None], n) for v, n in ((ACTION_LOW, "lo"), (ACTION_HIGH, "hi")))
        return g.op("Min", [g.op("Max", [u, lo]), hi], "command")


@dataclass(frozen=True)
class IntegralRecipe:
    """A workflow's ``integral_action`` keys: ``gain_scale`` times the teacher's integral gains
    (``teacher_integral_gains`` with ``max_int_beta``), the errors' ``limits``, the leak ``tau_s``, the
    ``gate`` and the leak while it is closed, ``release_tau_s``."""

    tau_s: float
    limits: list[float]
    """ft, rad, ft/s, rad (INTEGRAL_ERRORS)"""
    gain_scale: float = 1.0
    max_int_beta: float = TEACHER_MAX_INT_BETA
    gate: str = "each"
    """INTEGRAL_GATES"""
    release_tau_s: float | None = None
    """leak while a gate is closed (None: tau_s)"""

    def action(self) -> IntegralAction:
        """The IntegralAction; ValueError naming the key of a bad value."""
        for key in ("gain_scale", "max_int_beta"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and 0.0 < float(v) < math.inf):
                raise ValueError(f"integral_action {key} {v!r} must be positive and finite")
        return IntegralAction(float(self.gain_scale) * teacher_integral_gains(float(self.max_int_beta)),
                              self.limits, self.tau_s, self.gate, self.release_tau_s)


def teacher_integral_gains(max_int_beta: float = TEACHER_MAX_INT_BETA) -> np.ndarray:
    """The anchored teacher's integral gains (4 x 4) on the design airframe at the FCS's design point,
    from its LQR design with a fourth integral state, of the sideslip (Bryson maximum ``max_int_beta``
    rad s): u = u_trim - K [dx; z] with z' = -e, so the command gains of I = -z are K's z columns.
    Designed once per process and value (a pipeline asks for them every round)."""
    return _teacher_integral_gains(float(max_int_beta)).copy()


@functools.lru_cache(maxsize=8)
def _teacher_integral_gains(max_int_beta: float) -> np.ndarray:
    from plant import parameters as P
    from plant.fcs import DESIGN_POINT
    from plant.trim import trim
    from training.teacher import TeacherConfig, integral_lqr

    tp = trim(*DESIGN_POINT, "nominal", P.DEFAULTS)
    return integral_lqr(tp, tp.A, tp.B, TeacherConfig(), max_int_beta)[:, 10:14]


__all__ = ["INTEGRAL_ERRORS", "INTEGRAL_GATES", "N_INTEGRALS", "IntegralAction", "IntegralRecipe",
           "teacher_integral_gains"]
