"""Closed-loop validation of a student's ONNX step model, for choosing among training rounds.

Open-loop loss says little about closed-loop flight (a student can imitate each label well and
still drift off the teacher's states), so DAgger rounds are compared by flying them: the
evaluation's own test cases (plant.episode: trimmed start, fault at 10 s, set-point change at
20 s, gusts and noise) over every scenario, but on validation seeds far from the campaigns' seeds
(fault_matrix.yaml flies seeds 0..N-1). The student runs in-process through onnxruntime, exactly
the step model that goes into the FMU.

    score = (crash rate, -mean return): lower is better, crashes first
"""

from __future__ import annotations

import multiprocessing as mp
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from plant.faults import SCENARIO_NAMES

VALIDATION_SEED = 100000
"""first validation seed; campaigns use seeds from 0 (the paper's scale: 0..99)"""


class OnnxStudent:
    """A student's ONNX step model in the workflows controller shape (reset, step, close)."""

    def __init__(self, path: str | Path, sha256: str, name: str = "student"):
        self.path, self.sha256, self.name = str(path), sha256, name

    def reset(self, trim) -> None:
        from training.collect import StudentStepModel

        self._student = StudentStepModel(self.path, self.sha256)

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray:
        return self._student.act(np.asarray(inputs, dtype=np.float64))

    def close(self) -> None:
        pass


@dataclass(frozen=True)
class Validation:
    crash_rate: float
    return_mean: float
    episodes: int
    by_scenario: dict[str, dict[str, float]] | None = None
    """per scenario: ``crashes`` (count), ``episodes`` and ``return_mean``; where a rare departure
    strikes (a score of 1 % crashes says nothing of which fault)"""

    @property
    def score(self) -> tuple[float, float]:
        return (self.crash_rate, -self.return_mean)

    def as_dict(self) -> dict:
        d = {"crash_rate": self.crash_rate, "return_mean": self.return_mean, "episodes": self.episodes}
        return d if self.by_scenario is None else dict(d, by_scenario=self.by_scenario)


def _fly(args: tuple[str, str, str, int, int]) -> tuple[bool, float]:
    from plant.episode import run_episode, spec_from_seed

    path, sha, scenario, seed, steps = args
    r = run_episode(spec_from_seed(scenario, seed, steps=steps), OnnxStudent(path, sha))
    return r.crashed, r.ret


def map_on_cores(fn, tasks: list, workers: int | None = None) -> list:
    """``[fn(t) for t in tasks]`` in spawned worker processes, one per core (or ``workers``); in this
    process when one worker would do. Order kept."""
    n = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    if n == 1:
        return [fn(t) for t in tasks]
    with mp.get_context("spawn").Pool(n) as pool:
        return pool.map(fn, tasks)


def validate_student(path: str | Path, episodes_per_scenario: int = 2, scenarios: tuple[str, ...] = SCENARIO_NAMES,
                     steps: int = 1000, workers: int | None = None, seed: int = VALIDATION_SEED) -> Validation:
    """Fly the student over ``scenarios`` x ``episodes_per_scenario`` validation cases of ``steps``
    steps each (seeds from ``seed``, by default the gate's), on all cores."""
    from training.provenance import sha256_file

    sha = sha256_file(Path(path))
    tasks = [(str(path), sha, s, seed + i, steps) for s in scenarios for i in range(episodes_per_scenario)]
    out = map_on_cores(_fly, tasks, workers)
    crashed = np.array([c for c, _ in out], dtype=float)
    returns = np.array([r for _, r in out])
    names = np.array([t[2] for t in tasks])
    by_scenario = {s: {"crashes": int(crashed[names == s].sum()), "episodes": int((names == s).sum()),
                       "return_mean": float(returns[names == s].mean())} for s in scenarios}
    return Validation(float(crashed.mean()), float(returns.mean()), len(out), by_scenario)


__all__ = ["VALIDATION_SEED", "OnnxStudent", "Validation", "map_on_cores", "validate_student"]
