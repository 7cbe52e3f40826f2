"""Label gap: how far a controller's commands lie from the privileged teacher's labels along the
controller's *own* flights.

Open-loop imitation error on the teacher's data says little: what matters is the student's error
on the states the student itself reaches. Each step of a test case (plant.episode) the probe
asks the anchored teacher (training.teacher, no memory of its own flight, so its label depends on
the state, set-points and physical parameters alone: the DAgger labeller) what it would command,
and records |command - label| per channel; the controller's command is what flies.

    workflows label-gap --controller PATH.fmu [--scenario NAME ...] [--episodes N] [--json]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plant.episode import Controller, run_episode, spec_from_seed
from plant.parameters import PARAMETER_NAMES
from plant.sim import ACTION_HIGH, ACTION_LOW
from plant.trim import TrimResult
from workflows.controllers import make_controller

CHANNELS = ("aileron", "elevator", "rudder", "throttle")
"""the four commands, in the action's order (plant.signals.ACTION)"""


class LabelProbe:
    """Wraps a controller: flies its commands and records their distance to the teacher's labels."""

    def __init__(self, inner: Controller, teacher: str = "anchored"):
        from training.teacher import LqrTeacher, teacher_preset

        self.inner, self.name = inner, inner.name
        self._teacher = LqrTeacher(teacher_preset(teacher))
        self.gaps: list[np.ndarray] = []

    def reset(self, trim: TrimResult) -> None:
        self.inner.reset(trim)
        self._trim, self._started = trim, False
        self.gaps = []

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
        return action

    def close(self) -> None:
        self.inner.close()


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

    def as_dict(self) -> dict:
        return {"scenario": self.scenario, "controller": self.controller, "episodes": self.episodes,
                "steps": self.steps, "crashes": self.crashes,
                "mean_abs": dict(zip(CHANNELS, self.mean_abs, strict=True))}


def _fly(args: tuple[str, str, int, int, str]) -> tuple[np.ndarray, bool, str]:
    spec_str, scenario, seed, steps, teacher = args
    probe = LabelProbe(make_controller(spec_str), teacher)
    try:
        res = run_episode(spec_from_seed(scenario, seed, steps=steps), probe)
    finally:
        probe.close()
    gaps = np.array(probe.gaps) if probe.gaps else np.zeros((0, 4))
    return gaps, res.crashed, res.controller


def label_gap(controller: str, scenarios: list[str], episodes: int, steps: int = 1000, seed: int = 0,
              teacher: str = "anchored", workers: int | None = None) -> list[LabelGap]:
    """One LabelGap per scenario over the test cases ``seed .. seed + episodes - 1``, on all cores."""
    tasks = [(controller, s, seed + i, steps, teacher) for s in scenarios for i in range(episodes)]
    from training.validate import map_on_cores

    out = map_on_cores(_fly, tasks, workers)
    rows = []
    for j, s in enumerate(scenarios):
        part = out[j * episodes:(j + 1) * episodes]
        g = np.concatenate([p[0] for p in part])
        rows.append(LabelGap(s, part[0][2], episodes, len(g), sum(p[1] for p in part),
                             tuple(float(x) for x in (g.mean(axis=0) if len(g) else np.full(4, np.nan)))))
    return rows


__all__ = ["LabelGap", "LabelProbe", "label_gap"]
