"""Label gap: how far a controller's commands lie from the privileged teacher's labels along the
controller's *own* flights.

Open-loop imitation error on the teacher's data says little: what matters is the student's error
on the states the student itself reaches. Each step of a test case (plant.episode) the probe
asks the anchored teacher (training.teacher, no memory of its own flight, so its label depends on
the state, set-points and physical parameters alone: the DAgger labeller) what it would command,
and records |command - label| per channel; the controller's command is what flies.

A student may be trained against a labeller that differs from the anchored teacher in two recorded
ways (its ONNX step model's provenance, inside the FMU): with an integral action (training.integral)
its network learns the anchored label and flies it plus the integral term, so its labeller is the
anchored teacher plus that term, the integrators running along the flight being labelled; with
``jammed_label: center`` a jammed surface's own command is trained to the centre of its range, not to
the jam's position the anchored teacher gives. For such a controller the probe also records the gap
to that labeller (``mean_abs_trained``): the integrals come from the controller's own inputs through
the same numpy reference the export is checked against, so they are the FMU's to float precision.

Beside the gap the probe records the controller's tracking errors (altitude, heading, airspeed against
the set-points) and flies a reference controller, by default the anchored teacher, on the same test
cases: a gap says how far the commands lie from the labels, not whether the flight is worse. Where the
teacher's gains are steep a small offset of the flown state makes a large gap (after the jammed rudder
its label moves about 0.05 of aileron per degree of bank), so the RMS errors of both, phase by phase,
belong beside it.

Beside the gap between the commands the probe records the gap between what the two commands would fly
(``mean_abs_flown``): each limited to the surface's travel under the fault (``<surface>.min_norm`` and
``max_norm``; a saturated elevator travels +-0.05), and nothing on a surface that a jam, a float or a
runaway has taken from its command, where neither command moves it. A label beyond the travel asks for
a deflection the surface cannot make: a controller that stops short of it there, or goes further,
flies the same surface position (the actuator's lag aside), and its gap there says nothing about its
flight. The share of the steps whose label lies beyond the travel (``label_beyond_travel_share``) and
the gap there are recorded beside it.

With ``label_history`` (a DT's ONNX step model only, whose a-tokens carry the flown command) the probe
also runs a shadow copy of the step model on the same inputs, the flight still flown by the controller
itself, whose previous command in its state (the a-token of the next step) is overwritten every step
by the previous step's trained label (``mean_abs_label_history``, against that label): the network's
gap at its own states when the command history it conditions on is the teacher's instead of its own.
A network that leans on its last commands carries its own errors along; the difference between the two
gaps is what its own history holds.

    workflows label-gap --controller PATH.fmu [--scenario NAME ...] [--episodes N]
                        [--reference CONTROLLER | --no-reference] [--label-history] [--json]
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from plant.episode import Controller, run_episode, spec_from_seed, tracking_error
from plant.parameters import PARAMETER_NAMES
from plant.sim import ACTION_HIGH, ACTION_LOW
from plant.trim import TrimResult
from workflows.controllers import make_controller
from workflows.errors import UsageError

CHANNELS = ("aileron", "elevator", "rudder", "throttle")
"""the four commands, in the action's order (plant.signals.ACTION)"""
TRACKING = ("h_ft", "psi_deg", "vt_fps")
"""the tracking errors recorded beside the gap: altitude (ft), heading (deg), airspeed (ft/s), set-point
minus state as plant.episode.tracking_error gives them along the flight's trajectory"""
REFERENCE = "teacher_anchored"
"""the controller flown on the same test cases for its tracking errors, by default"""
STOP_TOLERANCE = 1e-3
"""a label within this of an actuator stop counts as at the stop, and one further than this beyond a
surface's travel under a fault as beyond it"""
SURFACES = CHANNELS[:3]
"""the channels with a surface behind them (plant.parameters' ``<surface>.*`` faults)"""
SETTLE_S = 40.0
"""the manoeuvre after the set-point change: the teacher's shaped ramps (3 deg/s, 30 ft/s climb) finish
a 90 deg, 1,000 ft change in about 33 s; from this long after the change on, the flight counts as settled"""


