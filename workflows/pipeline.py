"""Training pipelines as workflows (``kind: pipeline``): collect the expert dataset with the
privileged teacher, train a student, export its ONNX step model, build its FMU, write a manifest.
An RL baseline's pipeline has an ``rl:`` stage instead of ``dataset:`` and ``train:``: it trains the
agent in the plant's env (training/train_rl.py), then exports and builds the same way.

Each stage resumes: the dataset collection skips finished shards, training continues from its
checkpoint, export and FMU build are redone from the checkpoint (they take seconds). torch (and
stable-baselines3, for an ``rl:`` stage) is imported only here, when a pipeline runs; campaigns never
need it.
"""

from __future__ import annotations

import json
import math
import os
import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path

from training.average import check_average
from training.configs import (
    JAMMED_LABELS,
    LYAPUNOV_REFERENCES,
    PRECISIONS,
    DTConfig,
    LyapunovConfig,
    TrainDTConfig,
    TrainRLConfig,
)
from training.integral import IntegralRecipe
from training.provenance import atomic_write_bytes, sha256_file
from workflows.errors import UsageError


@dataclass(frozen=True)
class DatasetStage:
    out: str
    """dataset folder"""
    episodes: int = 2000
    steps: int = 1000
    seed: int = 0
    episodes_per_shard: int = 20
    teacher: str = "ramp"
    """the teacher that flies the expert data and labels every DAgger round: ramp (the default expert)
    or anchored (no memory of its own flight; training.teacher.TEACHER_PRESETS)"""
    airframe_design: float = 0.0
    """share of randomized-airframe draws that are the design airframe (plant.randomization.AirframeMix)"""
    airframe_sparse: float = 0.0
    """share of draws that perturb only 1..airframe_sparse_rows rows of the paper's table; the rest of
    the draws perturb every row at once (the paper's). Used by the expert data and every DAgger round"""
    airframe_sparse_rows: int = 3
    airframe_jam: float = 0.0
    """share of randomized episodes whose rudder jams at a random time (5-60 s) and deflection (0.1 to
    airframe_jam_max_norm of its travel, either sign) for the rest of the flight; 0: none (the paper)"""
    airframe_jam_max_norm: float = 0.7
    airframe_jam_aileron: float = 0.0
    """share of those jams that jam the aileron instead (0.1 to airframe_jam_aileron_max_norm of its
    travel, either sign); 0: rudder jams only"""
    airframe_jam_aileron_max_norm: float = 0.3
    airframe_engine: float = 0.0
    """share of the randomized episodes without a jam whose engine loses thrust at a random time (5-60
    s) for the rest of the flight, to a thrust scale uniform in [0, airframe_engine_max_scale] (0: the
    engine out); 0: none (the paper)"""
    airframe_engine_max_scale: float = 0.7
    airframe_dihedral: float = 0.0
    """share of the randomized episodes with neither a jam nor an engine fault whose dihedral effect
    (scale.Clb, scale.Clr) weakens or reverses at a random time (5-60 s) for the rest of the flight, each
    uniform in [airframe_dihedral_min_scale, 0.5], below the paper's range; 0: none (the paper)"""
    airframe_dihedral_min_scale: float = -1.5
    airframe_wing: float = 0.0
    """share of the randomized episodes, drawn before every other fault, in which one semi-wing is
    damaged at a random time (5-60 s) for the rest of the flight: the paper's semi-wing damage model at a
    lift loss uniform in [airframe_wing_min_loss, airframe_wing_max_loss] on either side
    (plant.randomization.WING_DAMAGE_LOSS; the matrix's damaged_wing is 0.3 on the right); 0: none"""
    airframe_wing_min_loss: float = 0.06
    airframe_wing_max_loss: float = 0.36

    def airframe_keys(self) -> dict:
        """The airframe mixture as the collection configs' keys (training.collect.CollectConfig). The
        jam and engine keys appear only when such faults are drawn, so a mix without them reads as it
        did before."""
        keys = {"airframe_design": self.airframe_design, "airframe_sparse": self.airframe_sparse,
                "airframe_sparse_rows": self.airframe_sparse_rows}
        if self.airframe_jam > 0.0:
            keys.update(airframe_jam=self.airframe_jam, airframe_jam_max_norm=self.airframe_jam_max_norm)
            if self.airframe_jam_aileron > 0.0:
                keys.update(airframe_jam_aileron=self.airframe_jam_aileron,
                            airframe_jam_aileron_max_norm=self.airframe_jam_aileron_max_norm)
        if self.airframe_engine > 0.0:
            keys.update(airframe_engine=self.airframe_engine,
                        airframe_engine_max_scale=self.airframe_engine_max_scale)
        if self.airframe_dihedral > 0.0:
            keys.update(airframe_dihedral=self.airframe_dihedral,
                        airframe_dihedral_min_scale=self.airframe_dihedral_min_scale)
        if self.airframe_wing > 0.0:
            keys.update(airframe_wing=self.airframe_wing, airframe_wing_min_loss=self.airframe_wing_min_loss,
                        airframe_wing_max_loss=self.airframe_wing_max_loss)
        return keys


TRAINER_KEYS: tuple[tuple[str, type, str], ...] = (
    *((k, TrainDTConfig, k) for k in ("steps", "batch_size", "lr", "weight_decay", "lyapunov_gamma", "start_windows",
                                      "burn_in_weight", "lr_schedule", "lr_min_ratio", "ema_decay", "seed",
                                      "jammed_label", "aux_weight", "precision")),
    *((k, DTConfig, k) for k in ("context_steps", "d_model", "n_layer", "n_head", "action_tokens", "command_margin")),
    ("lyapunov_steps", LyapunovConfig, "steps"),
)
"""the ``train:`` keys that belong to a trainer: (key, its home in training/configs.py, the name there)"""


def _train_stage() -> type:
    """The ``train:`` stage: its own keys (``out``, the checkpoint folder; ``model``, dt or a student
    baseline: lstm, tcn, mlp at their default sizes; ``include``, students only: dataset folders
    already collected, each checked against its manifest, aggregated after the pipeline's own, e.g.
    the shipped DT's DAgger rounds, so that a baseline learns from the DT's data) and the trainers'
    keys of TRAINER_KEYS, each with the type and default of its home (the students' trainer,
    training/train_student.py, shares steps, batch_size, lr, weight_decay, seed and jammed_label (teacher,
    or center: a jammed surface's own label at 0), with the same defaults). DT only: action_tokens
    (False: the a-tokens carry no command), command_margin (> 0 stretches the output squash past the
    stops and clips the flown command; 0 the plain tanh), start_windows (all, or long: only flights of a
    whole window), burn_in_weight (of the first training), lr_schedule with lr_min_ratio (constant, or
    cosine: decay to lr_min_ratio x lr at the end of the first training and of every DAgger round),
    ema_decay (> 0 flies, fine-tunes and exports a moving average of the weights), aux_weight (> 0: an
    auxiliary head predicts the airframe's parameter vector from the history, in the first training
    and every round), precision (fp32, or bf16: the forward pass in bfloat16 on the CPU's matrix units,
    in the first training, every round and every polish)."""
    import typing
    from dataclasses import fields, make_dataclass

    keys = []
    for key, home, name in TRAINER_KEYS:
        default = next(f.default for f in fields(home) if f.name == name)
        keys.append((key, typing.get_type_hints(home)[name], field(default=default)))
    stage = make_dataclass("TrainStage", [("out", str), ("model", str, field(default="dt")), *keys,
                                          ("include", list[str], field(default_factory=list))], frozen=True)
    stage.__module__ = __name__
    return stage


TrainStage = _train_stage()


def _rl_stage() -> type:
    """The ``rl:`` stage: ``out`` (the checkpoint folder) and every key of training.configs.TrainRLConfig,
    with its type and default there (the agent, the algorithm, the step budget, the algorithms' settings)."""
    import typing
    from dataclasses import fields, make_dataclass

    hints = typing.get_type_hints(TrainRLConfig)
    keys = [(f.name, hints[f.name], field(default=f.default)) for f in fields(TrainRLConfig)]
    stage = make_dataclass("RLStage", [("out", str), *keys], frozen=True)
    stage.__module__ = __name__
    return stage


RLStage = _rl_stage()


