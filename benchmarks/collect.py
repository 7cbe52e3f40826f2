"""Dataset collection throughput: teacher steps per second on all cores, next to the plant alone.

Prints one JSON object. The reference is the same episodes flown with the trim command held (no
teacher, no recording), measured in the same run, so the ratio reads the teacher's and the
recorder's cost on a noisy machine.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np


def _plant_only(args: tuple[int, int]) -> int:
    from plant.env import EnvConfig, FtUavEnv

    seed, steps = args
    env = FtUavEnv(EnvConfig(episode_steps=steps, randomize=True))
    env.reset(seed=seed)
    a = env.trim_point.controls.as_array()
    n = 0
    for _ in range(steps):
        *_, term, trunc, _ = env.step(a)
        n += 1
        if term or trunc:
            break
    return n


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=8)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--teacher", default="ramp", help="teacher preset (training.teacher.TEACHER_PRESETS)")
    a = ap.parse_args()
    from training.collect import CollectConfig, collect

    with tempfile.TemporaryDirectory() as d:
        per_shard = max(1, a.episodes // a.workers)
        cfg = CollectConfig(episodes=a.episodes, episode_steps=a.steps, episodes_per_shard=per_shard,
                            teacher=a.teacher)
        t = time.perf_counter()
        m = collect(cfg, d, workers=a.workers, progress=False)
        t_collect = time.perf_counter() - t
    t = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as ex:
        n_ref = sum(ex.map(_plant_only, [(i, a.steps) for i in range(a.episodes)]))
    t_ref = time.perf_counter() - t
    sps = m["n_steps"] / t_collect
    full = 2_000_000 / sps
    print(json.dumps({
        "benchmark": "collect", "teacher": a.teacher, "workers": a.workers, "episodes": a.episodes,
        "collect_steps": m["n_steps"], "collect_s": round(t_collect, 2), "collect_steps_per_s": round(sps, 1),
        "reference": "plant only, trim command held, same episodes and workers",
        "reference_steps": n_ref, "reference_steps_per_s": round(n_ref / t_ref, 1),
        "ratio_collect_over_reference": round(sps / (n_ref / t_ref), 3),
        "paper_dataset_2M_steps_extrapolated_min": round(full / 60, 1),
        "crashed_episodes": int(np.sum([s["crashes"] for s in m["shards"]])),
    }))


if __name__ == "__main__":
    main()