def _rms(e: np.ndarray) -> list[float] | list[None]:
    return [float(x) for x in np.sqrt(np.mean(e ** 2, axis=0))] if len(e) else [None] * len(TRACKING)


def phase_bounds(spec) -> tuple[tuple[str, int, int | None], ...]:
    """The test case's phases in steps: before the fault, from the fault to the set-point change, the
    manoeuvre (SETTLE_S after the change), settled flight to the end."""
    from plant.signals import CONTROL_PERIOD_S

    fault, change = round(spec.fault_time_s / CONTROL_PERIOD_S), round(spec.setpoint_time_s / CONTROL_PERIOD_S)
    settled = change + round(SETTLE_S / CONTROL_PERIOD_S)
    return (("before_fault", 0, fault), ("fault_to_change", fault, change), ("manoeuvre", change, settled),
            ("settled", settled, None))


@dataclass(frozen=True)
class TrainedLabeller:
    """How a student's training label differs from the anchored teacher's (module docstring)."""

    integral_action: dict | None = None
    """training.integral.IntegralAction's dict, as the step model flies it"""
    centre_jammed: bool = False
    """a jammed surface's own command was trained to 0"""

    @property
    def differs(self) -> bool:
        return self.integral_action is not None or self.centre_jammed

    def as_dict(self) -> dict:
        return {"integral_action": self.integral_action is not None,
                "jammed_label": "center" if self.centre_jammed else "teacher"}


def _step_model_provenance(path: str) -> dict:
    """The ``ftdt.provenance`` of a student's ONNX step model file (a pipeline's student_env.onnx, or
    the shipped dt_controller.onnx); UsageError naming the file where it has none that reads."""
    import onnx
    from google.protobuf.message import DecodeError

    from fmu_controller.contract import read_contract
    from fmu_controller.errors import ContractError

    try:
        return read_contract(onnx.load(path)).provenance
    except (OSError, ContractError, DecodeError, ValueError) as err:
        raise UsageError(f"step model {path!r}: not a readable student step model ({err})") from None


def gap_controller(spec: str) -> Controller:
    """A controller the probe can fly: make_controller's (a built-in or a controller FMU) or a student's
    ONNX step model (PATH.onnx, e.g. a gate candidate's student_env.onnx, flown as the FMU would fly it)."""
    if Path(spec).suffix != ".onnx":
        return make_controller(spec)
    from training.provenance import sha256_file
    from training.validate import OnnxStudent

    _step_model_provenance(spec)
    return OnnxStudent(spec, sha256_file(spec), name=Path(spec).stem)


def check_label_history(controller: str) -> None:
    """UsageError unless ``controller`` is a DT's ONNX step model whose a-tokens carry the flown command
    (its state opens with the previous command, training.dt_layout): the one kind whose command history
    the label-history shadow can overwrite."""
    if Path(controller).suffix != ".onnx":
        raise UsageError(f"--label-history: {controller!r} is not a step model (PATH.onnx): the shadow overwrites "
                         "the command history in the step model's state, which an FMU keeps to itself")
    prov = _step_model_provenance(controller)
    config = prov.get("config")
    model = config.get("model") if isinstance(config, dict) else None
    tokens = model.get("action_tokens") if isinstance(model, dict) else None
    if "context_steps" not in prov or tokens is not True:
        raise UsageError(f"--label-history: {controller!r} is not a DT step model whose a-tokens carry the flown "
                         "command (its provenance names no context_steps, or action_tokens is off)")


def trained_labeller(controller: str) -> TrainedLabeller:
    """The labeller recorded in a controller FMU's step model (resources/model.onnx, ``ftdt.provenance``)
    or in a step model file (PATH.onnx); a built-in controller or a model without that record: the
    anchored teacher's label as it is."""
    if Path(controller).suffix == ".onnx":
        prov = _step_model_provenance(controller)
        config = prov.get("config") if isinstance(prov.get("config"), dict) else {}
        return TrainedLabeller(prov.get("integral_action"), config.get("jammed_label") == "center")
    if Path(controller).suffix != ".fmu":
        return TrainedLabeller()
    import onnx
    from google.protobuf.message import DecodeError

    from fmu_controller.contract import read_contract
    from fmu_controller.errors import ContractError

    try:
        with zipfile.ZipFile(controller) as z:
            prov = read_contract(onnx.load_from_string(z.read("resources/model.onnx"))).provenance
    except (KeyError, zipfile.BadZipFile, OSError, ContractError, DecodeError) as err:
        raise UsageError(f"controller FMU {controller!r}: no readable step model in resources/model.onnx "
                         f"({err})") from None
    config = prov.get("config") if isinstance(prov.get("config"), dict) else {}
    return TrainedLabeller(prov.get("integral_action"), config.get("jammed_label") == "center")