@dataclass(frozen=True)
class DaggerStage:
    """DAgger rounds after the first training: round i exports the current student, flies it with the
    teacher labelling (training.collect.DaggerConfig) and fine-tunes on all data so far. For the DT and
    for the baselines (lstm, tcn, mlp: their own rounds, after the data of ``train.include``); the keys
    of DT_ONLY_DAGGER_KEYS change the DT's model or loss and are refused for a baseline."""

    out: str
    """folder of the rounds' datasets (round-1, round-2, ...); checkpoints go to <train.out>/round-i"""
    rounds: int = 3
    episodes: int = 150
    """episodes per round"""
    teacher_fraction: float = 0.5
    """beta of round 1: probability that a step is flown by the teacher"""
    teacher_fraction_decay: float = 0.5
    """beta of round i = teacher_fraction * decay ** (i - 1)"""
    steps: int = 300
    """fine-tuning steps per round"""
    nominal_fraction: float = 0.25
    """fraction of a round's flights with the airframe as designed (training.collect.DaggerConfig)"""
    burn_in_weight: float = 0.0
    """loss weight of the cut-context burn-in steps while fine-tuning (training.train_dt.TrainDTConfig)"""
    airframe_jam: float | None = None
    """share of randomized flights with a rudder jam in the rounds from ``airframe_jam_from_round`` on
    (None: the dataset's airframe_jam in every round). Lets the last rounds fly more of the fault the
    student handles worst while the earlier rounds, and their data, stay as they were"""
    airframe_jam_from_round: int = 1
    airframe_jam_to_round: int | None = None
    """last round that flies ``airframe_jam`` (None: every round from ``airframe_jam_from_round`` on);
    the rounds after it fly the dataset's share again"""
    airframe_jam_aileron: float | None = None
    """share of a round's jams on the aileron (DatasetStage.airframe_jam_aileron) in the rounds from
    ``airframe_jam_aileron_from_round`` on (None: the dataset's share in every round)"""
    airframe_jam_aileron_from_round: int = 1
    airframe_engine: float | None = None
    """share of randomized flights with an engine fault (DatasetStage.airframe_engine) in the rounds
    from ``airframe_engine_from_round`` on (None: the dataset's share in every round)"""
    airframe_engine_from_round: int = 1
    airframe_dihedral: float | None = None
    """share of randomized flights with a dihedral fault (DatasetStage.airframe_dihedral) in the rounds
    from ``airframe_dihedral_from_round`` on (None: the dataset's share in every round)"""
    airframe_dihedral_from_round: int = 1
    airframe_wing: float | None = None
    """share of randomized flights with a damaged semi-wing (DatasetStage.airframe_wing) in the rounds
    from ``airframe_wing_from_round`` on (None: the dataset's share in every round)"""
    airframe_wing_from_round: int = 1
    round_airframes: list[RoundAirframes] = field(default_factory=list)
    """rounds whose fault shares differ from what the keys above give them (RoundAirframes), each
    round at most once"""
    restart_from: WeightAverage | None = None
    """a weight average of earlier rounds (``{rounds: [15, 18], weights: [0.3, 0.7]}``, the gate's pick)
    that flies round ``restart_round`` and starts its fine-tuning, in place of the round before it; the
    rounds after it continue from it, and the round's manifest entry names it. DAgger labels the states
    its flyer visits, so a new fault kind's rounds can be flown by the network the gate picked instead of
    by the last round (measured on train_dt_wing.yaml: not enough by itself; the semi-wing cases flew at
    -389.0 off the last round's flights and -352.4 off the average's, README). None: each round
    continues the one before"""
    restart_round: int = 0
    part_weight: float = 1.0
    """in the fine-tuning of the rounds from ``part_weight_from_round`` on and in the polish: each of
    those rounds' data gives ``part_weight`` times as many windows as any part before them
    (training.train_dt.TrainDTConfig.late_parts, late_part_weight); 1: every part alike"""
    part_weight_from_round: int = 1
    jam_window_fraction: float = 0.0
    """fine-tuning of the rounds from ``jam_window_from_round`` on: share of the mid-flight windows
    that end with a jammed surface (training.train_dt.TrainDTConfig.jam_window_fraction)"""
    jam_window_from_round: int = 1
    jammed_label: str | None = None
    """the fine-tuning label of a jammed surface's own command in the rounds from
    ``jammed_label_from_round`` on (training.train_dt.TrainDTConfig.jammed_label: teacher or center;
    None: the first training's in every round). Applies to every part of the data the round trains on"""
    jammed_label_from_round: int = 1
    jammed_label_weights: dict[str, float] = field(default_factory=dict)
    """the loss weight of a jammed surface's own command label, per surface, in the rounds from
    ``jammed_label_weights_from_round`` on (training.train_dt.TrainDTConfig.jammed_label_weights:
    aileron, elevator or rudder -> weight in [0, 1], the others 1). {}: every label at weight 1 in every
    round. Applies to every part of the data the round trains on"""
    jammed_label_weights_from_round: int = 1
    command_margin: float | None = None
    """DT output squash of the rounds from ``command_margin_from_round`` on (training.dt.DTConfig.
    command_margin; None: the first training's in every round). The rounds fine-tune the previous
    round's weights under the stretched squash, so a recipe can add it to rounds already trained"""
    command_margin_from_round: int = 1
    fine_errors: list[float] | None = None
    """the fine error features of the rounds from ``fine_errors_from_round`` on (training.dt.DTConfig.
    fine_errors: c_h ft, c_psi rad, c_vt ft/s; None: the first training's in every round). The first
    such round widens the previous round's s-token embedding with zero columns, so it starts from
    the same function"""
    fine_errors_from_round: int = 1
    integral_action: IntegralRecipe | None = None
    """the integral term of the rounds from ``integral_action_from_round`` on (training.integral.
    IntegralRecipe: tau_s, limits, gain_scale, max_int_beta; None: none): the step model integrates its
    tracking errors and the sideslip and adds them to the network's command through the teacher's
    integral gains. The first such round flies the previous round's student with it. The DT's and the
    baselines' alike (training/integral.py; the baselines' step models take the same term)"""
    integral_action_from_round: int = 1
    lyapunov_reference: str | None = None
    """the Lyapunov hinge's reference in the rounds from ``lyapunov_reference_from_round`` on
    (training.train_dt.TrainDTConfig.lyapunov_reference: none, the paper's, or label: no worse than the
    teacher's label where it cannot decrease V; None: the first training's in every round)"""
    lyapunov_reference_from_round: int = 1
    aux_parameter_weights: dict[str, float] = field(default_factory=dict)
    """the auxiliary head's per-parameter loss weights in the rounds from ``aux_parameter_weights_from_round``
    on (training.train_dt.TrainDTConfig.aux_parameter_weights: parameter name -> weight, the others 1;
    needs train.aux_weight > 0). {}: every parameter alike in every round"""
    aux_parameter_weights_from_round: int = 1
    validation_episodes: int = 0
    """> 0: fly the first training's student and every round's on that many validation cases per
    scenario (training/validate.py; seeds apart from any campaign's) and ship the best; 0: ship the
    last round's"""
    validation_steps: int = 1000
    """length of a validation case"""
    validation_extra_scenarios: list[str] = field(default_factory=list)
    """scenarios that every validation stage flies beside the fault matrix's eight (plant.faults
    ALL_SCENARIO_NAMES: e.g. jammed_aileron, thrust_loss, engine_out), so that the gate sees the fault
    families a recipe trains beyond the matrix; each is flown and kept in the cache on its own, so naming
    one flies only its cases"""
    validation_scenario_episodes: dict[str, int] = field(default_factory=dict)
    """scenario (the matrix's or an extra one) -> cases per candidate in every stage that would fly fewer:
    a failure that strikes a few flights in a hundred, such as a departure after semi-wing damage, can
    decide which candidate is robust, and ten cases rarely show it. The scenario's cases are the stage's
    seeds and more, flown and kept in the cache on their own (or read from a larger stage already flown);
    the rest of a candidate's stage is the one it always had. {}: every scenario flies the stage's count"""
    validation_final_episodes: int = 0
    """> 0: a second, larger stage. The ``validation_final_top`` best candidates of the first stage fly
    that many cases per scenario (the first stage's seeds and more), and the best of them there ships.
    A failure that strikes a few cases in a hundred, such as a departure after semi-wing damage,
    rarely shows in ten cases a scenario; the second stage is sized to see it"""
    validation_final_top: int = 3
    """how many first-stage candidates fly the second stage"""
    validation_envelope: bool = False
    """the candidates fly the validation cases with the pipeline's ``export.envelope``, as the shipped step
    model flies (each exported once more with it, ``student_env.onnx`` in its folder); False: without it,
    as the rounds' own students flew"""
    validation_final_rounds: list[int] = field(default_factory=list)
    """candidates (0: the first training, i: round i) that fly the second stage besides the top ones,
    whatever their first-stage rank: an arm that adds rounds names the round shipped before it, so that
    it ships only what beats that round on the large stage"""
    validation_averages: list[WeightAverage] = field(default_factory=list)
    """further candidates of the gate's first stage: weight averages of rounds (``{rounds: [15, 18],
    weights: [0.7, 0.3]}``), each validated and ranked like a round, and shipped if it is the best
    (the shipped round's manifest entry then names the average); rounds that fine-tune the same first
    training stay close in weight space, so an average of a round that flies the matrix well and a
    later one that learned a new fault kind can keep most of both"""
    polish: list[Polish] = field(default_factory=list)
    """after the gate's first stage, fine-tune its best candidate once more on all the run's data, without
    new flights, at a low learning rate, once per entry (Polish: steps, lr, lyapunov_reference); each
    polished student flies the first stage's cases and ranks beside the others (and, among the best,
    flies the second stage). []: no polish"""
    validation_from_round: int = 0
    """the first candidate that may ship: 0 is the first training, i the student after round i. An
    arm that adds rounds to trained ones (a new fault kind in its data) ships one of its own rounds"""
    seed: int = 100000
    """episode seeds of round i start at seed + i * 10000 (apart from the expert data's)"""


@dataclass(frozen=True)
class Polish:
    """The gate's polish (DaggerStage.polish): ``steps`` of fine-tuning at ``lr`` from the first stage's
    best candidate (a round, a round as flown, or a weight average), on the first training's data and
    every round's, under the configuration of the candidate's round (the next round's for one flown with
    the next round's change; the first training's keys for the first training). A DAgger round's
    fine-tuning (train_dt.yaml: 0.0003, batch 16) moves the weights far enough that rounds 15-20
    validate between -210.5 and -268.4 over the same 110 cases; a tenth of that rate keeps what the
    rounds learned and fits their labels closer. DT only: ``lyapunov_reference`` for it
    (training.train_dt.TrainDTConfig.lyapunov_reference; None: the candidate's round's)."""

    steps: int = 300
    lr: float = 3e-5
    lyapunov_reference: str | None = None
    kept_commands: list[str] = field(default_factory=list)
    """DT only: commands (aileron, elevator, rudder, throttle) the polish keeps as the candidate commanded
    them (training.train_dt.TrainDTConfig.kept_commands), fitting only the others to the teacher's
    labels. []: every command fits the labels"""
    kept_weight: float = 1.0
    """with kept_commands: the factor on their loss weights (TrainDTConfig.kept_command_weight)"""
    self_history: float = 0.0
    """DT only: the share of the polish's windows whose command history carries the network's own one-step
    errors (TrainDTConfig.self_history). 0: the recorded history"""
    history_dropout: float = 0.0
    """DT only: the probability that each command token of the polish's windows is dropped
    (TrainDTConfig.history_dropout). 0: every token kept"""

    def label(self) -> str:
        kept = ""
        if self.kept_commands:
            kept = (f", keeping the {', '.join(self.kept_commands)} commands"
                    + (f" at {self.kept_weight:g}x weight" if self.kept_weight != 1.0 else ""))
        own = f", its own errors in {self.self_history:g} of the histories" if self.self_history else ""
        drop = f", {self.history_dropout:g} of the command tokens dropped" if self.history_dropout else ""
        return (f"polish ({self.steps} steps at {self.lr:g}"
                + (f", Lyapunov reference {self.lyapunov_reference}" if self.lyapunov_reference else "") + kept
                + own + drop + ")")

    def as_dict(self) -> dict:
        return {"steps": self.steps, "lr": self.lr,
                **({"lyapunov_reference": self.lyapunov_reference} if self.lyapunov_reference else {}),
                **({"kept_commands": list(self.kept_commands)} if self.kept_commands else {}),
                **({"kept_weight": self.kept_weight} if self.kept_weight != 1.0 else {}),
                **({"self_history": self.self_history} if self.self_history else {}),
                **({"history_dropout": self.history_dropout} if self.history_dropout else {})}

    def folder_tag(self) -> str:
        return (f"s{self.steps}-lr{self.lr:g}" + (f"-{self.lyapunov_reference}" if self.lyapunov_reference else "")
                + "".join(f"-keep-{c}" for c in self.kept_commands)
                + (f"-x{self.kept_weight:g}" if self.kept_weight != 1.0 else "")
                + (f"-own{self.self_history:g}" if self.self_history else "")
                + (f"-drop{self.history_dropout:g}" if self.history_dropout else ""))


@dataclass(frozen=True)
class WeightAverage:
    """A gate candidate that is no round of its own: the weighted mean of rounds' network weights
    (training.average.average_checkpoints), flown as the last of its rounds is flown."""

    rounds: list[int]
    """two or more DAgger rounds of this run, in increasing order"""
    weights: list[float]
    """one per round, positive, summing to 1"""

    def label(self) -> str:
        return "average of rounds " + ", ".join(f"{r} ({w:g})" for r, w in zip(self.rounds, self.weights, strict=True))

    def folder_name(self) -> str:
        return "average-" + "-".join(f"r{r}w{w:g}" for r, w in zip(self.rounds, self.weights, strict=True))


@dataclass(frozen=True)
class RoundAirframes:
    """One DAgger round's fault shares in place of those the other ``dagger:`` keys give it: a round of
    one fault family alone (``{round: 21, airframe_jam: 0, airframe_engine: 0, airframe_dihedral: 0,
    airframe_wing: 0.6}``), or a round that leaves a family out. A share not given keeps the round's
    value; the rounds before and after it are as the other keys say."""

    round: int
    airframe_jam: float | None = None
    airframe_jam_aileron: float | None = None
    airframe_engine: float | None = None
    airframe_dihedral: float | None = None
    airframe_wing: float | None = None

    def shares(self) -> dict[str, float]:
        return {k: v for k, v in vars(self).items() if k != "round" and v is not None}


