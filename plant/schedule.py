"""The fault-schedule block: time-triggered events applied at the right control step.

Events switch a fault scenario on (with a severity) or off and change set-points. The block is a
pure clocked state machine with no simulator inside, so the workflow master can run it as its own
co-simulation block and the Gymnasium env can embed it. An event at time t fires at the first
control step k with k * dt >= t (within 1e-9 s), never earlier and never skipped.

A fault_on event with ``ramp_s > 0`` ramps its severity: linearly from the severity in force (that of
the same scenario if it is on, else 0) at the event to the event's severity ``ramp_s`` seconds later;
each step of the ramp is a change of the output (``ScheduleOutput.changed``). One fault scenario is in
force at a time: a fault_on replaces the one before (a combined fault is one scenario).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from plant.errors import InvalidValueError
from plant.faults import get_scenario


@dataclass(frozen=True)
class Setpoints:
    h_ft: float
    psi_rad: float
    vt_fps: float

    def replaced(self, h_ft: float | None = None, psi_rad: float | None = None,
                 vt_fps: float | None = None) -> Setpoints:
        return Setpoints(
            self.h_ft if h_ft is None else h_ft,
            self.psi_rad if psi_rad is None else psi_rad,
            self.vt_fps if vt_fps is None else vt_fps,
        )


@dataclass(frozen=True)
class Event:
    """One scheduled event.

    kind: "fault_on" (``scenario``, ``severity``, ``ramp_s``), "fault_off", or "setpoint" (any of
    ``h_ft``, ``psi_rad``, ``vt_fps``; a ``relative`` event adds to the current set-point).
    """

    time_s: float
    kind: str
    scenario: str | None = None
    severity: float = 1.0
    h_ft: float | None = None
    psi_rad: float | None = None
    vt_fps: float | None = None
    relative: bool = False
    ramp_s: float = 0.0
    """fault_on: seconds over which the severity ramps to ``severity`` (0: at once)"""

    def __post_init__(self) -> None:
        if not math.isfinite(self.time_s) or self.time_s < 0:
            raise InvalidValueError(f"event time_s = {self.time_s!r} must be a finite time >= 0")
        if self.kind not in ("fault_on", "fault_off", "setpoint"):
            raise InvalidValueError(f"event kind {self.kind!r} is not one of fault_on, fault_off, setpoint")
        if self.kind == "fault_on":
            if self.scenario is None:
                raise InvalidValueError("a fault_on event needs a scenario")
            get_scenario(self.scenario)  # raises UnknownScenarioError
            if not 0.0 <= self.severity <= 1.0:
                raise InvalidValueError(f"event severity = {self.severity!r} is outside [0, 1]")
        if not (math.isfinite(self.ramp_s) and self.ramp_s >= 0.0):
            raise InvalidValueError(f"event ramp_s = {self.ramp_s!r} must be a finite time >= 0")
        if self.ramp_s > 0.0 and self.kind != "fault_on":
            raise InvalidValueError(f"a {self.kind} event has no ramp (ramp_s = {self.ramp_s!r}): only fault_on")
        if self.kind == "setpoint":
            vals = (self.h_ft, self.psi_rad, self.vt_fps)
            if all(v is None for v in vals):
                raise InvalidValueError("a setpoint event needs at least one of h_ft, psi_rad, vt_fps")
            for name, v in zip(("h_ft", "psi_rad", "vt_fps"), vals, strict=True):
                if v is not None and not math.isfinite(v):
                    raise InvalidValueError(f"setpoint event {name} = {v!r} is not finite")


@dataclass
class ScheduleOutput:
    setpoints: Setpoints
    fault_overrides: dict[str, float]
    fault_name: str
    fault_active: bool
    fired: list[Event] = field(default_factory=list)
    fault_severity: float = 0.0
    changed: bool = False
    """an event fired or a severity ramp moved at this step: the plant's parameters are to be rewritten"""


class FaultSchedule:
    """Clocked block: ``reset(setpoints)``, then ``update(step)`` once per control step."""

    def __init__(self, events: list[Event] | tuple[Event, ...] = (), dt_s: float = 0.1):
        self.events = tuple(sorted(events, key=lambda e: e.time_s))
        self.dt_s = dt_s
        self._next = 0
        self._setpoints = Setpoints(0.0, 0.0, 0.0)
        self._fault_name = "nominal"
        self._overrides: dict[str, float] = {}
        self._severity = 0.0
        self._ramp: tuple[float, float, float, float] | None = None  # (t0, from, to, ramp_s)

    def reset(self, setpoints: Setpoints) -> ScheduleOutput:
        self._next = 0
        self._setpoints = setpoints
        self._fault_name = "nominal"
        self._overrides = {}
        self._severity = 0.0
        self._ramp = None
        return self.update(0)

    def update(self, step: int) -> ScheduleOutput:
        t = step * self.dt_s
        fired: list[Event] = []
        while self._next < len(self.events) and self.events[self._next].time_s <= t + 1e-9:
            ev = self.events[self._next]
            self._apply(ev)
            fired.append(ev)
            self._next += 1
        ramped = self._advance_ramp(t)
        return ScheduleOutput(self._setpoints, dict(self._overrides), self._fault_name,
                              self._fault_name != "nominal", fired, self._severity, bool(fired) or ramped)

    def _set_severity(self, severity: float) -> None:
        self._severity = severity
        self._overrides = get_scenario(self._fault_name).at_severity(severity)

    def _advance_ramp(self, t: float) -> bool:
        if self._ramp is None:
            return False
        t0, s0, s1, ramp_s = self._ramp
        frac = min(max((t - t0) / ramp_s, 0.0), 1.0)
        if frac >= 1.0 - 1e-9:
            self._ramp = None
            frac = 1.0
        s = s0 + frac * (s1 - s0)
        if s == self._severity:
            return False
        self._set_severity(s)
        return True

    def _apply(self, ev: Event) -> None:
        if ev.kind == "fault_on":
            start = self._severity if self._fault_name == ev.scenario else 0.0
            self._fault_name = ev.scenario or "nominal"
            self._ramp = (ev.time_s, start, ev.severity, ev.ramp_s) if ev.ramp_s > 0.0 else None
            self._set_severity(start if ev.ramp_s > 0.0 else ev.severity)
        elif ev.kind == "fault_off":
            self._ramp = None
            self._fault_name = "nominal"
            self._overrides = {}
            self._severity = 0.0
        else:
            sp = self._setpoints
            if ev.relative:
                self._setpoints = Setpoints(
                    sp.h_ft + (ev.h_ft or 0.0), sp.psi_rad + (ev.psi_rad or 0.0), sp.vt_fps + (ev.vt_fps or 0.0)
                )
            else:
                self._setpoints = sp.replaced(ev.h_ft, ev.psi_rad, ev.vt_fps)
