"""Writing results: one Parquet trajectory and one JSON summary per episode, atomically."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from plant.episode import EpisodeResult
from training.provenance import atomic_write_bytes
from workflows.schema import episode_stem


def write_episode(out_dir: Path, res: EpisodeResult) -> Path:
    """trajectories/<stem>.parquet then episodes/<stem>.json (the JSON marks the episode done)."""
    return write_episode_files(out_dir, episode_stem(res.scenario, res.controller, res.seed), res.summary(),
                               res.trajectory)


def write_episode_files(out_dir: Path, stem: str, summary: dict, trajectory: dict) -> Path:
    """The one writer of an episode's files: trajectories/<stem>.parquet, then episodes/<stem>.json
    (the JSON marks the episode done), each atomically; returns the JSON's path."""
    table = pa.table({k: pa.array(v) for k, v in trajectory.items()})
    tdir = out_dir / "trajectories"
    tdir.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=tdir, prefix=f".{stem}.", suffix=".parquet")
    os.close(fd)
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, tdir / f"{stem}.parquet")
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    summary_path = out_dir / "episodes" / f"{stem}.json"
    atomic_write_bytes(summary_path, json.dumps(summary, indent=1).encode())
    return summary_path
