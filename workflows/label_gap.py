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
STOP_TOLERANCE = 1e-3
"""a label within this of an actuator stop counts as at the stop"""


class LabelProbe:
    """Wraps a controller: flies its commands and records their distance to the teacher's labels."""

    def __init__(self, inner: Controller, teacher: str = "anchored"):
        from training.teacher import LqrTeacher, teacher_preset

        self.inner, self.name = inner, inner.name
        self._teacher = LqrTeacher(teacher_preset(teacher))
        self.gaps: list[np.ndarray] = []
        self.at_stop: list[np.ndarray] = []

    def reset(self, trim: TrimResult) -> None:
        self.inner.reset(trim)
        self._trim, self._started = trim, False
        self.gaps, self.at_stop = [], []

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
        self.at_stop.append((np.abs(label - ACTION_LOW) <= STOP_TOLERANCE)
                            | (np.abs(label - ACTION_HIGH) <= STOP_TOLERANCE))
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
    stop_share: tuple[float, float, float, float] = (np.nan,) * 4
    """share of the steps whose label is at an actuator stop, per channel"""
    stop_gap: tuple[float, float, float, float] = (np.nan,) * 4
    """mean |command - label| over those steps (NaN where there are none): how far short of a stop
    the controller stays where the teacher commands it (training.dt.DTConfig.command_margin)"""

    @classmethod
    def from_flights(cls, scenario: str, flights: list[tuple[np.ndarray, bool, str, np.ndarray]]) -> LabelGap:
        """The scenario's row from its flights: (|gap| per step, crashed, controller name, label at a stop)."""
        g = np.concatenate([f[0] for f in flights])
        stop = np.concatenate([f[3] for f in flights])
        n_stop = stop.sum(axis=0)
        stop_gap = np.where(n_stop > 0, (g * stop).sum(axis=0) / np.maximum(n_stop, 1), np.nan)
        mean = (lambda a: a.mean(axis=0)) if len(g) else (lambda a: np.full(4, np.nan))
        return cls(scenario, flights[0][2], len(flights), len(g), sum(f[1] for f in flights),
                   tuple(float(x) for x in mean(g)), tuple(float(x) for x in mean(stop)),
                   tuple(float(x) for x in stop_gap))

    def as_dict(self) -> dict:
        finite = lambda x: None if not np.isfinite(x) else x  # noqa: E731 (JSON has no NaN)
        return {"scenario": self.scenario, "controller": self.controller, "episodes": self.episodes,
                "steps": self.steps, "crashes": self.crashes,
                "mean_abs": dict(zip(CHANNELS, self.mean_abs, strict=True)),
                "label_at_stop_share": dict(zip(CHANNELS, self.stop_share, strict=True)),
                "gap_at_stop": {c: finite(v) for c, v in zip(CHANNELS, self.stop_gap, strict=True)}}


def _fly(args: tuple[str, str, int, int, str]) -> tuple[np.ndarray, bool, str, np.ndarray]:
    spec_str, scenario, seed, steps, teacher = args
    probe = LabelProbe(make_controller(spec_str), teacher)
    try:
        res = run_episode(spec_from_seed(scenario, seed, steps=steps), probe)
    finally:
        probe.close()
    gaps = np.array(probe.gaps) if probe.gaps else np.zeros((0, 4))
    at_stop = np.array(probe.at_stop) if probe.at_stop else np.zeros((0, 4), bool)
    return gaps, res.crashed, res.controller, at_stop


def label_gap(controller: str, scenarios: list[str], episodes: int, steps: int = 1000, seed: int = 0,
              teacher: str = "anchored", workers: int | None = None) -> list[LabelGap]:
    """One LabelGap per scenario over the test cases ``seed .. seed + episodes - 1``, on all cores."""
    tasks = [(controller, s, seed + i, steps, teacher) for s in scenarios for i in range(episodes)]
    from training.validate import map_on_cores

    out = map_on_cores(_fly, tasks, workers)
    return [LabelGap.from_flights(s, out[j * episodes:(j + 1) * episodes]) for j, s in enumerate(scenarios)]


__all__ = ["LabelGap", "LabelProbe", "label_gap"]
