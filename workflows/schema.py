"""Typed schema of workflow files and the one loader that refuses bad input.

A workflow file is YAML mapping onto ``Workflow`` below. Unknown keys, missing required keys and
wrong types are refused with the file, line and key path (``UsageError``; the CLI exits 2 and
runs nothing). ``json_schema()`` publishes the same schema as JSON Schema for editors.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import re
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from plant.episode import ENVELOPE_METRICS, STEP_METRICS
from plant.faults import ALL_SCENARIO_NAMES
from workflows.errors import UsageError

LIBRARY = Path(__file__).resolve().parent / "library"
BUILTIN_CONTROLLERS = ("fcs", "teacher", "teacher_anchored")
"""controllers that need no file: the baseline FCS, the privileged teacher and its anchored form"""
CONTROLLER_KINDS = (*BUILTIN_CONTROLLERS, "fmu")
METRICS = ("crash_rate", "return_mean", "rms_h_ft", "rms_psi_deg", "rms_vt_fps", *ENVELOPE_METRICS, *STEP_METRICS)


@dataclass(frozen=True)
class ControllerSpec:
    id: str
    """controller id in results (dt, lstm, tcn, mlp, fcs, ...)"""
    kind: str
    """fcs (the baseline cascaded PID), teacher (the privileged LQR expert), teacher_anchored (the same
    expert without memory of its own flight: the DAgger labeller) or fmu (a controller FMU at ``path``)"""
    path: str | None = None
    """FMU path, relative to the workflow file's folder or the project root"""


def episode_stem(scenario: str, controller: str, seed: int) -> str:
    """The name of one test case's files (episodes/<stem>.json, trajectories/<stem>.parquet) and its id in
    the evidence: the one place it is spelled."""
    return f"{scenario}__{controller}__seed{seed:05d}"


WINDOW_EVENTS = ("start", "fault", "setpoint")
WINDOW_METRICS = ("rms_h_ft", "rms_psi_deg", "rms_vt_fps", *ENVELOPE_METRICS, *STEP_METRICS)
"""metrics a requirement may evaluate over a time window (from each episode's trajectory); the step
metrics (settling time, overshoot) exist only over a window"""


@dataclass(frozen=True)
class Window:
    """A time window of each flight, relative to an event of its test case."""

    event: str
    """start (t = 0), fault (the fault's onset: fault_time_s, or a case's first fault onset) or setpoint
    (the set-point change: setpoint_time_s, or a case's first set-point change)"""
    start_s: float = 0.0
    """window start, seconds after the event"""
    end_s: float | None = None
    """window end, seconds after the event (none: to the end of the flight)"""


@dataclass(frozen=True)
class Requirement:
    id: str
    text: str
    """the requirement as a sentence"""
    metric: str
    """one of crash_rate, return_mean, rms_h_ft, rms_psi_deg, rms_vt_fps, the envelope metrics
    (max_bank_deg, max_alpha_deg, max_nz_g, min_nz_g, min_h_ft) and, over a window only, the step
    metrics settling_time_h_s|psi_s|vt_s (with ``band``) and overshoot_h_ft|psi_deg|vt_fps"""
    scenario: str
    """what the threshold bounds: a scenario (its seeded episodes), a case id (that one flight) or a
    sweep id (every point of the sweep that trims)"""
    controller: str
    max: float | None = None
    """pass if metric <= max"""
    min: float | None = None
    """pass if metric >= min"""
    max_of: str | None = None
    """pass if metric <= factor x the same metric of this other controller on the same scenario
    (e.g. the DT's heading error at most the FCS's on the same test cases)"""
    min_of: str | None = None
    """pass if metric >= factor x the same metric of this other controller on the same scenario"""
    factor: float = 1.0
    """scale of the max_of / min_of reference"""
    band: float | None = None
    """settling_time_*: the error band the flight must enter and stay in, in the tracked signal's units
    (ft, deg, ft/s): the time to recover (after a fault) or to settle (after a set-point change)"""
    window: Window | None = None
    """evaluate the metric over this window of each flight only (e.g. the heading error from 30 s after
    the fault on: the error after settling). A flight that crashed before the window ends has no
    value there, and the requirement fails"""


