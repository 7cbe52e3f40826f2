"""Benchmark: one 0.1 s control step of the plant, ``FtUavEnv.step`` (12 JSBSim frames at 120 Hz +
observation + reward), with sensor noise, gusts and domain randomization on, next to bare JSBSim
(12 x ``FGFDMExec.run()`` of jsbsim's own c172p and of our ftuav) measured in the same run.

Prints one JSON object on stdout. Target (DESIGN.md, Performance): <= 0.2 ms per control step;
reference there: JSBSim c172p alone, 7.9 us per 1/120 s frame.

    python benchmarks/plant_step.py [--runs 3] [--steps 1000]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import statistics
import sys
import time

import jsbsim
import numpy as np

from plant.aircraft_data import AIRCRAFT_NAME, AIRCRAFT_ROOT
from plant.env import EnvConfig, FtUavEnv
from plant.fcs import CONTROL_DT_S, make_fcs
from plant.sim import JSBSIM_DT_S, SUBSTEPS, Controls, InitialState, Simulator

TARGET_MS = 0.2
REFERENCE_C172P_US_PER_FRAME = 7.9


@contextlib.contextmanager
def stdout_to_stderr():
    """JSBSim writes to the C stdout while loading; keep stdout for the one JSON object."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _summary(samples_s: list[float], scale: float = 1e3) -> dict[str, float]:
    x = np.asarray(samples_s) * scale
    return {"median": float(np.median(x)), "mean": float(np.mean(x)), "p10": float(np.percentile(x, 10)),
            "p90": float(np.percentile(x, 90)), "n": int(x.size)}


def _new_episode(env: FtUavEnv, seed: int):
    obs, info = env.reset(seed=seed)
    tp = env.trim_point
    return make_fcs(tp.controls.as_array(), tp.state.theta_rad), info


def time_env(runs: int, steps: int, warmup: int = 50) -> tuple[list[float], list[float], int]:
    """Wall time of each FtUavEnv.step; actions from the baseline FCS (outside the timed region).
    Episodes end (truncated at 1000 steps, or a crash) with an untimed reset. Returns all step times,
    the median of each run and the number of resets a crash forced."""
    samples: list[float] = []
    run_medians: list[float] = []
    crash_resets = 0
    for run in range(runs):
        with stdout_to_stderr():
            env = FtUavEnv(EnvConfig())  # defaults: 1000-step episodes, noise, gusts, DR with redraws on
        seed = 1000 * run
        fcs, info = _new_episode(env, seed)
        this_run: list[float] = []
        k = 0
        while len(this_run) < steps:
            action = fcs.update(CONTROL_DT_S, info["controller_inputs"])
            t0 = time.perf_counter()
            obs, r, terminated, truncated, info = env.step(action)
            dt = time.perf_counter() - t0
            k += 1
            if k > warmup:
                this_run.append(dt)
            if terminated or truncated:
                crash_resets += int(terminated)
                seed += 1
                fcs, info = _new_episode(env, seed)
        env.close()
        samples += this_run
        run_medians.append(statistics.median(this_run) * 1e3)
    return samples, run_medians, crash_resets


def _bare(root: str, model: str) -> jsbsim.FGFDMExec:
    with stdout_to_stderr():
        fdm = jsbsim.FGFDMExec(root, None)
        fdm.set_debug_level(0)
        if not fdm.load_model(model):
            raise RuntimeError(f"FGFDMExec.load_model({model!r}) returned false")
        fdm.set_dt(JSBSIM_DT_S)
        fdm["ic/h-sl-ft"] = 5000.0
        fdm["ic/vc-kts"] = 100.0
        fdm["ic/psi-true-deg"] = 0.0
        fdm["fcs/throttle-cmd-norm"] = 0.6
        fdm.run_ic()
    return fdm


def time_bare(root: str, model: str, runs: int, steps: int) -> list[float]:
    """Wall time of 12 x FGFDMExec.run(), a fresh FDM per run."""
    samples: list[float] = []
    for _ in range(runs):
        fdm = _bare(root, model)
        run = fdm.run
        for k in range(steps + 50):
            t0 = time.perf_counter()
            for _ in range(SUBSTEPS):
                run()
            dt = time.perf_counter() - t0
            if k >= 50:
                samples.append(dt)
    return samples


def time_simulator_advance(runs: int, steps: int) -> list[float]:
    """Our Simulator.advance (12 frames behind the plant's choke point), no obs or reward."""
    samples: list[float] = []
    for _ in range(runs):
        with Simulator() as sim:
            sim.initialize(InitialState(h_ft=14000.0, u_fps=310.0, w_fps=-3.6), Controls(elevator=0.02, throttle=0.46))
            for k in range(steps + 50):
                t0 = time.perf_counter()
                sim.advance()
                dt = time.perf_counter() - t0
                if k >= 50:
                    samples.append(dt)
                sim.read_state()
    return samples


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--steps", type=int, default=1000, help="timed control steps per run")
    args = ap.parse_args(argv)

    # interleave: reference, plant, reference, so drift on a shared machine shows in the two references
    c172_a = time_bare(jsbsim.get_default_root_dir(), "c172p", args.runs, args.steps)
    env_samples, env_run_medians, crash_resets = time_env(args.runs, args.steps)
    c172_b = time_bare(jsbsim.get_default_root_dir(), "c172p", args.runs, args.steps)
    ftuav = time_bare(str(AIRCRAFT_ROOT), AIRCRAFT_NAME, args.runs, args.steps)
    advance = time_simulator_advance(args.runs, args.steps)

    env_s = _summary(env_samples)
    c172 = _summary(c172_a + c172_b)
    ftuav_s = _summary(ftuav)
    adv_s = _summary(advance)
    result = {
        "benchmark": "plant_step",
        "what": "FtUavEnv.step, one 0.1 s control step (12 JSBSim frames + obs + reward), noise+gusts+DR on",
        "runs": args.runs,
        "steps_per_run": args.steps,
        "env_step_ms": env_s | {"run_medians": env_run_medians},
        "crash_resets": crash_resets,
        "bare_jsbsim_c172p_12_frames_ms": c172 | {"median_before": statistics.median(c172_a) * 1e3,
                                                  "median_after": statistics.median(c172_b) * 1e3},
        "bare_jsbsim_ftuav_12_frames_ms": ftuav_s,
        "simulator_advance_ms": adv_s,
        "c172p_us_per_frame": c172["median"] * 1e3 / SUBSTEPS,
        "ftuav_us_per_frame": ftuav_s["median"] * 1e3 / SUBSTEPS,
        "reference_c172p_us_per_frame": REFERENCE_C172P_US_PER_FRAME,
        "ratio_env_step_over_bare_c172p": env_s["median"] / c172["median"],
        "ratio_env_step_over_bare_ftuav": env_s["median"] / ftuav_s["median"],
        "env_overhead_over_advance_ms": env_s["median"] - adv_s["median"],
        "target_ms": TARGET_MS,
        "target_met": env_s["median"] <= TARGET_MS,
        "machine": {"python": platform.python_version(), "jsbsim": jsbsim.__version__, "cpus": os.cpu_count(),
                    "load_avg_1min": os.getloadavg()[0], "platform": platform.platform()},
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