@dataclass(frozen=True)
class ExportStage:
    controller_id: str
    onnx: str
    fmu: str
    lyapunov_onnx: str | None = None
    attention_onnx: str | None = None
    """DT only: the attention probe (training/attention.py) for a campaign's ``attention_onnx``"""
    platforms: list[str] = field(default_factory=lambda: ["linux64"])
    """FMI platforms the FMU carries binaries for (fmu_controller.build.PLATFORMS: linux64, win64)"""
    envelope: dict[str, float] | None = None
    """envelope protection of the shipped step model (training.envelope.Envelope: alpha_max_deg and
    alpha_gain; bank_max_deg, bank_gain and roll_rate_gain; speed_min_fps and speed_gain); the
    validation candidates fly without it"""


@dataclass(frozen=True)
class Pipeline:
    workflow: str
    kind: str
    """pipeline"""
    export: ExportStage
    dataset: DatasetStage | None = None
    train: TrainStage | None = None
    """a student's pipeline: both; an RL baseline's: neither (``rl:`` instead)"""
    rl: RLStage | None = None
    """an RL baseline's training in the plant's env (training/train_rl.py)"""
    description: str = ""
    dagger: DaggerStage | None = None
    manifest: str = "artifacts/MANIFEST.json"
    """manifest to add this pipeline's artifacts to"""


def check_rl_pipeline(pl: Pipeline, path: Path) -> None:
    """An ``rl:`` pipeline has no dataset, training or DAgger stage, exports no Lyapunov function or attention
    probe, and its keys make a valid TrainRLConfig; UsageError naming the key otherwise. Torch-free."""
    for key in ("dataset", "train", "dagger"):
        if getattr(pl, key) is not None:
            raise UsageError(f"{path}: {key}: an rl: pipeline trains in the plant's env; it has no {key}: stage")
    for key in ("lyapunov_onnx", "attention_onnx"):
        if getattr(pl.export, key):
            raise UsageError(f"{path}: export.{key}: only a DT pipeline (train.model: dt) exports one")
    try:
        _config(TrainRLConfig, pl.rl)
    except ValueError as e:
        raise UsageError(f"{path}: rl.{e}") from None


DT_ONLY_DAGGER_KEYS: tuple[str, ...] = ("burn_in_weight", "jam_window_fraction", "command_margin", "fine_errors",
                                         "lyapunov_reference", "part_weight", "restart_from",
                                         "aux_parameter_weights", "jammed_label_weights")
"""``dagger:`` keys of the DT's model or loss (with their ``*_from_round``), not of a baseline's"""


def _check_weight_average(avg: WeightAverage, where: str, first: int, last: int, which: str) -> None:
    """Two or more distinct, increasing rounds in first..last, one positive weight each, summing to 1;
    UsageError naming ``where`` and the value otherwise."""
    if len(avg.rounds) < 2 or len(avg.weights) != len(avg.rounds):
        raise UsageError(f"{where}: rounds {avg.rounds!r} and weights {avg.weights!r}: two or more rounds, "
                         "one weight each")
    if sorted(set(avg.rounds)) != list(avg.rounds) or not all(first <= r <= last for r in avg.rounds):
        raise UsageError(f"{where}: rounds {avg.rounds!r} must be distinct and increasing, in {first}..{last} "
                         f"({which})")
    try:
        check_average(len(avg.rounds), avg.weights)
    except ValueError as e:
        raise UsageError(f"{where}: {e}") from None


def check_dagger_stage(pl: Pipeline, path: Path) -> None:
    """The ``dagger:`` keys whose values the schema's types do not bound, and the DT's own keys in a
    baseline's rounds; UsageError naming the key and value otherwise. Torch-free, so ``workflows
    validate`` refuses them before anything runs."""
    if pl.export.envelope is not None:
        from training.envelope import Envelope

        try:
            Envelope.from_dict(pl.export.envelope)
        except ValueError as e:
            raise UsageError(f"{path}: export.{e}") from None
    if pl.train is not None and pl.train.jammed_label not in JAMMED_LABELS:
        raise UsageError(f"{path}: train.jammed_label: {pl.train.jammed_label!r} is not one of "
                         f"{', '.join(JAMMED_LABELS)}")
    if pl.train is not None and pl.train.precision not in PRECISIONS:
        raise UsageError(f"{path}: train.precision: {pl.train.precision!r} is not one of {', '.join(PRECISIONS)}")
    if pl.train is not None and pl.train.model != "dt" and pl.train.precision != "fp32":
        raise UsageError(f"{path}: train.precision: {pl.train.precision!r} is for the DT only (train.model: "
                         f"{pl.train.model}; the baselines train in fp32)")
    dg = pl.dagger
    if pl.dataset is not None:
        _check_airframes(pl.dataset, f"{path}: dataset")
    if dg is None:
        return
    for k, ra in enumerate(dg.round_airframes):
        where = f"{path}: dagger.round_airframes[{k}]"
        if not 1 <= ra.round <= dg.rounds:
            raise UsageError(f"{where}.round: {ra.round!r} must be a round, in 1..{dg.rounds}")
        if ra.round in [r.round for r in dg.round_airframes[:k]]:
            raise UsageError(f"{where}.round: round {ra.round} is given twice")
        if not ra.shares():
            raise UsageError(f"{where}: gives no share (airframe_jam, airframe_jam_aileron, airframe_engine, "
                             "airframe_dihedral, airframe_wing)")
    if pl.dataset is not None:
        for i in range(1, dg.rounds + 1):
            _check_airframes(_round_dataset(dg, pl.dataset, i), f"{path}: dagger round {i}")
    if pl.train is not None and pl.train.model != "dt":
        defaults = DaggerStage(out=dg.out)
        for key in DT_ONLY_DAGGER_KEYS:
            if getattr(dg, key) != getattr(defaults, key):
                raise UsageError(f"{path}: dagger.{key}: {getattr(dg, key)!r} is for the DT's rounds only "
                                 f"(train.model: {pl.train.model})")
    if dg.restart_from is not None:
        where = f"{path}: dagger.restart_from"
        ra = dg.restart_from
        if not 2 <= dg.restart_round <= dg.rounds:
            raise UsageError(f"{path}: dagger.restart_round: {dg.restart_round!r} must be a round after the first, "
                             f"in 2..{dg.rounds}")
        _check_weight_average(ra, where, 1, dg.restart_round - 1, "rounds before restart_round")
        if dg.integral_action is not None and len({r >= dg.integral_action_from_round
                                                   for r in (*ra.rounds, dg.restart_round)}) > 1:
            raise UsageError(f"{where}: rounds {ra.rounds!r} and round {dg.restart_round} fly with and without the "
                             f"integral action (from round {dg.integral_action_from_round})")
    elif dg.restart_round:
        raise UsageError(f"{path}: dagger.restart_round: {dg.restart_round!r} needs dagger.restart_from")
    if not (math.isfinite(dg.part_weight) and dg.part_weight > 0.0):
        raise UsageError(f"{path}: dagger.part_weight: {dg.part_weight!r} must be a number > 0")
    if dg.part_weight != 1.0 and not 1 <= dg.part_weight_from_round <= dg.rounds:
        raise UsageError(f"{path}: dagger.part_weight_from_round: {dg.part_weight_from_round!r} must be a "
                         f"round, in 1..{dg.rounds}")
    if not 0 <= dg.validation_from_round <= dg.rounds:
        raise UsageError(f"{path}: dagger.validation_from_round: {dg.validation_from_round!r} must be in "
                         f"0..{dg.rounds} (the first training, or a round)")
    for i in dg.validation_final_rounds:
        if not dg.validation_from_round <= i <= dg.rounds:
            raise UsageError(f"{path}: dagger.validation_final_rounds: {i!r} must be a candidate that may ship, in "
                             f"{dg.validation_from_round}..{dg.rounds} (validation_from_round..rounds)")
    from plant.faults import ALL_SCENARIO_NAMES, SCENARIO_NAMES

    for k, name in enumerate(dg.validation_extra_scenarios):
        where = f"{path}: dagger.validation_extra_scenarios[{k}]: {name!r}"
        if dg.validation_episodes <= 0:
            raise UsageError(f"{where} needs a validation stage (validation_episodes > 0)")
        if name not in ALL_SCENARIO_NAMES or name in SCENARIO_NAMES:
            raise UsageError(f"{where} must be a scenario outside the fault matrix's eight, one of "
                             f"{', '.join(n for n in ALL_SCENARIO_NAMES if n not in SCENARIO_NAMES)}")
        if name in dg.validation_extra_scenarios[:k]:
            raise UsageError(f"{where} is named twice")
    for name, n in dg.validation_scenario_episodes.items():
        where = f"{path}: dagger.validation_scenario_episodes.{name}"
        if dg.validation_episodes <= 0:
            raise UsageError(f"{where} needs a validation stage (validation_episodes > 0)")
        if name not in SCENARIO_NAMES and name not in dg.validation_extra_scenarios:
            raise UsageError(f"{where}: not a scenario the gate flies (the fault matrix's "
                             f"{', '.join(SCENARIO_NAMES)} or validation_extra_scenarios)")
        final = dg.validation_final_episodes
        if not (n > dg.validation_episodes and (final <= 0 or n <= final)):
            raise UsageError(f"{where}: {n!r} cases must be more than validation_episodes "
                             f"({dg.validation_episodes})" + (f" and at most validation_final_episodes "
                                                              f"({final})" if final > 0 else ""))
    if dg.validation_envelope and (pl.export is None or pl.export.envelope is None or dg.validation_episodes <= 0):
        raise UsageError(f"{path}: dagger.validation_envelope: true needs export.envelope and a validation stage "
                         "(validation_episodes > 0)")
    if dg.validation_final_rounds and dg.validation_final_episodes <= 0:
        raise UsageError(f"{path}: dagger.validation_final_rounds: {dg.validation_final_rounds!r} needs a second "
                         f"stage (validation_final_episodes > 0)")
    for k, avg in enumerate(dg.validation_averages):
        where = f"{path}: dagger.validation_averages[{k}]"
        if dg.validation_episodes <= 0:
            raise UsageError(f"{where}: needs a validation stage (validation_episodes > 0)")
        _check_weight_average(avg, where, max(1, dg.validation_from_round), dg.rounds, "rounds that may ship")
        if dg.integral_action is not None and len({r >= dg.integral_action_from_round for r in avg.rounds}) > 1:
            raise UsageError(f"{where}: rounds {avg.rounds!r} fly with and without the integral action (from round "
                             f"{dg.integral_action_from_round}); only rounds flown alike can be averaged")
    if dg.jammed_label is not None and dg.jammed_label not in JAMMED_LABELS:
        raise UsageError(f"{path}: dagger.jammed_label: {dg.jammed_label!r} is not one of {', '.join(JAMMED_LABELS)}")
    if dg.aux_parameter_weights:
        if pl.train is not None and pl.train.model == "dt" and not pl.train.aux_weight > 0:
            raise UsageError(f"{path}: dagger.aux_parameter_weights: weigh the auxiliary head's loss, and "
                             f"train.aux_weight is {pl.train.aux_weight!r} (no head); give it > 0")
        try:
            TrainDTConfig(aux_weight=1.0, aux_parameter_weights=dict(dg.aux_parameter_weights))
        except ValueError as e:
            raise UsageError(f"{path}: dagger.{e}") from None
        if not 1 <= dg.aux_parameter_weights_from_round <= dg.rounds:
            raise UsageError(f"{path}: dagger.aux_parameter_weights_from_round: "
                             f"{dg.aux_parameter_weights_from_round!r} must be a round, in 1..{dg.rounds}")
    if dg.jammed_label_weights:
        try:
            TrainDTConfig(jammed_label_weights=dict(dg.jammed_label_weights))
        except ValueError as e:
            raise UsageError(f"{path}: dagger.{e}") from None
        if not 1 <= dg.jammed_label_weights_from_round <= dg.rounds:
            raise UsageError(f"{path}: dagger.jammed_label_weights_from_round: "
                             f"{dg.jammed_label_weights_from_round!r} must be a round, in 1..{dg.rounds}")
    for k, po in enumerate(dg.polish):
        where = f"{path}: dagger.polish[{k}]"
        if dg.validation_episodes <= 0:
            raise UsageError(f"{where}: polishes the gate's best candidate; it needs a validation stage "
                             "(validation_episodes > 0)")
        if not (isinstance(po.steps, int) and po.steps > 0):
            raise UsageError(f"{where}.steps: {po.steps!r} must be a positive number of steps")
        if not 0.0 < float(po.lr) < 1.0:
            raise UsageError(f"{where}.lr: {po.lr!r} must be in (0, 1)")
        if po in dg.polish[:k]:
            raise UsageError(f"{where}: {po.as_dict()!r} is named twice")
        ref = po.lyapunov_reference
        if ref is not None and ref not in LYAPUNOV_REFERENCES:
            raise UsageError(f"{where}.lyapunov_reference: {ref!r} is not one of {', '.join(LYAPUNOV_REFERENCES)}")
        if ref is not None and pl.train is not None and pl.train.model != "dt":
            raise UsageError(f"{where}.lyapunov_reference: {ref!r} is for the DT only (train.model: "
                             f"{pl.train.model})")
        if po.kept_commands:
            if pl.train is not None and pl.train.model != "dt":
                raise UsageError(f"{where}.kept_commands: {list(po.kept_commands)!r} is for the DT only "
                                 f"(train.model: {pl.train.model})")
            try:
                TrainDTConfig(kept_commands=tuple(po.kept_commands), kept_command_weight=po.kept_weight)
            except ValueError as e:
                raise UsageError(f"{where}.{e}".replace(".kept_command_weight", ".kept_weight")) from None
        elif po.kept_weight != 1.0:
            raise UsageError(f"{where}.kept_weight: {po.kept_weight!r} weighs the kept commands; it needs "
                             "kept_commands")
        for key in ("self_history", "history_dropout"):  # DT only, checked by TrainDTConfig
            value = getattr(po, key)
            if not value:
                continue
            if pl.train is not None and pl.train.model != "dt":
                raise UsageError(f"{where}.{key}: {value!r} is for the DT only (train.model: {pl.train.model})")
            try:
                TrainDTConfig(**{key: value})
            except ValueError as e:
                raise UsageError(f"{where}.{e}") from None
    if dg.lyapunov_reference is not None and dg.lyapunov_reference not in LYAPUNOV_REFERENCES:
        raise UsageError(f"{path}: dagger.lyapunov_reference: {dg.lyapunov_reference!r} is not one of "
                         f"{', '.join(LYAPUNOV_REFERENCES)}")
    if dg.fine_errors is not None:
        try:
            DTConfig(fine_errors=tuple(dg.fine_errors))
        except ValueError as e:
            raise UsageError(f"{path}: dagger.{e}") from None
    if dg.integral_action is not None:
        try:
            dg.integral_action.action()
        except ValueError as e:
            raise UsageError(f"{path}: dagger.{e}") from None