@dataclass(frozen=True)
class SensorFaultDef:
    """A fault of one measured signal the controller reads (plant/sensor_faults.py)."""

    signal: str
    """a measured controller input: h_ft, psi_rad, vt_fps, alpha_rad, beta_rad, phi_rad, theta_rad,
    p_rad_s, q_rad_s, r_rad_s, u_fps, v_fps, w_fps, nx_g, ny_g, nz_g"""
    kind: str
    """bias, drift (value per s), scale, stuck, noise (value = std) or dropout (reads NaN)"""
    value: float = 0.0


@dataclass(frozen=True)
class FaultDef:
    """A user-defined fault scenario: overrides of the physical-parameter vector (plant/parameters.py:
    ``scale.<coef>`` multiplies, ``bias.<coef>`` adds, ``cg.x|y|z``, ``weight``, ``gear``,
    ``<surface>.jam`` with ``<surface>.jam_norm``, ``<surface>.min_norm|max_norm`` replace; actuator
    faults ``<surface>.rate_scale|lag_scale`` (degraded servo), ``<surface>.float`` (free surface),
    ``<surface>.runaway`` with ``<surface>.runaway_norm`` (runaway to a stop); engine faults
    ``engine.thrust_scale``, ``engine.out``)."""

    title: str
    parameters: dict[str, float] = field(default_factory=dict)
    sensors: list[SensorFaultDef] = field(default_factory=list)
    """sensor faults: only what the controller reads is corrupted (the aircraft, metrics and teacher
    keep the truth)"""
    description: str = ""
    notes: str = ""
    severity: float = 1.0
    """0..1: each parameter moves that far from its default to the given value (a jam engages for any
    severity > 0), as plant.faults.FaultScenario.at_severity scales the built-in faults"""


@dataclass(frozen=True)
class InitialCondition:
    """Where a case starts: trimmed, wings level, in the nominal airframe."""

    h_ft: float | None = None
    """altitude (ft), inside the envelope (4,000..24,000); a sweep over h_ft fills it in"""
    vt_fps: float | None = None
    """true airspeed (ft/s), inside the envelope (260..360); a sweep over vt_fps fills it in"""
    psi_deg: float = 0.0
    """heading (deg)"""


@dataclass(frozen=True)
class SetpointChange:
    """One timed change of the set-points; the ones it does not name stay."""

    time_s: float
    h_ft: float | None = None
    psi_deg: float | None = None
    vt_fps: float | None = None
    relative: bool = False
    """add to the set-points in force (a climb of 1,000 ft: h_ft: 1000, relative: true)"""


@dataclass(frozen=True)
class Intermittent:
    """A fault that comes and goes: on for ``on_s`` at the start of every ``period_s`` from its onset to
    its clear (or the end of the flight)."""

    period_s: float
    on_s: float


@dataclass(frozen=True)
class FaultWindow:
    """One fault of a case's schedule, from its onset to its clear."""

    fault: str
    """a built-in scenario or one of the workflow's ``faults:``"""
    onset_s: float
    clear_s: float | None = None
    """the fault clears (the plant returns to nominal) at this time; none: it stays to the end"""
    severity: float = 1.0
    """0..1, as FaultScenario.at_severity scales it"""
    ramp_s: float = 0.0
    """seconds over which the severity ramps from 0 to ``severity`` after the onset (0: at once)"""
    intermittent: Intermittent | None = None


@dataclass(frozen=True)
class CaseDef:
    """An explicit test case, flown once by every controller."""

    id: str = ""
    """the case's name in results (letters, digits, _ . -); a sweep names the cases it makes"""
    description: str = ""
    initial: InitialCondition = field(default_factory=InitialCondition)
    setpoints: list[SetpointChange] = field(default_factory=list)
    """timed set-point changes, any number; the set-points start at the initial condition"""
    faults: list[FaultWindow] = field(default_factory=list)
    """the fault schedule; windows must not overlap (one fault scenario is in force at a time)"""
    gusts: bool = True
    sensor_noise: bool = True
    seed: int = 0
    """seeds the gusts and the sensor noise"""


