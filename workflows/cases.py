"""Explicit test cases of a workflow file: the ``cases:`` and ``sweep:`` sections, checked, expanded and
turned into the plant's CaseSpec.

A sweep is a grid of copies of its template case, one per combination of the altitudes, airspeeds and
severities it gives; its points are cases like the others, named ``<sweep>-h<h>-v<v>-s<severity>``.
Every check here refuses bad input with the file, line and key (UsageError: exit 2, nothing run); a
point whose trim does not exist is not bad input: it is found, and reported, when it flies
(workflows/executors.py).
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, replace

from plant.envelope import H_MAX_FT, H_MIN_FT, VT_MAX_FPS, VT_MIN_FPS
from plant.episode import CaseSpec
from plant.observation import wrap_pi
from plant.schedule import Event
from plant.signals import CONTROL_PERIOD_S
from workflows.errors import UsageError
from workflows.schema import CaseDef, FaultWindow, Locator, Workflow

_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


@dataclass(frozen=True)
class Case:
    """One case to fly: its definition (a sweep's point filled in), where it was written, its sweep."""

    case: CaseDef
    keypath: str
    """cases[i] or sweep[j].case: where errors in it point"""
    sweep: str | None = None


def expand(wf: Workflow) -> list[Case]:
    """The workflow's cases, then every sweep's points, in file order (a sweep's grid h, then V, then
    severity, each in the order given)."""
    out = [Case(c, f"cases[{i}]") for i, c in enumerate(wf.cases)]
    for j, sw in enumerate(wf.sweep):
        for h, v, sev in itertools.product(sw.h_ft or [None], sw.vt_fps or [None], sw.severity or [None]):
            name = "-".join([sw.id] + [f"{k}{x:g}" for k, x in (("h", h), ("v", v), ("s", sev)) if x is not None])
            init = replace(sw.case.initial, h_ft=sw.case.initial.h_ft if h is None else h,
                           vt_fps=sw.case.initial.vt_fps if v is None else v)
            faults = sw.case.faults if sev is None else [replace(f, severity=sev) for f in sw.case.faults]
            out.append(Case(replace(sw.case, id=name, initial=init, faults=faults), f"sweep[{j}].case", sw.id))
    return out


def event_times(case: CaseDef) -> dict[str, float | None]:
    """The times a requirement's window may start from: the flight's start, the first fault onset, the
    first set-point change (None where the case has none)."""
    return {"start": 0.0, "fault": min((f.onset_s for f in case.faults), default=None),
            "setpoint": min((s.time_s for s in case.setpoints), default=None)}


def _fault_events(f: FaultWindow, end_s: float) -> list[Event]:
    if f.intermittent is None:
        on = [Event(f.onset_s, "fault_on", scenario=f.fault, severity=f.severity, ramp_s=f.ramp_s)]
        return on + ([Event(f.clear_s, "fault_off")] if f.clear_s is not None else [])
    stop = end_s if f.clear_s is None else f.clear_s
    events, t = [], f.onset_s
    while t < stop - 1e-9:
        events += [Event(t, "fault_on", scenario=f.fault, severity=f.severity),
                   Event(min(t + f.intermittent.on_s, stop), "fault_off")]
        t += f.intermittent.period_s
    return events


def _setpoint_events(case: CaseDef) -> list[Event]:
    """Absolute set-point events: a relative change is added here to the set-point in force (known, as
    the schedule is data), and every heading is wrapped to [-pi, pi) as the seeded cases' are."""
    init = case.initial
    h, psi, vt = float(init.h_ft), math.radians(init.psi_deg), float(init.vt_fps)
    events = []
    for sp in sorted(case.setpoints, key=lambda x: x.time_s):
        if sp.h_ft is not None:
            h = h + sp.h_ft if sp.relative else sp.h_ft
        if sp.psi_deg is not None:
            psi = float(wrap_pi(psi + math.radians(sp.psi_deg) if sp.relative else math.radians(sp.psi_deg)))
        if sp.vt_fps is not None:
            vt = vt + sp.vt_fps if sp.relative else sp.vt_fps
        events.append(Event(sp.time_s, "setpoint", h_ft=None if sp.h_ft is None else h,
                            psi_rad=None if sp.psi_deg is None else psi, vt_fps=None if sp.vt_fps is None else vt))
    return events


def case_spec(case: CaseDef, steps: int) -> CaseSpec:
    """The plant's test case: set-point changes (absolute, headings in radians) and fault windows as
    events in time order, a clear before an onset at the same time."""
    events = _setpoint_events(case)
    for f in sorted(case.faults, key=lambda f: f.onset_s):
        events += _fault_events(f, steps * CONTROL_PERIOD_S)
    init = case.initial
    return CaseSpec(case.id, case.seed, float(init.h_ft), float(init.vt_fps),
                    float(wrap_pi(math.radians(init.psi_deg))), tuple(events), steps, case.gusts, case.sensor_noise)


def describe(case: CaseDef) -> tuple[str, str, str]:
    """(start, set-point schedule, fault schedule) of a case in words, for the report."""
    i = case.initial
    start = f"{i.h_ft:g} ft, {i.vt_fps:g} ft/s, {i.psi_deg:g} deg" + ("" if case.gusts else ", no gusts") \
        + ("" if case.sensor_noise else ", no sensor noise") + f", seed {case.seed}"
    sps = []
    for sp in sorted(case.setpoints, key=lambda x: x.time_s):
        sign = "+" if sp.relative else ""
        parts = [f"{k} {sign}{v:g}{u}" for k, v, u in (("h", sp.h_ft, " ft"), ("psi", sp.psi_deg, " deg"),
                                                        ("V", sp.vt_fps, " ft/s")) if v is not None]
        sps.append(f"{sp.time_s:g} s: " + ", ".join(parts))
    fs = []
    for f in sorted(case.faults, key=lambda x: x.onset_s):
        span = f"{f.onset_s:g}-{f.clear_s:g} s" if f.clear_s is not None else f"from {f.onset_s:g} s"
        extra = [f"severity {f.severity:g}"] if f.severity != 1.0 else []
        extra += [f"ramp {f.ramp_s:g} s"] if f.ramp_s else []
        extra += [f"on {f.intermittent.on_s:g} s every {f.intermittent.period_s:g} s"] if f.intermittent else []
        fs.append(f"{f.fault} {span}" + (f" ({', '.join(extra)})" if extra else ""))
    return start, "; ".join(sps) or "-", "; ".join(fs) or "-"


# ------------------------------------------------------------------------------------ checks


def _finite_time(at: Locator, keypath: str, t: float | None, what: str = "a finite time >= 0") -> None:
    if t is not None and not (math.isfinite(t) and t >= 0.0):
        raise UsageError(f"{at(keypath)}: {t!r} must be {what}")


def _in(at: Locator, keypath: str, x: float | None, lo: float, hi: float, unit: str) -> None:
    if x is not None and not (math.isfinite(x) and lo <= x <= hi):
        raise UsageError(f"{at(keypath)}: {x!r} {unit} is outside the envelope [{lo:g}, {hi:g}] {unit}")


def _check_setpoints(case: CaseDef, at: Locator, kp: str) -> None:
    init = case.initial
    h, v = init.h_ft, init.vt_fps
    seen: dict[float, int] = {}
    order = sorted(range(len(case.setpoints)), key=lambda k: case.setpoints[k].time_s)
    for k in order:
        sp, where = case.setpoints[k], f"{kp}.setpoints[{k}]"
        _finite_time(at, f"{where}.time_s", sp.time_s)
        if sp.h_ft is None and sp.psi_deg is None and sp.vt_fps is None:
            raise UsageError(f"{at(where)}: a set-point change needs at least one of h_ft, psi_deg, vt_fps")
        if sp.time_s in seen:
            raise UsageError(f"{at(where + '.time_s')}: overlapping schedules: setpoints[{seen[sp.time_s]}] changes "
                             f"the set-points at the same time ({sp.time_s:g} s); give one change")
        seen[sp.time_s] = k
        if sp.psi_deg is not None and not math.isfinite(sp.psi_deg):
            raise UsageError(f"{at(where + '.psi_deg')}: {sp.psi_deg!r} is not a finite heading")
        if sp.h_ft is not None:
            h = h + sp.h_ft if sp.relative else sp.h_ft
            _in(at, f"{where}.h_ft", h, H_MIN_FT, H_MAX_FT, "ft" + (" (after this relative change)"
                                                                    if sp.relative else ""))
        if sp.vt_fps is not None:
            v = v + sp.vt_fps if sp.relative else sp.vt_fps
            _in(at, f"{where}.vt_fps", v, VT_MIN_FPS, VT_MAX_FPS, "ft/s" + (" (after this relative change)"
                                                                          if sp.relative else ""))


def _check_faults(case: CaseDef, at: Locator, kp: str, known: tuple[str, ...]) -> None:
    order = sorted(range(len(case.faults)), key=lambda k: case.faults[k].onset_s)
    prev: int | None = None
    for k in order:
        f, where = case.faults[k], f"{kp}.faults[{k}]"
        if f.fault not in known:
            raise UsageError(f"{at(where + '.fault')}: unknown fault {f.fault!r} (known: {', '.join(known)})")
        _finite_time(at, f"{where}.onset_s", f.onset_s)
        if f.clear_s is not None and not (math.isfinite(f.clear_s) and f.clear_s > f.onset_s):
            raise UsageError(f"{at(where + '.clear_s')}: {f.clear_s!r} must be a finite time after onset_s "
                             f"({f.onset_s:g} s)")
        if not 0.0 <= f.severity <= 1.0:
            raise UsageError(f"{at(where + '.severity')}: {f.severity!r} is outside [0, 1]")
        _finite_time(at, f"{where}.ramp_s", f.ramp_s, "a finite duration >= 0")
        if f.clear_s is not None and f.ramp_s > f.clear_s - f.onset_s:
            raise UsageError(f"{at(where + '.ramp_s')}: the ramp ({f.ramp_s:g} s) outlasts the fault "
                             f"({f.clear_s - f.onset_s:g} s from onset to clear)")
        if f.intermittent is not None:
            im = f.intermittent
            if f.ramp_s > 0.0:
                raise UsageError(f"{at(where + '.ramp_s')}: an intermittent fault has no ramp")
            if not (math.isfinite(im.period_s) and 0.0 < im.on_s < im.period_s):
                raise UsageError(f"{at(where + '.intermittent')}: needs 0 < on_s ({im.on_s!r}) < period_s "
                                 f"({im.period_s!r})")
        if prev is not None:
            p = case.faults[prev]
            if p.clear_s is None or p.clear_s > f.onset_s + 1e-9:
                until = "never clears" if p.clear_s is None else f"clears at {p.clear_s:g} s"
                raise UsageError(f"{at(where + '.onset_s')}: overlapping schedules: faults[{prev}] ({p.fault}) "
                                 f"{until}, after this onset at {f.onset_s:g} s; one fault is in force at a time "
                                 "(define a combined fault under faults:)")
        prev = k


def check_case(case: CaseDef, at: Locator, kp: str, known_faults: tuple[str, ...]) -> None:
    init = case.initial
    for key, x in (("h_ft", init.h_ft), ("vt_fps", init.vt_fps)):
        if x is None:
            raise UsageError(f"{at(kp + '.initial')}: missing {key}: a case starts from a given altitude and "
                             "airspeed (a sweep over it fills it in)")
    _in(at, f"{kp}.initial.h_ft", init.h_ft, H_MIN_FT, H_MAX_FT, "ft")
    _in(at, f"{kp}.initial.vt_fps", init.vt_fps, VT_MIN_FPS, VT_MAX_FPS, "ft/s")
    if not math.isfinite(init.psi_deg):
        raise UsageError(f"{at(kp + '.initial.psi_deg')}: {init.psi_deg!r} is not a finite heading")
    if case.seed < 0:
        raise UsageError(f"{at(kp + '.seed')}: {case.seed} must be >= 0")
    _check_setpoints(case, at, kp)
    _check_faults(case, at, kp, known_faults)


def _check_sweep_axes(wf: Workflow, at: Locator) -> None:
    for j, sw in enumerate(wf.sweep):
        kp = f"sweep[{j}]"
        if not (sw.h_ft or sw.vt_fps or sw.severity):
            raise UsageError(f"{at(kp)}: empty sweep {sw.id!r}: give h_ft and/or vt_fps (an envelope grid) or "
                             "severity values, at least one each")
        if sw.case.id:
            raise UsageError(f"{at(kp + '.case.id')}: a sweep's template has no id: the sweep names its points")
        for axis, lo, hi, unit in (("h_ft", H_MIN_FT, H_MAX_FT, "ft"), ("vt_fps", VT_MIN_FPS, VT_MAX_FPS, "ft/s"),
                                   ("severity", 0.0, 1.0, "")):
            values = getattr(sw, axis)
            for k, x in enumerate(values):
                if axis == "severity" and not (math.isfinite(x) and 0.0 <= x <= 1.0):
                    raise UsageError(f"{at(f'{kp}.severity[{k}]')}: {x!r} is outside [0, 1]")
                _in(at, f"{kp}.{axis}[{k}]", x, lo, hi, unit)
            if len(set(values)) < len(values):
                raise UsageError(f"{at(f'{kp}.{axis}')}: a value is given twice")
        if sw.severity and not sw.case.faults:
            raise UsageError(f"{at(kp + '.severity')}: a severity sweep needs faults in its case template")


def check(wf: Workflow, at: Locator, known_faults: tuple[str, ...]) -> list[Case]:
    """Refuse bad cases and sweeps; return the expanded cases."""
    _check_sweep_axes(wf, at)
    names: dict[str, str] = {s: f"scenarios ({s})" for s in (*wf.scenarios, *known_faults)}
    for j, sw in enumerate(wf.sweep):
        if not _ID.match(sw.id):
            raise UsageError(f"{at(f'sweep[{j}].id')}: {sw.id!r} is not a name (letters, digits, _ . -)")
    cases = expand(wf)
    for c in cases:
        if c.sweep is None and not _ID.match(c.case.id):
            raise UsageError(f"{at(c.keypath + '.id')}: {c.case.id!r} is not a case name (letters, digits, _ . -; "
                             "every case needs one)")
        check_case(c.case, at, c.keypath, known_faults)
    for kp, name in [(c.keypath, c.case.id) for c in cases] + [(f"sweep[{j}]", sw.id) for j, sw in
                                                               enumerate(wf.sweep)]:
        if "__" in name:
            raise UsageError(f"{at(kp)}: {name!r}: '__' separates the parts of result file names")
        if name in names:
            raise UsageError(f"{at(kp)}: the name {name!r} is taken by {names[name]}: cases, sweeps, scenarios and "
                             "faults need names of their own")
        names[name] = kp
    return cases
