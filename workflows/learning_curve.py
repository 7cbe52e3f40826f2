"""Learning curve of a training pipeline's run: closed-loop return and losses against the training compute
spent to reach each student (``workflows learning-curve PIPELINE.yaml``).

A DAgger round's folder keeps the student that flew it (``<train.out>/round-<i>/student.onnx``: the first
training's for round 1, round i-1's for round i), so the run's folders hold the whole sequence of students
up to the last round's; the last round's own network and the gate's candidates (averages, polishes) are
in the run's ``validation.json``, flown by the gate. Each student here flies the same seeded test cases
(the fault matrix's scenarios by default, ``episodes`` each from ``seed``) as its step model flew in the
rounds (no envelope), on all cores. The compute is the run's stage timings (``timings.json``,
workflows.pipeline.StageClock): the minutes of every stage recorded up to the end of the training that
made the student (data collection, training, the earlier rounds), so the curve reads return against the
compute a from-scratch run spends to reach that point. Stages of a run killed outright are untimed and
counted as 0 (the row says how many).

    workflows learning-curve PIPELINE.yaml [--episodes N] [--seed S] [--steps N] [--scenario NAME ...]
                             [--workers W] [--json]
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from workflows.errors import UsageError


@dataclass(frozen=True)
class CurvePoint:
    student: str
    """"first training" or "round <i>": the training that made it"""
    path: str
    """its step model, as the round it flew read it"""
    stage: str
    """the timings' stage whose end made it"""
    minutes: float | None
    """stage minutes recorded up to that stage's end; None where the run has no timings"""
    untimed_stages: int
    """stages up to there with no recorded time (a run killed outright)"""


def curve_points(train_out: Path, rounds: int) -> list[CurvePoint]:
    """The students a run's folders hold, in order (the first training's, then round i's for every round
    whose successor has flown), with the compute recorded up to each; a round not yet flown ends the list."""
    timings = train_out / "timings.json"
    entries: list[dict] = []
    if timings.is_file():
        try:
            entries = json.loads(timings.read_text())["stages"]
        except (ValueError, KeyError, TypeError) as err:
            raise UsageError(f"{timings}: not a stage-timings file ({err})") from None
    points = []
    for i in range(1, rounds + 1):
        student = train_out / f"round-{i}" / "student.onnx"
        if not student.is_file():
            break
        stage = "first training" if i == 1 else f"dagger round {i - 1}: fine-tune"
        minutes, untimed = None, 0
        # the first time that training ended (an interrupted try does not end it): a resumed run records a
        # done stage again, in seconds, after the stages that followed it, which it did not wait for
        ends = [k for k, e in enumerate(entries)
                if e.get("stage") == stage and e.get("seconds") is not None and not e.get("interrupted")]
        if ends:
            done = entries[:ends[0] + 1]
            minutes = sum(e["seconds"] or 0.0 for e in done) / 60.0
            untimed = sum(e.get("seconds") is None for e in done)
        points.append(CurvePoint("first training" if i == 1 else f"round {i - 1}", str(student), stage, minutes,
                                 untimed))
    return points


def learning_curve(pl, base: Path, episodes: int, seed: int = 0, steps: int = 1000,
                   scenarios: tuple[str, ...] | None = None, workers: int | None = None) -> dict:
    """Fly every student of the pipeline ``pl``'s run (curve_points) over ``scenarios`` x ``episodes``
    seeded test cases; rows in training order, each with its compute, return, losses and per scenario."""
    from plant.faults import SCENARIO_NAMES
    from training.validate import validate_student

    if pl.train is None or pl.dagger is None:
        raise UsageError("learning-curve: the pipeline has no DAgger rounds (train: and dagger: stages)")
    train_out = Path(pl.train.out)
    train_out = train_out if train_out.is_absolute() else base / train_out
    if not train_out.is_dir():
        raise UsageError(f"learning-curve: {pl.train.out}: no run there yet (run the pipeline first)")
    points = curve_points(train_out, pl.dagger.rounds)
    if not points:
        raise UsageError(f"learning-curve: {pl.train.out}: no round has flown yet (no round-1/student.onnx)")
    scenarios = tuple(scenarios or SCENARIO_NAMES)
    rows = []
    for p in points:
        v = validate_student(p.path, episodes, scenarios, steps=steps, workers=workers, seed=seed)
        rows.append({"student": p.student, "step_model": str(Path(p.path).relative_to(base))
                     if Path(p.path).is_relative_to(base) else p.path,
                     "stage_minutes": None if p.minutes is None else round(p.minutes, 2),
                     "untimed_stages": p.untimed_stages, "episodes": v.episodes, "crash_rate": v.crash_rate,
                     "return_mean": v.return_mean, "by_scenario": v.by_scenario})
    return {"pipeline": pl.workflow, "train_out": pl.train.out, "seed": seed, "episodes_per_scenario": episodes,
            "steps": steps, "scenarios": list(scenarios), "students": rows}


__all__ = ["CurvePoint", "curve_points", "learning_curve"]