@dataclass(frozen=True)
class SweepDef:
    """A grid of cases: every combination of the values given, each a copy of ``case``."""

    id: str
    case: CaseDef
    """the template (no id: the sweep names each point ``<id>-h<h>-v<v>`` or ``<id>-s<severity>``)"""
    h_ft: list[float] = field(default_factory=list)
    """altitudes (ft) of an envelope sweep (with vt_fps: the grid h x V)"""
    vt_fps: list[float] = field(default_factory=list)
    severity: list[float] = field(default_factory=list)
    """severities (0..1) given to every fault of the template's schedule"""


@dataclass(frozen=True)
class Workflow:
    workflow: str
    """name of the workflow"""
    controllers: list[ControllerSpec]
    scenarios: list[str] = field(default_factory=list)
    """seeded scenarios: ``episodes`` test cases each, drawn from the seeds (a workflow needs scenarios,
    cases or sweeps)"""
    description: str = ""
    episodes: int = 3
    """episodes per scenario and controller (paper: 100)"""
    seed: int = 0
    """first episode seed; episode i uses seed + i, the same for every controller"""
    steps: int = 1000
    """episode length in 0.1 s steps"""
    fault_time_s: float = 10.0
    setpoint_time_s: float = 20.0
    gusts: bool = True
    sensor_noise: bool = True
    episode_timeout_s: float = 300.0
    """wall time an episode may take in its worker before the worker is killed and the episode recorded
    as a controller error (a controller FMU that hangs); 1000-step episodes take seconds
    (``python benchmarks/fault_matrix.py`` measures them), so the default only catches hangs"""
    requirements: list[Requirement] = field(default_factory=list)
    faults: dict[str, FaultDef] = field(default_factory=dict)
    """user-defined fault scenarios by name, usable in ``scenarios`` beside the built-in ones"""
    cases: list[CaseDef] = field(default_factory=list)
    """explicit test cases, each flown once by every controller (beside the seeded scenarios)"""
    sweep: list[SweepDef] = field(default_factory=list)
    """grids of cases over altitude x airspeed or over fault severity"""
    lyapunov_onnx: str | None = None
    """neural Lyapunov function V(s) (training/lyapunov.py) for the report's energy plots"""
    attention_onnx: str | None = None
    """DT attention probe (training/attention.py, ``dt_attention.onnx`` next to the step model) for the
    report's attention maps before and after the fault; needs ``attention_controller``"""
    attention_controller: str | None = None
    """id of the controller whose flights the probe explains (the DT FMU it was exported with)"""


# --------------------------------------------------------------------------------- loading


def resolve(name: str) -> Path:
    """A path, or a bare name found in the shipped workflow library."""
    p = Path(name)
    if p.is_file():
        return p
    lib = LIBRARY / p.name
    if p.parent == Path(".") and lib.is_file():
        return lib
    raise UsageError(f"workflow file {name!r} not found (shipped workflows: "
                     f"{', '.join(sorted(x.name for x in LIBRARY.glob('*.yaml')))})")


_LAST_KEY = re.compile(r"(\.[^.\[\]]*|\[\d+\])$")


@dataclass(frozen=True)
class Locator:
    """``at(keypath)`` -> ``file:line: keypath``: where a key of the workflow file was written (the line
    of the key itself, or of the nearest enclosing key the file has)."""

    path: Path | str
    lines: dict[str, int] = field(default_factory=dict)

    def __call__(self, keypath: str, shown: str | None = None) -> str:
        k = keypath
        while k and k not in self.lines:
            m = _LAST_KEY.search(k)
            k = k[: m.start()] if m else ""
        line = self.lines.get(k)
        return f"{self.path}{'' if line is None else f':{line}'}: {shown or keypath}"


