"""Benchmark: throughput of a fault-matrix campaign (8 scenarios x N episodes x 1000 steps) through
the local executor on all cores, flown by the baseline FCS, next to the plant alone (the same
episodes with the trim command held constant, no controller) measured in the same run; with
``--fmu PATH`` also flown by that controller FMU.

Each pass goes through ``workflows.run.run_tasks``, as ``workflows run`` does: worker processes
started per pass, every episode written (Parquet trajectory + JSON) into a temporary folder. Prints
one JSON object on stdout: episodes and steps per second per pass, the ratio to the plant alone, and
the paper-scale matrix (8 x 100 episodes x 1000 steps) extrapolated against its 10-minute target
(DESIGN.md, Performance). Crashed episodes end early, so each pass also reports the steps it flew;
the ``full_length`` extrapolation assumes no episode crashes.

    python benchmarks/fault_matrix.py [--episodes 2] [--steps 1000] [--workers N] [--fmu PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from plant.faults import SCENARIO_NAMES
from workflows.executors import Task, TaskFn, run_task
from workflows.run import check_fmus, run_tasks
from workflows.schema import ControllerSpec, Workflow

FAULT_MATRIX = ("nominal", "jammed_rudder", "broken_aileron", "saturated_elevator", "landing_gear", "shifted_cg",
                "damaged_tail", "damaged_wing")
PAPER_EPISODES = 8 * 100
PAPER_STEPS = 1000
TARGET_S = 600.0


class TrimHold:
    """No controller: the episode's trim command, held. What the plant alone costs."""

    name = "plant_only"

    def reset(self, trim) -> None:
        self._u = trim.controls.as_array()

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray:
        return self._u

    def close(self) -> None:
        pass


def plant_only_task(args: tuple[Task, Workflow]):
    """run_task with the controller replaced by TrimHold (runs in a worker process)."""
    task, wf = args
    from plant.episode import run_episode, spec_from_seed

    spec = spec_from_seed(task.scenario, task.seed, steps=wf.steps, fault_time_s=wf.fault_time_s,
                          setpoint_time_s=wf.setpoint_time_s, gusts=wf.gusts, sensor_noise=wf.sensor_noise)
    res = run_episode(spec, TrimHold())
    return task.stem, res.summary(), res.trajectory


def time_pass(label: str, wf: Workflow, spec: ControllerSpec, fmu_path: str | None, workers: int,
              fn: TaskFn) -> dict:
    tasks = [Task(s, spec, fmu_path, wf.seed + i) for s in wf.scenarios for i in range(wf.episodes)]
    with tempfile.TemporaryDirectory(prefix=f"bench_fault_matrix_{label}_") as tmp:
        out = Path(tmp)
        t0 = time.perf_counter()
        n = run_tasks(out, wf, tasks, workers=workers, progress=False, fn=fn)
        wall = time.perf_counter() - t0
        eps = [json.loads(f.read_text()) for f in sorted((out / "episodes").glob("*.json"))]
    steps = sum(e["steps"] for e in eps)
    return {"episodes": n, "steps_flown": steps, "crashed": sum(e["crashed"] for e in eps),
            "crash_reasons": sorted({e["crash_reason"].split(":")[0] for e in eps if e["crash_reason"]}),
            "wall_s": wall, "episodes_per_s": n / wall, "steps_per_s": steps / wall}


def extrapolate(p: dict, steps: int) -> dict:
    """800 episodes: at this pass's episode rate (scaled to 1000-step episodes, crashes as flown here),
    and at its step rate with every episode flown to full length (per-episode set-up amortized the same)."""
    at_mix = PAPER_EPISODES / p["episodes_per_s"] * PAPER_STEPS / steps
    full = PAPER_EPISODES * PAPER_STEPS / p["steps_per_s"]
    return {"wall_s_at_this_crash_mix": at_mix, "wall_s_full_length": full, "target_s": TARGET_S,
            "target_met_at_this_crash_mix": at_mix <= TARGET_S, "target_met_full_length": full <= TARGET_S}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2, help="episodes per scenario")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="worker processes (default: all cores)")
    ap.add_argument("--fmu", help="also fly this controller FMU")
    args = ap.parse_args(argv)
    assert set(FAULT_MATRIX) <= set(SCENARIO_NAMES)

    fcs = ControllerSpec("fcs", "fcs")
    wf = Workflow(workflow="bench_fault_matrix", scenarios=list(FAULT_MATRIX), controllers=[fcs],
                  episodes=args.episodes, steps=args.steps)
    passes: dict[str, dict] = {}
    load_before = os.getloadavg()[0]
    # reference, FCS, reference again: drift on a shared machine shows in the two references
    plant_a = time_pass("plant_a", wf, fcs, None, args.workers, plant_only_task)
    passes["fcs"] = time_pass("fcs", wf, fcs, None, args.workers, run_task)
    if args.fmu:
        fmu_path = str(Path(args.fmu).resolve())
        check_fmus({"fmu": fmu_path})
        passes["fmu"] = time_pass("fmu", wf, ControllerSpec("fmu", "fmu", fmu_path), fmu_path, args.workers,
                                  run_task) | {"path": fmu_path}
    plant_b = time_pass("plant_b", wf, fcs, None, args.workers, plant_only_task)
    plant = {k: plant_a[k] + plant_b[k] for k in ("episodes", "steps_flown", "crashed", "wall_s")}
    plant |= {"episodes_per_s": plant["episodes"] / plant["wall_s"],
              "steps_per_s": plant["steps_flown"] / plant["wall_s"],
              "episodes_per_s_before": plant_a["episodes_per_s"], "episodes_per_s_after": plant_b["episodes_per_s"],
              "crash_reasons": sorted(set(plant_a["crash_reasons"]) | set(plant_b["crash_reasons"]))}

    result = {
        "benchmark": "fault_matrix",
        "what": f"8 scenarios x {args.episodes} episodes x {args.steps} steps (0.1 s), local executor, "
                f"{args.workers} worker processes, every episode written; plant_only: trim command held",
        "plant_only": plant,
        **{name: p | {"ratio_episodes_per_s_over_plant_only": p["episodes_per_s"] / plant["episodes_per_s"],
                      "ratio_steps_per_s_over_plant_only": p["steps_per_s"] / plant["steps_per_s"],
                      "paper_scale_800_episodes": extrapolate(p, args.steps)} for name, p in passes.items()},
        "plant_only_paper_scale_800_episodes": extrapolate(plant, args.steps),
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "workers": args.workers,
                    "load_avg_1min_before": load_before, "load_avg_1min_after": os.getloadavg()[0],
                    "platform": platform.platform()},
    }
    sys.stdout.write(json.dumps(result) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
