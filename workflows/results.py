"""Writing results: one Parquet trajectory and one JSON summary per episode, atomically."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from plant.episode import EpisodeResult
from workflows.schema import episode_stem


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are for reviewers to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_episode(out_dir: Path, res: EpisodeResult) -> Path:
    """trajectories/<stem>.parquet then episodes/<stem>.json (the JSON marks the episode done)."""
    stem = episode_stem(res.scenario, res.controller, res.seed)
    table = pa.table({k: pa.array(v) for k, v in res.trajectory.items()})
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
    _atomic_write_bytes(summary_path, json.dumps(res.summary(), indent=1).encode())
    return summary_path