def _check_airframes(d: DatasetStage, where: str) -> None:
    """The airframe mixture of every ``airframe_*`` key of ``d``, drawn or not (a bad value is refused
    where it is written), or UsageError naming the key and its value."""
    from plant.errors import InvalidValueError
    from plant.randomization import AirframeMix

    try:
        AirframeMix(**{k.removeprefix("airframe_"): v for k, v in vars(d).items() if k.startswith("airframe_")})
    except InvalidValueError as e:
        raise UsageError(f"{where}: {e} (the airframe_* keys)") from None


def _config(cls, stage: TrainStage, **given):
    """``cls`` (a trainer's config dataclass) from the train stage's keys of the same name, plus
    ``given``: the stage keys are the trainers' own names, so no key is mapped by hand. ``model``
    (the stage's student kind) and ``out`` are the stage's own."""
    from dataclasses import fields

    names = {f.name for f in fields(cls)} - {"model", "out"} - set(given)
    return cls(**{f.name: getattr(stage, f.name) for f in fields(stage) if f.name in names}, **given)


def _relative(path: Path, base: Path) -> str:
    """``path`` relative to the checkout ``base`` for the manifest; as it was given first, so that a
    ``runs`` folder linked to another disk still reads ``runs/...``, then with links resolved."""
    for p, b in ((Path(os.path.abspath(path)), Path(os.path.abspath(base))), (path.resolve(), base.resolve())):
        try:
            return str(p.relative_to(b))
        except ValueError:
            pass
    return str(path)


def _resolve(base: Path, p: str) -> Path:
    q = Path(p)
    return q if q.is_absolute() else (base / q)


def _round_airframe_keys(dg: DaggerStage, d: DatasetStage, i: int) -> dict:
    """The airframe mixture of DAgger round ``i``: the dataset's, with the round's jam, aileron-jam,
    engine-fault, dihedral-fault and wing-fault shares."""
    return _round_dataset(dg, d, i).airframe_keys()


def _round_dataset(dg: DaggerStage, d: DatasetStage, i: int) -> DatasetStage:
    """The dataset stage with round ``i``'s airframe shares in place of its own."""
    last = dg.airframe_jam_to_round
    if dg.airframe_jam is not None and i >= dg.airframe_jam_from_round and (last is None or i <= last):
        d = replace(d, airframe_jam=dg.airframe_jam)
    if dg.airframe_jam_aileron is not None and i >= dg.airframe_jam_aileron_from_round:
        d = replace(d, airframe_jam_aileron=dg.airframe_jam_aileron)
    if dg.airframe_engine is not None and i >= dg.airframe_engine_from_round:
        d = replace(d, airframe_engine=dg.airframe_engine)
    if dg.airframe_dihedral is not None and i >= dg.airframe_dihedral_from_round:
        d = replace(d, airframe_dihedral=dg.airframe_dihedral)
    if dg.airframe_wing is not None and i >= dg.airframe_wing_from_round:
        d = replace(d, airframe_wing=dg.airframe_wing)
    for ra in dg.round_airframes:
        if ra.round == i:
            d = replace(d, **ra.shares())
    return d


def _late_parts(dg: DaggerStage, i: int) -> dict:
    """The part weighting (TrainDTConfig.late_parts, late_part_weight) of a fine-tune on the data of
    rounds 1..``i``: the rounds from ``dg.part_weight_from_round`` on weigh ``dg.part_weight``; {} where
    none does, so a recipe without it configures what it did before."""
    n = i - dg.part_weight_from_round + 1
    return {"late_parts": n, "late_part_weight": dg.part_weight} if dg.part_weight != 1.0 and n > 0 else {}


def _round_train_config(dg: DaggerStage, cfg, i: int):
    """The fine-tuning configuration of DAgger round ``i`` from the first training's ``cfg``."""
    model = cfg.model
    if dg.command_margin is not None and i >= dg.command_margin_from_round:
        model = replace(model, command_margin=dg.command_margin)
    if dg.fine_errors is not None and i >= dg.fine_errors_from_round:
        model = replace(model, fine_errors=tuple(dg.fine_errors))
    if dg.integral_action is not None and i >= dg.integral_action_from_round:
        model = replace(model, integral_action=dg.integral_action.action().as_dict())
    return replace(cfg, model=model, steps=dg.steps, warmup_steps=min(cfg.warmup_steps, 20), start_windows="all",
                   burn_in_weight=dg.burn_in_weight, **_late_parts(dg, i),
                   jam_window_fraction=dg.jam_window_fraction if i >= dg.jam_window_from_round else 0.0,
                   jammed_label=(dg.jammed_label if dg.jammed_label is not None and i >= dg.jammed_label_from_round
                                 else cfg.jammed_label),
                   lyapunov_reference=(dg.lyapunov_reference if dg.lyapunov_reference is not None
                                       and i >= dg.lyapunov_reference_from_round else cfg.lyapunov_reference),
                   aux_parameter_weights=(dict(dg.aux_parameter_weights) if i >= dg.aux_parameter_weights_from_round
                                          else cfg.aux_parameter_weights),
                   jammed_label_weights=(dict(dg.jammed_label_weights) if i >= dg.jammed_label_weights_from_round
                                         else cfg.jammed_label_weights))


@dataclass(frozen=True)
class _Learner:
    """What the DAgger rounds need of a student's trainer: ``train(folders, out, cfg, log=,
    init_checkpoint=)``, ``export(checkpoint folder, onnx path, controller_id=)``, the fine-tuning
    configuration of round i, ``round_config(i)``, and what of it goes into the round's manifest
    entry, ``round_notes(cfg)``."""

    train: object
    export: object
    round_config: object
    round_notes: object = lambda cfg: {}
    flight_export: object = lambda cfg: {}
    """round i's config -> the keyword arguments of ``export`` for the student that flies round i
    (the previous round's), where the round changes how it flies"""
    polish_config: object = lambda cfg, polish: replace(cfg, steps=polish.steps, lr=polish.lr,
                                                        warmup_steps=min(cfg.warmup_steps, 20))
    """(a round's config, Polish) -> the polish's fine-tuning configuration"""


def _dt_round_notes(cfg) -> dict:
    """The DT's round-specific settings, where they differ from the plain recipe's."""
    return {**({"command_margin": cfg.model.command_margin} if cfg.model.command_margin else {}),
            **({"fine_errors": list(cfg.model.fine_errors)} if cfg.model.fine_errors else {}),
            **({"integral_action": cfg.model.integral_action} if cfg.model.integral_action else {}),
            **({"jammed_label": cfg.jammed_label} if cfg.jammed_label != "teacher" else {}),
            **({"lyapunov_reference": cfg.lyapunov_reference} if cfg.lyapunov_reference != "none" else {}),
            **({"aux_parameter_weights": dict(cfg.aux_parameter_weights)} if cfg.aux_parameter_weights else {}),
            **({"jammed_label_weights": dict(cfg.jammed_label_weights)} if cfg.jammed_label_weights else {}),
            **({"late_parts": cfg.late_parts, "late_part_weight": cfg.late_part_weight}
               if cfg.late_parts and cfg.late_part_weight != 1.0 else {})}