def surface_travel(params: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per channel (CHANNELS): the lowest and highest position a command can fly under the faults in
    ``params`` (plant.parameters), and whether the command moves its surface at all (not jammed,
    floating or run away; plant/aircraft_data.py's FCS channel). The throttle's range is its command's."""
    lo = np.array([max(params[f"{s}.min_norm"], ACTION_LOW[i]) for i, s in enumerate(SURFACES)] + [ACTION_LOW[3]])
    hi = np.array([min(params[f"{s}.max_norm"], ACTION_HIGH[i]) for i, s in enumerate(SURFACES)] + [ACTION_HIGH[3]])
    moves = np.array([all(params[f"{s}.{k}"] <= 0.5 for k in ("jam", "float", "runaway")) for s in SURFACES]
                     + [True])
    return lo, hi, moves


class LabelProbe:
    """Wraps a controller: flies its commands and records their distance to the teacher's labels, and,
    with a ``labeller`` that differs, to the label it was trained against."""

    def __init__(self, inner: Controller, teacher: str = "anchored", labeller: TrainedLabeller | None = None,
                 shadow=None):
        from training.integral import IntegralAction
        from training.teacher import LqrTeacher, teacher_preset

        self.inner, self.name = inner, inner.name
        self._teacher = LqrTeacher(teacher_preset(teacher))
        self.labeller = labeller or TrainedLabeller()
        self._integral = (IntegralAction.from_dict(self.labeller.integral_action)
                          if self.labeller.integral_action is not None else None)
        self.gaps: list[np.ndarray] = []
        self.trained_gaps: list[np.ndarray] = []
        self.at_stop: list[np.ndarray] = []
        self.flown_gaps: list[np.ndarray] = []
        self.beyond_travel: list[np.ndarray] = []
        self.shadow = shadow
        """a DT's step model (training.collect.StudentStepModel) fed the same inputs, whose previous command
        (state[0:4], the a-token) is overwritten every step by the previous step's trained label"""
        self.history_gaps: list[np.ndarray] = []

    def reset(self, trim: TrimResult) -> None:
        from training.integral import N_INTEGRALS

        self.inner.reset(trim)
        self._trim, self._started = trim, False
        self._integrals = np.zeros(N_INTEGRALS, np.float32)
        self.gaps, self.trained_gaps, self.at_stop, self.flown_gaps, self.beyond_travel = [], [], [], [], []
        self.history_gaps, self._previous_label = [], None
        if self.shadow is not None:
            self.shadow.state[:] = 0.0

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray:
        action = np.asarray(self.inner.step(inputs, plant_info), dtype=float)
        params = dict(zip(PARAMETER_NAMES, (float(v) for v in plant_info["privileged"]), strict=True))
        if not self._started:
            self._teacher.reset(self._trim, params)
            self._started = True
        label = self._teacher.act(plant_info["state"], plant_info["setpoints"], params)
        # what flies is the command clipped to the actuator ranges (the env clips it the same way)
        flown = np.clip(action, ACTION_LOW, ACTION_HIGH)
        self.gaps.append(np.abs(flown - label))
        trained = np.asarray(label, dtype=float)
        if self.labeller.differs:
            if self.labeller.centre_jammed:
                trained = np.where([params.get(f"{c}.jam", 0.0) > 0.5 for c in CHANNELS], 0.0, trained)
            if self._integral is not None:  # the integrators as the step model runs them, on its own inputs
                self._integrals, flown_label = self._integral.step(trained, self._integrals,
                                                                   np.asarray(inputs, np.float32))
                trained = flown_label.astype(float)
            self.trained_gaps.append(np.abs(flown - trained))
        if self.shadow is not None:
            if self._previous_label is not None:  # the label as the a-token: what the step model keeps, clipped
                self.shadow.state[0, :len(CHANNELS)] = self._previous_label
            by_label = np.clip(self.shadow.act(np.asarray(inputs, dtype=np.float64)), ACTION_LOW, ACTION_HIGH)
            self._previous_label = np.clip(trained, ACTION_LOW, ACTION_HIGH).astype(np.float32)
            self.history_gaps.append(np.abs(by_label - trained))
        self.at_stop.append((np.abs(label - ACTION_LOW) <= STOP_TOLERANCE)
                            | (np.abs(label - ACTION_HIGH) <= STOP_TOLERANCE))
        lo, hi, moves = surface_travel(params)
        self.flown_gaps.append(np.where(moves, np.abs(np.clip(flown, lo, hi) - np.clip(label, lo, hi)), 0.0))
        self.beyond_travel.append(moves & ((label < lo - STOP_TOLERANCE) | (label > hi + STOP_TOLERANCE)))
        return action

    def close(self) -> None:
        self.inner.close()


def _mean_where(g: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Per channel, the mean of ``g`` over the steps ``mask`` marks (NaN where it marks none)."""
    n = mask.sum(axis=0)
    return np.where(n > 0, (g * mask).sum(axis=0) / np.maximum(n, 1), np.nan)


@dataclass(frozen=True)
class LabelGap:
    scenario: str
    controller: str
    episodes: int
    steps: int
    """steps flown in all (a crashed case stops at its crash)"""
    crashes: int
    mean_abs: tuple[float, float, float, float]
    """mean |command - label| over every step flown, per channel (CHANNELS order)"""
    stop_share: tuple[float, float, float, float] = (np.nan,) * 4
    """share of the steps whose label is at an actuator stop, per channel"""
    stop_gap: tuple[float, float, float, float] = (np.nan,) * 4
    """mean |command - label| over those steps (NaN where there are none): how far short of a stop
    the controller stays where the teacher commands it (training.dt.DTConfig.command_margin)"""
    mean_abs_trained: tuple[float, float, float, float] | None = None
    """mean |command - the label it was trained against| (TrainedLabeller), where that differs"""
    labeller: dict | None = None
    """TrainedLabeller.as_dict, where it differs"""
    by_phase: dict | None = None
    """phase (phase_bounds) -> {"steps": n, "mean_abs": per channel[, "mean_abs_trained": per channel],
    "rms_error": per TRACKING error[, "reference_steps": n, "reference_rms_error": per TRACKING error]}:
    where along the flight the gap lies (a privileged teacher knows a fault's new trim at once; the
    student has to infer it from the flight), and how well it tracks there"""
    rms_error: tuple[float, float, float] | None = None
    """RMS tracking errors over every step flown (TRACKING)"""
    reference: str | None = None
    """the controller flown on the same test cases for comparison (REFERENCE), or None"""
    reference_rms_error: tuple[float, float, float] | None = None
    """its RMS tracking errors over every step it flew"""
    reference_crashes: int | None = None
    """how many of the reference's flights on these test cases lost control"""
    mean_abs_flown: tuple[float, float, float, float] | None = None
    """mean |what the command flies - what the label would fly| (module docstring): both limited to the
    surface's travel under the fault, 0 on a surface that does not follow its command"""
    beyond_share: tuple[float, float, float, float] | None = None
    """share of the steps whose label lies beyond its surface's travel under the fault, per channel"""
    beyond_gap: tuple[float, float, float, float] | None = None
    """mean |command - label| over those steps (NaN where there are none)"""
    mean_abs_label_history: tuple[float, float, float, float] | None = None
    """with label_history: mean |the shadow step model's command - the trained label| (module docstring)"""

    @classmethod
    def from_flights(cls, scenario: str, flights: list[tuple], labeller: TrainedLabeller | None = None,
                     phases: tuple | None = None, reference_flights: list[tuple] | None = None) -> LabelGap:
        """The scenario's row from its flights: (|gap| per step, crashed, controller name, label at a stop
        [, |gap| to the trained labeller per step[, tracking errors per step[, |gap| between what they fly
        per step, label beyond the travel per step[, |gap| of the label-history shadow per step]]]]); ``phases``:
        phase_bounds of the flights' test cases;
        ``reference_flights``: the reference controller's on the same cases."""
        errors = lambda fs: np.concatenate([f[5] for f in fs]) if all(len(f) > 5 for f in fs) else None  # noqa: E731
        g = np.concatenate([f[0] for f in flights])
        stop = np.concatenate([f[3] for f in flights])
        stop_gap = _mean_where(g, stop)
        mean = (lambda a: a.mean(axis=0)) if len(g) else (lambda a: np.full(4, np.nan))
        flown = beyond_share = beyond_gap = None
        if all(len(f) > 7 for f in flights):
            flown = tuple(float(x) for x in mean(np.concatenate([f[6] for f in flights])))
            beyond = np.concatenate([f[7] for f in flights]).astype(bool)
            beyond_share = tuple(float(x) for x in mean(beyond))
            beyond_gap = tuple(float(x) for x in _mean_where(g, beyond))
        history = (tuple(float(x) for x in mean(np.concatenate([f[8] for f in flights])))
                   if all(len(f) > 8 for f in flights) else None)
        trained = None
        if labeller is not None and labeller.differs:
            trained = tuple(float(x) for x in mean(np.concatenate([f[4] for f in flights])))
        own = errors(flights)
        by_phase = None
        if phases is not None:
            keys = ([("mean_abs", 0)] + ([("mean_abs_trained", 4)] if trained is not None else [])
                    + ([("mean_abs_flown", 6)] if flown is not None else [])
                    + ([("mean_abs_label_history", 8)] if history is not None else []))
            by_phase = {}
            for name, a, b in phases:  # a crashed flight ends early: its later phases have fewer steps
                parts = {key: np.concatenate([f[k][a:b] for f in flights]) for key, k in keys}
                n = len(parts["mean_abs"])
                by_phase[name] = {"steps": n, **{key: [float(x) for x in part.mean(axis=0)] if n else [None] * 4
                                                 for key, part in parts.items()}}
                if own is not None:
                    by_phase[name]["rms_error"] = _rms(np.concatenate([f[5][a:b] for f in flights]))
                if reference_flights:
                    e = np.concatenate([f[5][a:b] for f in reference_flights])
                    by_phase[name].update(reference_steps=len(e), reference_rms_error=_rms(e))
        ref = errors(reference_flights) if reference_flights else None
        return cls(scenario, flights[0][2], len(flights), len(g), sum(f[1] for f in flights),
                   tuple(float(x) for x in mean(g)), tuple(float(x) for x in mean(stop)),
                   tuple(float(x) for x in stop_gap), trained,
                   labeller.as_dict() if trained is not None else None, by_phase,
                   None if own is None else tuple(_rms(own)),
                   reference_flights[0][2] if reference_flights else None,
                   None if ref is None else tuple(_rms(ref)),
                   sum(f[1] for f in reference_flights) if reference_flights else None,
                   flown, beyond_share, beyond_gap, history)

    def as_dict(self) -> dict:
        finite = lambda x: None if not np.isfinite(x) else x  # noqa: E731 (JSON has no NaN)
        return {"scenario": self.scenario, "controller": self.controller, "episodes": self.episodes,
                "steps": self.steps, "crashes": self.crashes,
                "mean_abs": dict(zip(CHANNELS, self.mean_abs, strict=True)),
                "label_at_stop_share": dict(zip(CHANNELS, self.stop_share, strict=True)),
                "gap_at_stop": {c: finite(v) for c, v in zip(CHANNELS, self.stop_gap, strict=True)},
                **({"mean_abs_trained": dict(zip(CHANNELS, self.mean_abs_trained, strict=True)),
                    "trained_labeller": self.labeller} if self.mean_abs_trained is not None else {}),
                **({"mean_abs_flown": dict(zip(CHANNELS, self.mean_abs_flown, strict=True)),
                    "label_beyond_travel_share": dict(zip(CHANNELS, self.beyond_share, strict=True)),
                    "gap_beyond_travel": {c: finite(v) for c, v in zip(CHANNELS, self.beyond_gap, strict=True)}}
                   if self.mean_abs_flown is not None else {}),
                **({"mean_abs_label_history": dict(zip(CHANNELS, self.mean_abs_label_history, strict=True))}
                   if self.mean_abs_label_history is not None else {}),
                **({"rms_error": dict(zip(TRACKING, self.rms_error, strict=True))}
                   if self.rms_error is not None else {}),
                **({"reference": self.reference, "reference_crashes": self.reference_crashes,
                    "reference_rms_error": dict(zip(TRACKING, self.reference_rms_error, strict=True))}
                   if self.reference is not None else {}),
                **({"by_phase": {name: {"steps": c["steps"],
                                        **{k: dict(zip(CHANNELS, c[k], strict=True))
                                           for k in ("mean_abs", "mean_abs_trained", "mean_abs_flown",
                                                     "mean_abs_label_history") if k in c},
                                        **{k: dict(zip(TRACKING, c[k], strict=True))
                                           for k in ("rms_error", "reference_rms_error") if k in c},
                                        **({"reference_steps": c["reference_steps"]} if "reference_steps" in c
                                           else {})}
                                 for name, c in self.by_phase.items()}} if self.by_phase is not None else {})}


def _fly(args: tuple) -> tuple:
    spec_str, scenario, seed, steps, teacher, labeller, *history = args
    shadow = None
    if history and history[0]:
        from training.collect import StudentStepModel
        from training.provenance import sha256_file

        shadow = StudentStepModel(spec_str, sha256_file(spec_str))
    probe = LabelProbe(gap_controller(spec_str), teacher, labeller, shadow)
    try:
        res = run_episode(spec_from_seed(scenario, seed, steps=steps), probe)
    finally:
        probe.close()
    rows = lambda a, dtype=float: np.array(a, dtype=dtype) if a else np.zeros((0, 4), dtype)  # noqa: E731
    # the trajectory's row k is the state the controller's step k saw: its first len(gaps) rows are the probe's
    errors = np.stack([tracking_error(res.trajectory, a) for a in ("h", "psi", "vt")], axis=1)[:len(probe.gaps)]
    return (rows(probe.gaps), res.crashed, res.controller, rows(probe.at_stop, bool), rows(probe.trained_gaps),
            errors, rows(probe.flown_gaps), rows(probe.beyond_travel, bool),
            *((rows(probe.history_gaps),) if shadow is not None else ()))


def label_gap(controller: str, scenarios: list[str], episodes: int, steps: int = 1000, seed: int = 0,
              teacher: str = "anchored", workers: int | None = None,
              reference: str | None = REFERENCE, label_history: bool = False) -> list[LabelGap]:
    """One LabelGap per scenario over the test cases ``seed .. seed + episodes - 1``, on all cores; for a
    controller trained against another labeller (trained_labeller), its gap to that one too; with a
    ``reference`` controller, that one's tracking errors on the same test cases beside the controller's;
    with ``label_history`` (check_label_history), the gap of its shadow fed the trained label as its history."""
    labeller = trained_labeller(controller)
    if label_history:
        check_label_history(controller)
    tasks = [(controller, s, seed + i, steps, teacher, labeller, label_history) for s in scenarios
             for i in range(episodes)]
    if reference is not None:
        tasks += [(reference, s, seed + i, steps, teacher, TrainedLabeller()) for s in scenarios
                  for i in range(episodes)]
    from training.validate import map_on_cores

    out = map_on_cores(_fly, tasks, workers)
    n = len(scenarios) * episodes
    return [LabelGap.from_flights(s, out[j * episodes:(j + 1) * episodes], labeller,
                                  phase_bounds(spec_from_seed(s, seed, steps=steps)),
                                  out[n + j * episodes:n + (j + 1) * episodes] if reference is not None else None)
            for j, s in enumerate(scenarios)]


__all__ = ["REFERENCE", "TRACKING", "LabelGap", "LabelProbe", "TrainedLabeller", "check_label_history",
           "gap_controller", "label_gap",
           "phase_bounds", "surface_travel", "trained_labeller"]
