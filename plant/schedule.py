"""The fault-schedule block: time-triggered events applied at the right control step.

Events switch a fault scenario on (with a severity) or off and change set-points. The block is a
pure clocked state machine with no simulator inside, so the workflow master can run it as its own
co-simulation block and the Gymnasium env can embed it. An event at time t fires at the first
control step k with k * dt >= t (within 1e-9 s), never earlier and never skipped.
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

    kind: "fault_on" (``scenario``, ``severity``), "fault_off", or "setpoint" (any of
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

    def reset(self, setpoints: Setpoints) -> ScheduleOutput:
        self._next = 0
        self._setpoints = setpoints
        self._fault_name = "nominal"
        self._overrides = {}
        self._severity = 0.0
        return self.update(0)

    def update(self, step: int) -> ScheduleOutput:
        t = step * self.dt_s
        fired: list[Event] = []
        while self._next < len(self.events) and self.events[self._next].time_s <= t + 1e-9:
            ev = self.events[self._next]
            self._apply(ev)
            fired.append(ev)
            self._next += 1
        return ScheduleOutput(self._setpoints, dict(self._overrides), self._fault_name,
                              self._fault_name != "nominal", fired, self._severity)

    def _apply(self, ev: Event) -> None:
        if ev.kind == "fault_on":
            self._fault_name = ev.scenario or "nominal"
            self._overrides = get_scenario(self._fault_name).at_severity(ev.severity)
            self._severity = ev.severity
        elif ev.kind == "fault_off":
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