def _dt_learner(dg: DaggerStage | None, cfg) -> _Learner:
    from training.train_dt import export, train

    def flight_export(round_cfg) -> dict:  # a round that adds the integral action flies with it
        return {"integral_action": round_cfg.model.integral_action} if round_cfg.model.integral_action else {}

    def polish_config(round_cfg, polish):
        ref = polish.lyapunov_reference or round_cfg.lyapunov_reference
        return replace(round_cfg, steps=polish.steps, lr=polish.lr, warmup_steps=min(round_cfg.warmup_steps, 20),
                       lyapunov_reference=ref, kept_commands=tuple(polish.kept_commands),
                       kept_command_weight=polish.kept_weight, self_history=polish.self_history,
                       history_dropout=polish.history_dropout,
                       **_late_parts(dg, dg.rounds))  # it trains on every round

    return _Learner(train, export, lambda i: _round_train_config(dg, cfg, i), _dt_round_notes, flight_export,
                    polish_config)


def _learner(pl: Pipeline) -> tuple[_Learner, object]:
    """The pipeline's learner (the DT's or a baseline's, train.model) and its first training's config."""
    t = pl.train
    if t.model == "dt":
        cfg = _config(TrainDTConfig, t, lyapunov=LyapunovConfig(steps=t.lyapunov_steps), model=_config(DTConfig, t))
        return _dt_learner(pl.dagger, cfg), cfg
    from training import train_student

    scfg = _config(train_student.TrainStudentConfig, t, kind=t.model)
    return _student_learner(pl.dagger, scfg), scfg


def _student_learner(dg: DaggerStage | None, scfg) -> _Learner:
    """A baseline's rounds fine-tune the previous round's weights for ``dagger.steps`` steps, with the
    DT's short warm-up, and take the integral action and the jammed label as the DT's rounds do
    (dagger.integral_action, dagger.jammed_label); the DT-only keys are refused before (check_dagger_stage)."""
    from training import train_student

    def export(folder: Path, path: Path, controller_id: str, **flight) -> dict:  # FMU contract: snake_case ids
        return train_student.export(folder, path, controller_id=controller_id.replace("-", "_"), **flight)

    def round_config(i: int):
        ia = (dg.integral_action.action().as_dict()
              if dg.integral_action is not None and i >= dg.integral_action_from_round else None)
        label = (dg.jammed_label if dg.jammed_label is not None and i >= dg.jammed_label_from_round
                 else scfg.jammed_label)
        return replace(scfg, steps=dg.steps, warmup_steps=min(scfg.warmup_steps, 20), integral_action=ia,
                       jammed_label=label)

    def flight_export(round_cfg) -> dict:  # a round that adds the integral action flies with it, as the DT's
        return {"integral_action": round_cfg.integral_action} if round_cfg.integral_action else {}

    def round_notes(round_cfg) -> dict:
        return {**flight_export(round_cfg),
                **({"jammed_label": round_cfg.jammed_label} if round_cfg.jammed_label != "teacher" else {})}

    return _Learner(train_student.train, export, round_config, round_notes, flight_export)