def _line_map(node: yaml.Node, keypath: str = "", out: dict[str, int] | None = None) -> dict[str, int]:
    """keypath (as the loader spells it: a.b[0].c) -> line of every key and list item of a YAML tree."""
    out = {} if out is None else out
    if isinstance(node, yaml.MappingNode):
        for knode, vnode in node.value:
            sub = f"{keypath}.{knode.value}" if keypath else str(knode.value)
            out.setdefault(sub, knode.start_mark.line + 1)
            _line_map(vnode, sub, out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out.setdefault(f"{keypath}[{i}]", item.start_mark.line + 1)
            _line_map(item, f"{keypath}[{i}]", out)
    return out


def _where(path: Path, node: yaml.Node | None, keypath: str) -> str:
    line = f":{node.start_mark.line + 1}" if node is not None else ""
    return f"{path}{line}: {keypath}"


def _convert(path: Path, node: yaml.Node, tp, keypath: str):
    origin = typing.get_origin(tp)
    if origin in (types.UnionType, typing.Union):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if isinstance(node, yaml.ScalarNode) and node.tag.endswith(":null"):
            return None
        return _convert(path, node, args[0], keypath)
    if origin is list:
        if not isinstance(node, yaml.SequenceNode):
            raise UsageError(f"{_where(path, node, keypath)} must be a list")
        (item,) = typing.get_args(tp)
        return [_convert(path, n, item, f"{keypath}[{i}]") for i, n in enumerate(node.value)]
    if origin is dict:
        if not isinstance(node, yaml.MappingNode):
            raise UsageError(f"{_where(path, node, keypath)} must be a mapping")
        _, item = typing.get_args(tp)
        out = {}
        for knode, vnode in node.value:
            sub = f"{keypath}.{knode.value}"
            if not isinstance(knode, yaml.ScalarNode) or not knode.value:
                raise UsageError(f"{_where(path, knode, keypath)}: keys must be names")
            if knode.value in out:
                raise UsageError(f"{_where(path, knode, sub)}: duplicate key")
            out[knode.value] = _convert(path, vnode, item, sub)
        return out
    if dataclasses.is_dataclass(tp):
        if not isinstance(node, yaml.MappingNode):
            raise UsageError(f"{_where(path, node, keypath)} must be a mapping")
        hints = typing.get_type_hints(tp)
        fields = {f.name: f for f in dataclasses.fields(tp)}
        values = {}
        for knode, vnode in node.value:
            key = knode.value
            sub = f"{keypath}.{key}" if keypath else key
            if key not in fields:
                raise UsageError(f"{_where(path, knode, sub)}: unknown key (allowed: {', '.join(fields)})")
            if key in values:
                raise UsageError(f"{_where(path, knode, sub)}: duplicate key")
            values[key] = _convert(path, vnode, hints[key], sub)
        missing = [n for n, f in fields.items() if n not in values and f.default is dataclasses.MISSING
                   and f.default_factory is dataclasses.MISSING]
        if missing:
            raise UsageError(f"{_where(path, node, keypath or '(top level)')}: missing required key(s) "
                             f"{', '.join(missing)}")
        return tp(**values)
    if not isinstance(node, yaml.ScalarNode):
        raise UsageError(f"{_where(path, node, keypath)} must be a {tp.__name__}")
    tag = node.tag.rsplit(":", 1)[-1]
    value = yaml.safe_load(node.value) if tag != "str" else node.value
    if tp is bool and isinstance(value, bool):
        return value
    if tp is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if tp is float and isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    if tp is str and tag == "str":
        return node.value
    raise UsageError(f"{_where(path, node, keypath)}: expected {tp.__name__}, got {node.value!r}")


def register_faults(wf: Workflow, path: Path | str | Locator = "workflow") -> None:
    """Define the workflow's own faults in this process (plant.faults.define_scenario), each checked
    parameter by parameter; an error names the file, line and key. Idempotent: workers call it too."""
    from plant import parameters
    from plant.errors import InvalidValueError, UnknownParameterError
    from plant.faults import define_scenario
    from plant.sensor_faults import SensorFault

    at = path if isinstance(path, Locator) else Locator(path)
    for name, f in wf.faults.items():
        where = f"faults.{name}"
        for key, value in f.parameters.items():  # one by one, so the error names the key
            try:
                parameters.validate({key: value})
            except (UnknownParameterError, InvalidValueError) as e:
                raise UsageError(f"{at(f'{where}.parameters.{key}')}: {e}") from None
        sensors = []
        for i, sf in enumerate(f.sensors):
            try:
                sensors.append(SensorFault(sf.signal, sf.kind, sf.value))
            except InvalidValueError as e:
                raise UsageError(f"{at(f'{where}.sensors[{i}]')}: {e}") from None
        try:
            define_scenario(name, f.title, dict(f.parameters), f.description, f.notes, f.severity, tuple(sensors))
        except (UnknownParameterError, InvalidValueError) as e:
            raise UsageError(f"{at(where)}: {e}") from None


def _check_requirements(wf: Workflow, at: Locator, cases: list) -> None:
    from workflows.cases import event_times

    ids = [c.id for c in wf.controllers]
    targets = {s: {"start": 0.0, "fault": wf.fault_time_s, "setpoint": wf.setpoint_time_s} for s in wf.scenarios}
    targets |= {c.case.id: event_times(c.case) for c in cases}
    for sw in wf.sweep:  # every point shares the template's schedule
        targets[sw.id] = event_times(sw.case)
    for i, r in enumerate(wf.requirements):
        kp = f"requirements[{i}]"

        def where(key: str = "", kp=kp, r=r) -> str:
            return at(f"{kp}.{key}" if key else kp, f"{kp} ({r.id})" + (f".{key}" if key else ""))

        if r.metric not in METRICS:
            raise UsageError(f"{where('metric')}: {r.metric!r} is not one of {', '.join(METRICS)}")
        if r.scenario not in targets:
            raise UsageError(f"{where('scenario')}: {r.scenario!r} is not among the workflow's scenarios, cases "
                             "or sweeps")
        if r.controller not in ids:
            raise UsageError(f"{where('controller')}: {r.controller!r} is not among the workflow's controllers")
        if r.max is None and r.min is None and r.max_of is None and r.min_of is None:
            raise UsageError(f"{where()}: needs a threshold: max, min, max_of or min_of")
        for key in ("max_of", "min_of"):
            ref = getattr(r, key)
            if ref is not None and ref not in ids:
                raise UsageError(f"{where(key)}: {ref!r} is not among the workflow's controllers")
            if ref is not None and ref == r.controller:
                raise UsageError(f"{where(key)}: {ref!r} is the requirement's own controller")
        if not (math.isfinite(r.factor) and r.factor > 0):
            raise UsageError(f"{where('factor')}: {r.factor!r} must be a finite number > 0")
        if r.window is None and r.metric in STEP_METRICS:
            raise UsageError(f"{where('metric')}: {r.metric} is a step-response metric: it needs a window (which "
                             "event it responds to)")
        if r.band is not None and not r.metric.startswith("settling_time"):
            raise UsageError(f"{where('band')}: only a settling_time metric has a band")
        if r.window is not None:
            w = r.window
            if r.metric not in WINDOW_METRICS:
                raise UsageError(f"{where('window')}: metric {r.metric!r} has no windowed form (windowed metrics: "
                                 f"{', '.join(WINDOW_METRICS)})")
            if w.event not in WINDOW_EVENTS:
                raise UsageError(f"{where('window.event')}: {w.event!r} is not one of {', '.join(WINDOW_EVENTS)}")
            if not (math.isfinite(w.start_s) and w.start_s >= 0):
                raise UsageError(f"{where('window.start_s')}: {w.start_s!r} must be a finite time >= 0")
            if w.end_s is not None and not (math.isfinite(w.end_s) and w.end_s > w.start_s):
                raise UsageError(f"{where('window.end_s')}: {w.end_s!r} must be a finite time > start_s")
            if r.metric.startswith("settling_time") and not (r.band is not None and math.isfinite(r.band)
                                                             and r.band > 0):
                raise UsageError(f"{where('band')}: {r.metric} needs a band > 0 (the error band to settle in)")
            t_event = targets[r.scenario][w.event]
            if t_event is None:
                raise UsageError(f"{where('window.event')}: {r.scenario!r} has no {w.event} event to start the "
                                 "window from")
            t0 = t_event + w.start_s
            if t0 >= wf.steps * 0.1:
                raise UsageError(f"{where('window')}: starts at {t0:g} s, after the flights end ({wf.steps * 0.1:g} s)")


def _check_semantics(at: Locator, wf: Workflow) -> None:
    from workflows.cases import check as check_cases

    register_faults(wf, at)
    known = (*ALL_SCENARIO_NAMES, *wf.faults)
    for i, s in enumerate(wf.scenarios):
        if s not in known:
            raise UsageError(f"{at(f'scenarios[{i}]')}: unknown scenario {s!r} (known: {', '.join(known)})")
    ids = [c.id for c in wf.controllers]
    for i, c in enumerate(wf.controllers):
        if c.kind not in CONTROLLER_KINDS:
            raise UsageError(f"{at(f'controllers[{i}].kind')}: {c.kind!r} is not one of {', '.join(CONTROLLER_KINDS)}")
        if c.kind == "fmu" and not c.path:
            raise UsageError(f"{at(f'controllers[{i}]', f'controllers[{i}].path')}: an fmu controller needs a path")
        if ids.count(c.id) > 1:
            raise UsageError(f"{at(f'controllers[{i}].id')}: duplicate controller id {c.id!r}")
    if not wf.controllers or not (wf.scenarios or wf.cases or wf.sweep):
        raise UsageError(f"{at('')}: a workflow needs at least one controller, and scenarios, cases or a sweep")
    for name, v, lo in (("episodes", wf.episodes, 1), ("steps", wf.steps, 1), ("seed", wf.seed, 0)):
        if v < lo:
            raise UsageError(f"{at(name)}: {v} must be >= {lo}")
    if not wf.episode_timeout_s > 0:
        raise UsageError(f"{at('episode_timeout_s')}: {wf.episode_timeout_s} must be > 0")
    cases = check_cases(wf, at, known)
    _check_requirements(wf, at, cases)
    if wf.attention_onnx and wf.attention_controller is None:
        raise UsageError(f"{at('attention_onnx', 'attention_controller')}: attention_onnx needs the id of the "
                         "controller it explains")
    if wf.attention_controller is not None:
        if not wf.attention_onnx:
            raise UsageError(f"{at('attention_controller')}: has no effect without attention_onnx")
        if wf.attention_controller not in ids:
            raise UsageError(f"{at('attention_controller')}: {wf.attention_controller!r} is not among the "
                             f"workflow's controllers")


def load_workflow(name: str) -> tuple[Workflow, Path, str]:
    """(workflow, resolved path, sha256 of the file). A file with ``kind: pipeline`` loads as a
    training Pipeline (workflows/pipeline.py)."""
    path = resolve(name)
    text = path.read_text()
    try:
        root = yaml.compose(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f":{mark.line + 1}" if mark else ""
        raise UsageError(f"{path}{line}: malformed YAML: {getattr(e, 'problem', e)}") from None
    if root is None:
        raise UsageError(f"{path}: empty workflow file")
    kind = next((v.value for k, v in getattr(root, "value", []) if getattr(k, "value", None) == "kind"), None) \
        if isinstance(root, yaml.MappingNode) else None
    if kind == "pipeline":
        from workflows.pipeline import Pipeline

        pl = _convert(path, root, Pipeline, "")
        if pl.rl is not None:
            from workflows.pipeline import check_rl_pipeline

            check_rl_pipeline(pl, path)
            return pl, path, hashlib.sha256(text.encode()).hexdigest()
        missing = [k for k in ("dataset", "train") if getattr(pl, k) is None]
        if missing:
            raise UsageError(f"{path}: missing required key(s) {', '.join(missing)} (or an rl: stage, for an RL "
                             "baseline)")
        if pl.train.model not in ("dt", "lstm", "tcn", "mlp"):
            raise UsageError(f"{path}: train.model: {pl.train.model!r} is not one of dt, lstm, tcn, mlp")
        from workflows.pipeline import check_dagger_stage

        check_dagger_stage(pl, path)
        if pl.export.attention_onnx and pl.train.model != "dt":
            raise UsageError(f"{path}: export.attention_onnx: only a DT (train.model: dt) has attention maps")
        for name, v in (("dataset.episodes", pl.dataset.episodes), ("dataset.steps", pl.dataset.steps),
                        ("train.steps", pl.train.steps), ("train.batch_size", pl.train.batch_size)):
            if v < 1:
                raise UsageError(f"{path}: {name}: {v} must be >= 1")
        return pl, path, hashlib.sha256(text.encode()).hexdigest()
    if kind is not None:
        raise UsageError(f"{path}: kind: {kind!r} is not a workflow kind (pipeline, or omit it for a campaign)")
    wf = _convert(path, root, Workflow, "")
    _check_semantics(Locator(path, _line_map(root)), wf)
    return wf, path, hashlib.sha256(text.encode()).hexdigest()


def json_schema() -> dict:
    """JSON Schema (draft 2020-12) of workflow files, from the dataclasses."""

    def sch(tp):
        origin = typing.get_origin(tp)
        if origin in (types.UnionType, typing.Union):
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            return {"anyOf": [sch(args[0]), {"type": "null"}]}
        if origin is list:
            return {"type": "array", "items": sch(typing.get_args(tp)[0])}
        if origin is dict:
            return {"type": "object", "additionalProperties": sch(typing.get_args(tp)[1])}
        if dataclasses.is_dataclass(tp):
            hints = typing.get_type_hints(tp)
            props = {f.name: sch(hints[f.name]) for f in dataclasses.fields(tp)}
            req = [f.name for f in dataclasses.fields(tp) if f.default is dataclasses.MISSING
                   and f.default_factory is dataclasses.MISSING]
            return {"type": "object", "properties": props, "required": req, "additionalProperties": False}
        return {str: {"type": "string"}, int: {"type": "integer"}, float: {"type": "number"},
                bool: {"type": "boolean"}}[tp]

    s = sch(Workflow)
    scenario = {"type": "string", "description": "a built-in scenario (the examples) or a name from faults:",
                "examples": list(ALL_SCENARIO_NAMES)}
    s["properties"]["scenarios"]["items"] = scenario
    fault_window = s["properties"]["cases"]["items"]["properties"]["faults"]["items"]
    fault_window["properties"]["fault"] = scenario
    s["properties"]["sweep"]["items"]["properties"]["case"]["properties"]["faults"]["items"] = fault_window
    for axis in ("h_ft", "vt_fps", "severity"):
        s["properties"]["sweep"]["items"]["properties"][axis]["minItems"] = 1
    s["properties"]["controllers"]["items"]["properties"]["kind"] = {"enum": list(CONTROLLER_KINDS)}
    s["properties"]["requirements"]["items"]["properties"]["metric"] = {"enum": list(METRICS)}
    s["properties"]["requirements"]["items"]["properties"]["window"]["anyOf"][0]["properties"]["event"] = {
        "enum": list(WINDOW_EVENTS)}
    s["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    s["title"] = "ftdt workflow"
    return s


SCHEMA_FILE = Path(__file__).resolve().parent / "schema" / "workflow.schema.json"

if __name__ == "__main__":  # python -m workflows.schema: regenerate the published JSON Schema
    import json

    SCHEMA_FILE.write_text(json.dumps(json_schema(), indent=1) + "\n")
    print(SCHEMA_FILE)