class StageClock:
    """The wall-clock seconds of a pipeline's stages, kept in ``path`` (``timings.json`` in the training
    folder) across resumes, so that a run from scratch is timed even when it is interrupted: each run of
    the pipeline appends one entry per stage as it starts (``seconds`` null) and fills it in when the
    stage ends. A stage that a resumed run finds done costs it well under a second. A stage stopped by
    an exception (Ctrl-C, SIGINT, an error) records its time so far with ``interrupted`` and counts it,
    though part of that work may be redone (a conservative total); an entry still open is a stage of a
    run killed outright (SIGKILL, power), whose time is not known and not counted (``summary`` reports
    both). ``path`` None: nothing is kept (the pipeline's own tests)."""

    def __init__(self, path: Path | None):
        self.path = path
        self.entries: list[dict] = []
        if path is not None and path.is_file():
            try:
                self.entries = json.loads(path.read_text())["stages"]
            except (ValueError, KeyError, TypeError) as err:
                raise UsageError(f"{path}: not a stage-timings file ({err}); move it aside to start its record "
                                 "afresh") from None

    def _write(self) -> None:
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_bytes(self.path, json.dumps({"stages": self.entries, **self.summary()}, indent=1).encode())

    @contextmanager
    def __call__(self, stage: str):
        entry = {"stage": stage, "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "seconds": None}
        self.entries.append(entry)
        self._write()
        t0 = time.perf_counter()
        try:
            yield
        except BaseException:  # Ctrl-C, SIGINT, an error: the time spent so far counts (its work may be lost)
            entry.update(seconds=round(time.perf_counter() - t0, 2), interrupted=True)
            self._write()
            raise
        entry["seconds"] = round(time.perf_counter() - t0, 2)
        self._write()

    def summary(self) -> dict:
        done = [e["seconds"] for e in self.entries if e["seconds"] is not None]
        return {"total_seconds": round(sum(done), 1), "stages_timed": len(done),
                "stages_interrupted": sum(e["seconds"] is None or bool(e.get("interrupted")) for e in self.entries),
                "stages_killed_untimed": len(self.entries) - len(done)}


@contextmanager
def _sigterm_as_interrupt():
    """Inside: SIGTERM (a scheduler's stop, ``kill``) raises KeyboardInterrupt in the pipeline, as Ctrl-C
    does, so that the stage it stops records its time (StageClock) before the run ends; a background
    job, whose SIGINT the shell ignores, is stopped this way too. Only from the main thread (signal
    handlers cannot be set elsewhere); the previous handler is restored on leaving."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise KeyboardInterrupt(f"signal {signum} (SIGTERM)")

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)

def _dagger_rounds(dg: DaggerStage, learner: _Learner, d: DatasetStage, folders: list[Path], run_dir: Path,
                   base: Path, wf_path: Path, log, clock: StageClock | None = None,
                   envelope: dict | None = None) -> tuple[Path, dict, list[dict], int]:
    """Round i: export the latest student, fly it with the teacher labelling, fine-tune on all data
    (``folders``, the first training's, then the rounds').

    Every piece resumes: a round's student file is written once (atomically) and pinned by sha256 in
    its dataset's configuration; collection skips finished shards; fine-tuning resumes its checkpoint.
    Returns the shipped checkpoint folder (the last round's, or the best on validation), the last
    training result, the rounds' datasets, the number of the shipped round (0: the first training)
    and the first training's validation (None without validation).
    """
    from training.collect import DaggerConfig, collect

    clock = clock or StageClock(None)
    folders = list(folders)
    parts: list[dict] = []
    prev, res = run_dir, {}
    for i in range(1, dg.rounds + 1):
        rdir = run_dir / f"round-{i}"
        rdir.mkdir(parents=True, exist_ok=True)
        student = rdir / "student.onnx"
        round_cfg = learner.round_config(i)
        if dg.restart_from is not None and i == dg.restart_round:
            prev = _average_checkpoint(run_dir, dg.restart_from)
            log(f"  dagger round {i} flies and continues the {dg.restart_from.label()}")
        beta = dg.teacher_fraction * dg.teacher_fraction_decay ** (i - 1)
        ds_i = _resolve(base, dg.out) / f"round-{i}"
        log(f"  dagger round {i}/{dg.rounds}: {dg.episodes} episodes, teacher flies {beta:.0%} of steps -> {ds_i}")
        airframes = _round_airframe_keys(dg, d, i)
        with clock(f"dagger round {i}: export and collect"):
            if not student.exists():
                tmp = rdir / ".student.onnx.tmp"
                learner.export(prev, tmp, controller_id=f"dagger-round-{i}-student", **learner.flight_export(round_cfg))
                tmp.replace(student)
            student_sha = sha256_file(student)
            m = collect(DaggerConfig(episodes=dg.episodes, episode_steps=d.steps, seed=dg.seed + 10000 * i,
                                     episodes_per_shard=d.episodes_per_shard, student_onnx=str(student),
                                     student_sha256=student_sha, teacher_fraction=beta,
                                     nominal_fraction=dg.nominal_fraction, teacher=d.teacher,
                                     **airframes),
                        ds_i, command=f"workflows run {wf_path}")
        crashes = sum(s.get("crashes", 0) for s in m["shards"])
        log(f"  dagger round {i}: {m['n_steps']} steps, {crashes} of {m['n_episodes']} episodes crashed")
        parts.append({"round": i, "dataset_sha256": m["dataset_sha256"],
                      **({"dataset_content_sha256": m["dataset_content_sha256"]}
                         if "dataset_content_sha256" in m else {}),
                      "student_sha256": student_sha, "steps": m["n_steps"],
                      "episodes": m["n_episodes"], "crashed_episodes": crashes, "teacher_fraction": beta,
                      "airframe_jam": airframes.get("airframe_jam", 0.0),
                      **({k: airframes[k] for k in ("airframe_jam_aileron", "airframe_jam_aileron_max_norm")}
                         if "airframe_jam_aileron" in airframes else {}),
                      **({k: airframes[k] for k in ("airframe_engine", "airframe_engine_max_scale")}
                         if "airframe_engine" in airframes else {}),
                      **({k: airframes[k] for k in ("airframe_dihedral", "airframe_dihedral_min_scale")}
                         if "airframe_dihedral" in airframes else {}),
                      **({k: airframes[k] for k in ("airframe_wing", "airframe_wing_min_loss",
                                                    "airframe_wing_max_loss")}
                         if "airframe_wing" in airframes else {}),
                      **({"restarted_from": {"rounds": list(dg.restart_from.rounds),
                                             "weights": list(dg.restart_from.weights)}}
                         if dg.restart_from is not None and i == dg.restart_round else {}),
                      **learner.round_notes(round_cfg)})
        folders.append(ds_i)
        with clock(f"dagger round {i}: fine-tune"):
            res = learner.train(folders, rdir, round_cfg,
                                log=lambda msg: log(f"  {msg}"), init_checkpoint=prev / "checkpoint.pt")
        prev = rdir
    shipped, first, kwargs = dg.rounds, None, {}
    if dg.validation_episodes > 0:
        prev, shipped, first, kwargs = _select_round(dg, learner, run_dir, prev, parts, log, clock, envelope, folders)
    return prev, res, parts, shipped, first, kwargs


def _next_round_change(learner: _Learner, i: int) -> dict:
    """The export keywords of the change with which round i + 1 flies checkpoint i (0: the first
    training), where it flies it otherwise than i was flown (the integral action); {} where not."""
    change = learner.flight_export(learner.round_config(i + 1))
    return change if change != (learner.flight_export(learner.round_config(i)) if i else {}) else {}


@dataclass(frozen=True)
class _Candidate:
    """One candidate of the validation gate: a checkpoint and the student file that flies for it."""

    round: int
    """0: the first training, i: round i (a weight average: its last round)"""
    folder: Path
    """the checkpoint's folder, shipped from if it wins"""
    student: Path
    """the ONNX step model that flies the validation cases"""
    export_keywords: dict = field(default_factory=dict)
    """how it ships: the change the next round flew it with (the integral action), {} for its own export"""
    as_flown: bool = False
    """flown as the next round flew it, with that round's change"""
    average: WeightAverage | None = None
    """the weight average it is, None for a round"""
    polish: Polish | None = None
    """the polish it is of the candidate in ``folder``'s parent record, None otherwise"""
    parent: str = ""
    """a polish: the candidate it fine-tuned (``round 18``, ``average of rounds ...``)"""


def _gate_candidates(dg: DaggerStage, learner: _Learner, run_dir: Path, last: Path,
                     envelope: dict | None) -> list[_Candidate]:
    """The gate's candidates in order (the first training, each round, a round as its next round flew
    it, the last round, the weight averages), each student exported once (with ``envelope`` for those
    that may ship)."""
    final = last / "student_out.onnx"  # the last round's own student (the others were flown in the next round)
    if not final.exists():
        tmp = last / ".student_out.onnx.tmp"
        learner.export(last, tmp, controller_id="dagger-final-student")
        tmp.replace(final)
    candidates: list[_Candidate] = []
    for i in range(0, dg.rounds):  # 0: the first training, which flies without a round's change
        folder, flown = (run_dir / f"round-{i}" if i else run_dir), run_dir / f"round-{i + 1}" / "student.onnx"
        change = _next_round_change(learner, i)
        if change:
            # round i + 1 flew this checkpoint with its own change: its own export is a candidate, and so is
            # the checkpoint with the change (the file round i + 1 flew), shipped with that change
            own = folder / "student_out.onnx"
            if not own.exists():
                tmp = folder / ".student_out.onnx.tmp"
                learner.export(folder, tmp,
                               controller_id=f"dagger-round-{i}-student" if i else "first-training-student")
                tmp.replace(own)
            candidates.append(_Candidate(i, folder, own))
            candidates.append(_Candidate(i, folder, flown, change, as_flown=True))
        else:
            candidates.append(_Candidate(i, folder, flown))
    candidates.append(_Candidate(dg.rounds, last, final))
    for avg in dg.validation_averages:
        candidates.append(_average_candidate(learner, run_dir, avg))
    if envelope is not None:
        candidates = [c if c.round < dg.validation_from_round else _with_envelope(learner, c, envelope)
                      for c in candidates]
    return candidates


def _select_round(dg: DaggerStage, learner: _Learner, run_dir: Path, last: Path, parts: list[dict],
                  log, clock: StageClock | None = None, envelope: dict | None = None,
                  folders: list[Path] | tuple = ()) -> tuple[Path, int, dict, dict]:
    """The checkpoint folder whose student flies the validation cases best (fewest crashes, then the
    highest mean return), its round, the first training's validation and the ``export`` keywords it
    ships with. With ``validation_final_episodes``, the first stage's best ``validation_final_top``
    (and every variant of the ``validation_final_rounds``) fly a second, larger stage and the best there
    ships. A round whose next round changes how a student flies (the integral action) is two candidates:
    its own export, and its checkpoint as the next round flew it (that round's change added, no
    retraining). Each student's result is kept in ``run_dir/validation.json`` by sha256 and stage size;
    each round's goes into its ``parts`` entry (``validation``, ``validation_final`` for the finalists;
    ``..._as_flown`` for the second variant). With ``envelope`` every candidate flies exported with it, as
    it would ship (dagger.validation_envelope). With ``dg.polish`` the first stage's best is fine-tuned
    once more on ``folders`` (the run's data) and ranks beside the others (``polish`` in the parent's
    record)."""
    clock = clock or StageClock(None)
    with clock("validation exports"):  # the candidates' students, written once (a resumed run: none)
        candidates = _gate_candidates(dg, learner, run_dir, last, envelope)
    cache_path = run_dir / "validation.json"
    cache = json.loads(cache_path.read_text()) if cache_path.is_file() else {}
    extra = tuple(dg.validation_extra_scenarios)
    more = dg.validation_scenario_episodes

    first: dict = {}

    def stage(indices: list[int], episodes: int, field: str, title: str) -> list[tuple]:
        rows = []
        for k in indices:
            c = candidates[k]
            i, onnx_file, as_flown, avg = c.round, c.student, c.as_flown, c.average
            if c.polish is not None or avg is not None:  # a candidate of its own, recorded under its round
                what = (f"the {c.polish.label()} of {_the(c.parent)}" if c.polish is not None
                        else f"the {avg.label()}")
                with clock(f"{title} of {what}"):
                    v = _validation(cache, cache_path, onnx_file, episodes, dg.validation_steps, extra, more)
                rows.append(_rank(v, k, extra))
                log(f"  {title} of {what}: crash {100 * v['crash_rate']:.1f} %, "
                    f"return {v['return_mean']:.1f} over {v['episodes']} cases" + _lost(v))
                entry = (_polish_entry(parts, first, c) if c.polish is not None
                         else _average_entry(parts[i - 1], avg))
                entry[field] = v
                continue
            with clock(f"{title} of round {i}" + (" as flown" if as_flown else "")):
                v = _validation(cache, cache_path, onnx_file, episodes, dg.validation_steps, extra, more)
            rows.append(_rank(v, k, extra))
            name = "first training" if i == 0 else f"after DAgger round {i}"
            name += f", as round {i + 1} flew it" if as_flown else ""
            log(f"  {title} of round {i} ({name}): "
                f"crash {100 * v['crash_rate']:.1f} %, return {v['return_mean']:.1f} over {v['episodes']} cases"
                + _lost(v))
            if i > 0:
                parts[i - 1][field + ("_as_flown" if as_flown else "")] = v
            elif as_flown:  # the first training as round 1 flew it
                first.setdefault("as_flown", {})[field] = v
            elif field == "validation":
                first.update(v)
        return rows

    eligible = [k for k, c in enumerate(candidates) if c.round >= dg.validation_from_round]
    rows = stage(eligible, dg.validation_episodes, "validation", "validation")
    parent = candidates[min(rows)[-1]]
    for polish in dg.polish:  # each polishes the first stage's best among the rounds and averages
        with clock(f"{polish.label()} of {_the(_candidate_name(parent))}"):
            candidates.append(_polished(learner, run_dir, parent, polish, list(folders), envelope, log))
        _polish_entry(parts, first, candidates[-1])
        rows += stage([len(candidates) - 1], dg.validation_episodes, "validation", "validation")
        eligible.append(len(candidates) - 1)
    best = min(rows)
    if dg.validation_final_episodes > 0:
        finalists = [r[-1] for r in sorted(rows)[:max(1, dg.validation_final_top)]]
        finalists += [k for k in eligible if candidates[k].round in dg.validation_final_rounds
                      and candidates[k].average is None
                      and k not in finalists]
        best = min(stage(finalists, dg.validation_final_episodes, "validation_final", "final validation"))
    c = candidates[best[-1]]
    i, folder, kwargs, as_flown, shipped_avg = c.round, c.folder, c.export_keywords, c.as_flown, c.average
    log("  shipping " + (f"the polish of {_the(c.parent)}" if c.polish is not None else _the(_candidate_name(c)))
        + f" ({folder})" + (f", with round {i + 1}'s change" if as_flown else ""))
    for p in parts:
        p["shipped"] = p["round"] == i
        if p["shipped"] and as_flown:
            p["shipped_as_flown"] = True
        if p["shipped"] and shipped_avg is not None:
            p["shipped_average"] = {"rounds": list(shipped_avg.rounds), "weights": list(shipped_avg.weights)}
        if p["shipped"] and c.polish is not None:
            p["shipped_polish"] = c.polish.as_dict()
    if i == 0 and as_flown:
        first["shipped_as_flown"] = True
    if i == 0 and c.polish is not None:
        first["shipped_polish"] = c.polish.as_dict()
    return folder, i, first, kwargs


def _the(name: str) -> str:
    """A candidate's name in a sentence: ``round 18``, ``the average of rounds ...``, ``the first training``."""
    return name if name.startswith("round") else f"the {name}"


def _candidate_name(c: _Candidate) -> str:
    """``round 18``, ``round 14 as round 15 flew it``, ``average of rounds 15 (0.3), 18 (0.7)``"""
    if c.average is not None:
        return c.average.label()
    return ("first training" if c.round == 0 else f"round {c.round}") + (
        f" as round {c.round + 1} flew it" if c.as_flown else "")


def _polished(learner: _Learner, run_dir: Path, parent: _Candidate, polish: Polish, folders: list[Path],
              envelope: dict | None, log) -> _Candidate:
    """The polish of ``parent``: its checkpoint fine-tuned by ``polish`` on ``folders`` (in
    ``run_dir/polish-<parent's folder>``, resumed like a round), and its student exported as the parent
    ships (its change, the envelope)."""
    folder = run_dir / (f"polish-{parent.folder.name}{'-as-flown' if parent.as_flown else ''}-{polish.folder_tag()}")
    # the parent's training configuration: its round's, or, flown with the next round's change, that round's
    cfg = learner.polish_config(learner.round_config(parent.round + 1 if parent.as_flown else parent.round), polish)
    learner.train(folders, folder, cfg, log=lambda msg: log(f"  {msg}"),
                  init_checkpoint=parent.folder / "checkpoint.pt")
    name = "student_env.onnx" if envelope is not None else "student_out.onnx"
    path = folder / name
    if not path.exists():
        tmp = folder / f".{name}.tmp"
        learner.export(folder, tmp, controller_id=f"polish-{parent.folder.name}-student".replace(".", "_"),
                       **({"envelope": envelope} if envelope is not None else {}), **parent.export_keywords)
        tmp.replace(path)
    return _Candidate(parent.round, folder, path, parent.export_keywords, parent.as_flown, parent.average,
                      polish, _candidate_name(parent))


def _polish_entry(parts: list[dict], first: dict, c: _Candidate) -> dict:
    """The manifest record of a polish, in its parent's round entry (``polishes``; the first training's: in
    ``first``), one per Polish."""
    record = first if c.round == 0 else parts[c.round - 1]
    entries = record.setdefault("polishes", [])
    key = {"of": c.parent, **c.polish.as_dict()}
    for e in entries:
        if {k: v for k, v in e.items() if k not in ("validation", "validation_final")} == key:
            return e
    entries.append(key)
    return entries[-1]


def _with_envelope(learner: _Learner, c: _Candidate, envelope: dict) -> _Candidate:
    """The candidate flown as it would ship: its checkpoint exported with the envelope and the change it
    ships with (written once, ``student_env.onnx`` or ``student_env_as_flown.onnx`` in its folder)."""
    path = c.folder / ("student_env_as_flown.onnx" if c.as_flown else "student_env.onnx")
    if not path.exists():
        tmp = path.with_name(f".{path.name}.tmp")
        learner.export(c.folder, tmp, controller_id=f"validation-{c.folder.name}-student".replace(".", "_"),
                       envelope=envelope, **c.export_keywords)
        tmp.replace(path)
    return replace(c, student=path)


def _rank(v: dict, k: int, extra: tuple[str, ...]) -> tuple:
    """A candidate's place in the gate, lowest first, ending with its index ``k``: the fewest losses, then
    the best mean return. With extra scenarios the fault matrix's losses come first (the matrix is the
    requirement set: a candidate that loses a matrix case ranks below every one that keeps them all),
    then the mean return over all its validated cases, the matrix's and the extra scenarios' (each
    scenario has as many cases, but those of DaggerStage.validation_scenario_episodes, whose losses and
    returns weigh by their cases): a loss beyond the matrix is priced by its return (the reward's crash
    penalty and the flight up to it), so a candidate that keeps a few more stuck-aileron flights does
    not outrank one that flies every other scenario better."""
    if not extra:
        return (v["crash_rate"], -v["return_mean"], k)
    matrix = [c for s, c in v["by_scenario"].items() if s not in extra]
    return (sum(c["crashes"] for c in matrix) / sum(c["episodes"] for c in matrix), -v["return_mean"], k)


def _lost(v: dict) -> str:
    lost = ", ".join(f"{s} {c['crashes']}" for s, c in (v.get("by_scenario") or {}).items() if c["crashes"])
    return f" (lost: {lost})" if lost else ""


def _average_checkpoint(run_dir: Path, avg: WeightAverage) -> Path:
    """The folder of a weight average's checkpoint, written once in ``run_dir`` (the gate's candidate and a
    restart of the rounds share it)."""
    from training.average import average_checkpoints

    folder = run_dir / avg.folder_name()
    ckpt = folder / "checkpoint.pt"
    if not ckpt.exists():
        average_checkpoints([run_dir / f"round-{r}" / "checkpoint.pt" for r in avg.rounds], list(avg.weights), ckpt)
    return folder


def _average_candidate(learner: _Learner, run_dir: Path, avg: WeightAverage) -> _Candidate:
    """The gate's candidate of a weight average: its checkpoint (written once, in ``run_dir``) and its
    student, exported as the last of its rounds is on its own (its next round's change not added), keyed
    to that round."""
    folder = _average_checkpoint(run_dir, avg)
    student = folder / "student_out.onnx"
    if not student.exists():  # the checkpoint carries its rounds' integral action, as a round's own does
        tmp = folder / ".student_out.onnx.tmp"
        learner.export(folder, tmp, controller_id=f"dagger-{avg.folder_name()}-student".replace(".", "_"))
        tmp.replace(student)
    return _Candidate(avg.rounds[-1], folder, student, average=avg)


def _average_entry(part: dict, avg: WeightAverage) -> dict:
    """The manifest entry of a weight average in its last round's ``parts`` entry (``averages``)."""
    entries = part.setdefault("averages", [])
    for e in entries:
        if e["rounds"] == list(avg.rounds) and e["weights"] == list(avg.weights):
            return e
    entries.append({"rounds": list(avg.rounds), "weights": list(avg.weights)})
    return entries[-1]


def _validation(cache: dict, cache_path: Path, onnx_file: Path, episodes: int, steps: int,
                extra: tuple[str, ...] = (), more: dict[str, int] | None = None) -> dict:
    """A student's validation over ``episodes`` cases per scenario, the fault matrix's and ``extra``'s,
    each part flown once and kept in the cache file (the matrix's under the key it always had); a
    scenario of ``more`` (DaggerStage.validation_scenario_episodes) that asks for more cases flies them
    as a part of its own, unless a larger stage of the matrix already flew them."""
    from plant.faults import SCENARIO_NAMES
    from training.validate import validate_student

    sha = sha256_file(onnx_file)

    def part(key: str, scenarios: tuple[str, ...], n: int) -> dict:
        if key not in cache:
            cache[key] = validate_student(onnx_file, n, scenarios=scenarios, steps=steps).as_dict()
            atomic_write_bytes(cache_path, json.dumps(cache, indent=1, sort_keys=True).encode())
        return cache[key]

    parts = [part(f"{sha}:{episodes}x{steps}", SCENARIO_NAMES, episodes)]
    parts += [part(f"{sha}:{episodes}x{steps}:{s}", (s,), episodes) for s in extra]
    larger = {s: n for s, n in (more or {}).items() if n > episodes}
    if len(parts) == 1 and not larger:
        return parts[0]
    if not larger:
        n = sum(v["episodes"] for v in parts)
        return {"crash_rate": sum(v["crash_rate"] * v["episodes"] for v in parts) / n,
                "return_mean": sum(v["return_mean"] * v["episodes"] for v in parts) / n, "episodes": n,
                "by_scenario": {s: r for v in parts for s, r in v.get("by_scenario", {}).items()}}
    by_scenario = {s: r for v in parts for s, r in v["by_scenario"].items()}
    for s, n in larger.items():
        whole = cache.get(f"{sha}:{n}x{steps}") if s in SCENARIO_NAMES else None
        by_scenario[s] = (whole["by_scenario"][s] if whole is not None
                          else part(f"{sha}:{n}x{steps}:{s}", (s,), n)["by_scenario"][s])
    n = sum(r["episodes"] for r in by_scenario.values())
    return {"crash_rate": sum(r["crashes"] for r in by_scenario.values()) / n,
            "return_mean": sum(r["return_mean"] * r["episodes"] for r in by_scenario.values()) / n,
            "episodes": n, "by_scenario": by_scenario}


def _write_manifest(pl: Pipeline, files: list[Path], fmu_path: Path, base: Path, wf_path: Path, wf_sha: str,
                    provenance: dict) -> None:
    """One manifest entry per artifact (sha256, path, the workflow and the command that made it, the code
    commit, the machine (training.provenance.machine), then ``provenance``), added to the pipeline's
    manifest."""
    from training.provenance import code_state, machine

    mpath = _resolve(base, pl.manifest)
    entries = json.loads(mpath.read_text()) if mpath.is_file() else {"artifacts": {}}
    code = code_state()
    for f in files:
        entries["artifacts"][f.name] = {
            "sha256": sha256_file(f), "path": _relative(f, base), "workflow": str(wf_path.name),
            "workflow_sha256": wf_sha,
            "command": f"workflows run {wf_path.name}", "code_commit": code["commit"], "code_dirty": code["dirty"],
            "machine": machine(), **provenance,
        }
        if f == fmu_path:
            entries["artifacts"][f.name]["platforms"] = list(pl.export.platforms)
    mpath.parent.mkdir(parents=True, exist_ok=True)
    mpath.write_text(json.dumps(entries, indent=1, sort_keys=True) + "\n")


def _check_platforms(e: ExportStage, wf_path: Path) -> None:
    """Before hours of training: the FMU's platforms must be buildable here."""
    from fmu_controller.build import BuildOptions, check_toolchains
    from fmu_controller.errors import FmuBuildError

    try:
        check_toolchains(BuildOptions(platforms=tuple(e.platforms)))
    except FmuBuildError as err:
        raise UsageError(f"{wf_path}: export.platforms: {err}") from None


def _build_fmu(e: ExportStage, onnx_path: Path, fmu_path: Path) -> None:
    from fmu_controller import build_fmu
    from fmu_controller.build import BuildOptions

    build_fmu(onnx_path, fmu_path, options=BuildOptions(platforms=tuple(e.platforms)))


def run_rl_pipeline(pl: Pipeline, wf_path: Path, wf_sha: str, base: Path, log=print) -> dict:
    """train (or resume) the RL agent -> export its deterministic policy (checked against torch over a flight)
    -> FMU -> manifest."""
    try:
        import sb3_contrib  # noqa: F401
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError:
        raise UsageError(f"{wf_path}: rl: RL pipelines need torch, stable-baselines3 and sb3-contrib: "
                         "pip install torch==2.13.0, then pip install -e '.[training,rl]'") from None
    from training import train_rl

    e = pl.export
    _check_platforms(e, wf_path)
    cfg = _config(TrainRLConfig, pl.rl)
    run_dir, onnx_path, fmu_path = _resolve(base, pl.rl.out), _resolve(base, e.onnx), _resolve(base, e.fmu)
    log(f"[1/3] train {cfg.agent} ({cfg.resolved_algorithm}, {cfg.timesteps} steps) -> {run_dir}")
    res = train_rl.train(run_dir, cfg, log=lambda m: log(f"  {m}"))
    log(f"[2/3] export -> {onnx_path}")
    prov = train_rl.export(run_dir, onnx_path, controller_id=e.controller_id)
    log(f"[3/3] FMU ({', '.join(e.platforms)}) -> {fmu_path}")
    _build_fmu(e, onnx_path, fmu_path)
    _write_manifest(pl, [onnx_path, fmu_path], fmu_path, base, wf_path, wf_sha, {
        "controller_id": e.controller_id, "agent": cfg.agent, "algorithm": cfg.resolved_algorithm,
        "training_timesteps": res["timesteps"], "training_episodes": res["episodes"],
        "training_config": prov["config"], "learning_curve_tenths": res["learning_curve_tenths"],
        "export_check": prov["verified"], "training_code_commit": prov["code_commit"],
    })
    return {"workflow": pl.workflow, "training": res, "export_check": prov["verified"],
            "artifacts": {f.name: sha256_file(f) for f in (onnx_path, fmu_path)}}


def run_pipeline(pl: Pipeline, wf_path: Path, wf_sha: str, root: Path | None = None, log=print) -> dict:
    base = root or Path.cwd()
    if pl.rl is not None:
        return run_rl_pipeline(pl, wf_path, wf_sha, base, log)
    with _sigterm_as_interrupt():
        return _run_student_pipeline(pl, wf_path, wf_sha, base, log)


def _run_student_pipeline(pl: Pipeline, wf_path: Path, wf_sha: str, base: Path, log) -> dict:
    """run_pipeline's DT and baseline pipelines: dataset, first training, DAgger rounds, export, FMU."""
    try:
        import torch  # noqa: F401
    except ImportError:
        raise UsageError("training pipelines need torch: pip install torch==2.13.0, "
                         "then pip install -e '.[training]'") from None
    from training.collect import CollectConfig, collect
    from training.teacher import TEACHER_PRESETS
    from training.train_dt import export, train

    d, t, e = pl.dataset, pl.train, pl.export
    _check_platforms(e, wf_path)
    if d.teacher not in TEACHER_PRESETS:
        raise UsageError(f"{wf_path}: dataset.teacher: {d.teacher!r} is not one of {', '.join(TEACHER_PRESETS)}")
    if t.model != "dt" and t.aux_weight != 0.0:
        raise UsageError(f"{wf_path}: train.aux_weight: {t.aux_weight!r} is for the DT only (train.model: {t.model})")
    if t.include and t.model == "dt":
        raise UsageError(f"{wf_path}: train.include: extra datasets are for the students (lstm, tcn, mlp); "
                         "the DT's own rounds come from dagger:")
    for f in t.include:
        if not (_resolve(base, f) / "manifest.json").is_file():
            raise UsageError(f"{wf_path}: train.include: {f}: no dataset there (no manifest.json)")
    check_dagger_stage(pl, wf_path)
    ds_dir, run_dir = _resolve(base, d.out), _resolve(base, t.out)
    clock = StageClock(run_dir / "timings.json")
    log(f"[1/4] dataset -> {ds_dir}")
    with clock("dataset"):
        manifest = collect(CollectConfig(episodes=d.episodes, episode_steps=d.steps, seed=d.seed,
                                         episodes_per_shard=d.episodes_per_shard, teacher=d.teacher,
                                         **d.airframe_keys()), ds_dir,
                           command=f"workflows run {wf_path}")
    log(f"[2/4] train {t.model} -> {run_dir}")
    onnx_path, fmu_path = _resolve(base, e.onnx), _resolve(base, e.fmu)
    lyap_path = _resolve(base, e.lyapunov_onnx) if e.lyapunov_onnx else None
    attn_path = _resolve(base, e.attention_onnx) if e.attention_onnx else None
    if t.model == "dt":
        learner, cfg = _learner(pl)
        with clock("first training"):
            res = train(ds_dir, run_dir, cfg, log=lambda m: log(f"  {m}"))
        folders = [ds_dir]

        def ship(folder: Path, **flight) -> None:  # flight: the next round's change, where it ships as flown
            export(folder, onnx_path, lyap_path, controller_id=e.controller_id, attention_onnx=attn_path,
                   envelope=e.envelope, **flight)
    elif t.model in ("lstm", "tcn", "mlp"):
        from training import train_student

        learner, scfg = _learner(pl)
        folders = [ds_dir] + [_resolve(base, f) for f in t.include]
        with clock("first training"):
            res = train_student.train(folders if t.include else ds_dir, run_dir, scfg, log=lambda m: log(f"  {m}"))
        lyap_path = None

        def ship(folder: Path, **flight) -> None:  # flight: the next round's change, where it ships as flown
            train_student.export(folder, onnx_path, controller_id=e.controller_id, envelope=e.envelope, **flight)
    else:
        raise UsageError(f"{wf_path}: train.model: {t.model!r} is not one of dt, lstm, tcn, mlp")
    dagger_parts: list[dict] = []
    first_validation, ship_kwargs = None, {}
    total_steps = t.steps
    if pl.dagger is not None:
        run_dir, res, dagger_parts, shipped, first_validation, ship_kwargs = _dagger_rounds(
            pl.dagger, learner, d, folders, run_dir, base, wf_path, log, clock,
            e.envelope if pl.dagger.validation_envelope else None)
        total_steps = t.steps + shipped * pl.dagger.steps
        polished = [r["shipped_polish"] for r in (first_validation or {}, *dagger_parts) if r.get("shipped_polish")]
        total_steps += sum(po["steps"] for po in polished)  # a shipped polish, on top of its rounds
    log(f"[3/4] export -> {onnx_path}")
    with clock("export"):
        ship(run_dir, **ship_kwargs)
    log(f"[4/4] FMU ({', '.join(e.platforms)}) -> {fmu_path}")
    with clock("FMU build"):
        _build_fmu(e, onnx_path, fmu_path)
    timing = clock.summary()
    log(f"  stage times: {timing['total_seconds'] / 60:.1f} min over {timing['stages_timed']} stages"
        + (f", {timing['stages_interrupted']} interrupted" if timing["stages_interrupted"] else "")
        + (f" ({timing['stages_killed_untimed']} killed outright, not counted)"
           if timing["stages_killed_untimed"] else "")
        + f" ({_relative(clock.path, base)})")

    files = [onnx_path, fmu_path] + [f for f in (lyap_path, attn_path) if f]
    _write_manifest(pl, files, fmu_path, base, wf_path, wf_sha, {
        "dataset_code_commit": manifest.get("code_commit"),
        "dataset_sha256": manifest["dataset_sha256"], "dataset_steps": manifest["n_steps"],
        **({"dataset_content_sha256": manifest["dataset_content_sha256"]} if "dataset_content_sha256" in manifest
           else {}),
        "training_steps": total_steps, "controller_id": e.controller_id,
        "dagger_rounds": dagger_parts, "first_training_validation": first_validation, "teacher": d.teacher,
        "airframes": {k.removeprefix("airframe_"): v for k, v in d.airframe_keys().items()},
        "training_dataset_sha256": res["dataset_sha256"],
        "included_datasets": [_relative(_resolve(base, f), base) for f in t.include],
        "stage_timings": {**timing, "file": _relative(clock.path, base)},
        **({"envelope": e.envelope} if e.envelope is not None else {}),
        **({"aux_weight": t.aux_weight} if t.aux_weight else {}),
        **({"validation_gate": {"extra_scenarios": list(pl.dagger.validation_extra_scenarios),
                                "envelope": pl.dagger.validation_envelope,
                                **({"scenario_episodes": dict(pl.dagger.validation_scenario_episodes)}
                                   if pl.dagger.validation_scenario_episodes else {})}}
           if pl.dagger is not None and (pl.dagger.validation_extra_scenarios or pl.dagger.validation_envelope
                                         or pl.dagger.validation_scenario_episodes)
           else {}),
    })
    summary = {"workflow": pl.workflow, "dataset_sha256": manifest["dataset_sha256"],
               "dataset_steps": manifest["n_steps"], "dagger_rounds": dagger_parts,
               "training": res, "stage_timings": timing, "artifacts": {f.name: sha256_file(f) for f in files}}
    return summary


def parse_average(pl: Pipeline, wf_path: Path, text: str) -> WeightAverage:
    """``export-round --average 15:0.3,18:0.7``: one of the pipeline's ``dagger.validation_averages`` (rounds and
    weights as declared there, which the pipeline's checks have passed); UsageError names the value and the
    declared ones."""
    declared = pl.dagger.validation_averages if pl.dagger is not None else []
    names = ", ".join(",".join(f"{r}:{w:g}" for r, w in zip(a.rounds, a.weights, strict=True)) for a in declared)
    try:
        pairs = [item.split(":") for item in text.split(",")]
        rounds, weights = [int(r) for r, _ in pairs], [float(w) for _, w in pairs]
    except ValueError:
        raise UsageError(f"{wf_path}: --average {text!r}: expected ROUND:WEIGHT,ROUND:WEIGHT,... "
                         f"(declared: {names or 'none'})") from None
    for a in declared:
        if list(a.rounds) == rounds and all(abs(x - y) < 1e-9 for x, y in zip(a.weights, weights, strict=True)):
            return a
    raise UsageError(f"{wf_path}: --average {text!r} is not one of its dagger.validation_averages "
                     f"({names or 'it declares none'})")


def export_round(pl: Pipeline, wf_path: Path, wf_sha: str, round_: int | None, out_dir: Path, *,
                 as_flown: bool = False, platforms: tuple[str, ...] | None = None, base: Path | None = None,
                 average: WeightAverage | None = None) -> dict:
    """Export one candidate of a pipeline's run, whatever its gate picked: the first training's checkpoint
    (``round_`` 0) or DAgger round ``round_``'s, with the pipeline's ``export.envelope``, and with
    ``as_flown`` the change the next round flew it with (the integral action), as the gate's candidates
    are; then its FMU for ``platforms`` (default the pipeline's) and a manifest in ``out_dir`` (sha256,
    the checkpoint's folder, the round, the command). For comparing candidates in closed loop; the
    pipeline's own artifacts and manifest are left as they are. ``average`` (parse_average): that weight
    average of the gate instead of a round. UsageError names a round the run does not have."""
    base = Path.cwd() if base is None else base
    t, e, dg = pl.train, pl.export, pl.dagger
    if average is not None:
        return _export_average(pl, wf_path, wf_sha, average, out_dir, platforms, base)
    rounds = dg.rounds if dg is not None else 0
    if not 0 <= round_ <= rounds:
        raise UsageError(f"{wf_path}: --round {round_}: the pipeline has rounds 0 (the first training) to {rounds}")
    run_dir = _resolve(base, t.out)
    folder = run_dir / f"round-{round_}" if round_ else run_dir
    if not (folder / "checkpoint.pt").is_file():
        raise UsageError(f"{wf_path}: --round {round_}: no checkpoint at {_relative(folder, base)} "
                         f"(run `workflows run {wf_path.name}` first)")
    learner, _ = _learner(pl)
    flight = {}
    if as_flown:
        if round_ >= rounds:
            raise UsageError(f"{wf_path}: --as-flown: round {round_} is the last; no round flew it")
        flight = _next_round_change(learner, round_)
        if not flight:
            raise UsageError(f"{wf_path}: --as-flown: round {round_ + 1} flies round {round_} without a change")
    cid = f"{e.controller_id}_round{round_}" + ("_as_flown" if as_flown else "")
    out_dir.mkdir(parents=True, exist_ok=True)
    onnx_path, fmu_path = out_dir / f"{cid}.onnx", out_dir / f"{cid}.fmu"
    if t.model == "dt":
        from training.train_dt import export

        export(folder, onnx_path, controller_id=cid, envelope=e.envelope, **flight)
    else:
        from training import train_student

        train_student.export(folder, onnx_path, controller_id=cid, envelope=e.envelope, **flight)
    command = f"workflows export-round {wf_path.name} --round {round_}" + (" --as-flown" if as_flown else "")
    entry = {"round": round_, "as_flown": as_flown, **({"flight": flight} if flight else {})}
    return _finish_export(pl, wf_path, wf_sha, folder, onnx_path, fmu_path, out_dir, platforms, base, command,
                          entry, cid)


def _export_average(pl: Pipeline, wf_path: Path, wf_sha: str, avg: WeightAverage, out_dir: Path,
                    platforms: tuple[str, ...] | None, base: Path) -> dict:
    """export_round's ``--average``: the gate's candidate of a declared weight average (its checkpoint in the
    training folder, averaged there first if the gate has not yet), exported as the gate exports it."""
    from training.average import average_checkpoints

    run_dir = _resolve(base, pl.train.out)
    sources = [run_dir / f"round-{r}" / "checkpoint.pt" for r in avg.rounds]
    for r, f in zip(avg.rounds, sources, strict=True):
        if not f.is_file():
            raise UsageError(f"{wf_path}: --average: round {r} has no checkpoint at {_relative(f, base)} "
                             f"(run `workflows run {wf_path.name}` first)")
    folder = run_dir / avg.folder_name()
    if not (folder / "checkpoint.pt").is_file():
        average_checkpoints(sources, list(avg.weights), folder / "checkpoint.pt")
    spec = ",".join(f"{r}:{w:g}" for r, w in zip(avg.rounds, avg.weights, strict=True))
    cid = f"{pl.export.controller_id}_{avg.folder_name()}".replace("-", "_").replace(".", "_")
    out_dir.mkdir(parents=True, exist_ok=True)
    onnx_path, fmu_path = out_dir / f"{cid}.onnx", out_dir / f"{cid}.fmu"
    learner, _ = _learner(pl)
    learner.export(folder, onnx_path, controller_id=cid, envelope=pl.export.envelope)
    entry = {"average": {"rounds": list(avg.rounds), "weights": list(avg.weights)}}
    return _finish_export(pl, wf_path, wf_sha, folder, onnx_path, fmu_path, out_dir, platforms, base,
                          f"workflows export-round {wf_path.name} --average {spec}", entry, cid)


def _finish_export(pl: Pipeline, wf_path: Path, wf_sha: str, folder: Path, onnx_path: Path, fmu_path: Path,
                   out_dir: Path, platforms: tuple[str, ...] | None, base: Path, command: str, entry: dict,
                   cid: str) -> dict:
    """export_round's FMU and manifest (sha256, the checkpoint it came from, the command, the code commit,
    the machine)."""
    from training.provenance import code_state, machine

    e = pl.export
    _build_fmu(replace(e, platforms=tuple(platforms or e.platforms)), onnx_path, fmu_path)
    code = code_state()
    entry = {"workflow": wf_path.name, "workflow_sha256": wf_sha, "command": command, **entry,
             "checkpoint": _relative(folder / "checkpoint.pt", base),
             "checkpoint_sha256": sha256_file(folder / "checkpoint.pt"), "code_commit": code["commit"],
             "code_dirty": code["dirty"], "machine": machine(),
             **({"envelope": e.envelope} if e.envelope is not None else {})}
    mpath = out_dir / "MANIFEST.json"
    entries = json.loads(mpath.read_text()) if mpath.is_file() else {"artifacts": {}}
    for f in (onnx_path, fmu_path):
        entries["artifacts"][f.name] = {"sha256": sha256_file(f), "path": _relative(f, base), **entry,
                                        **({"platforms": list(platforms or e.platforms)} if f == fmu_path else {})}
    atomic_write_bytes(mpath, (json.dumps(entries, indent=1, sort_keys=True) + "\n").encode())
    return {"onnx": str(onnx_path), "fmu": str(fmu_path), "manifest": str(mpath), "controller_id": cid,
            **{k: entry[k] for k in ("round", "as_flown", "average") if k in entry}}
