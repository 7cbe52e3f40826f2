"""Expert dataset collection: privileged-teacher episodes under the paper's domain randomization.

Every episode: random trimmed start inside the envelope, random set-point changes, the paper's
randomization drawn at reset and redrawn every 20 s, gusts and sensor noise. In a fraction of the
episodes the flown action is the teacher's plus Gaussian noise while the label stays the clean
action, so the data shows recoveries from states the teacher alone never visits.

Parallel over all cores (one shard of episodes per task), a progress bar, and resumable: shards
already listed in the manifest are not collected again; the manifest is rewritten atomically
after each shard. Same config and seed, same shards, byte for byte.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing as mp
import os
import sys
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import ClassVar

import numpy as np
from tqdm import tqdm

from plant.env import EnvConfig, FtUavEnv
from plant.errors import InvalidValueError, TrimError
from plant.observation import lyapunov_state
from plant.randomization import AirframeMix
from plant.sim import ACTION_HIGH, ACTION_LOW, S
from training.dataset import (
    EXEC_COLS,
    FORMAT_VERSION,
    INPUT_COLS,
    LABEL_COLS,
    LYAP_COLS,
    PRIV_COLS,
    DatasetError,
    arrow_schema,
    dataset_content_hash,
    dataset_hash,
    write_shard,
)
from training.provenance import git_commit, machine, sha256_file
from training.teacher import LqrTeacher, teacher_preset

_LYAP_TRUE = ("h_ft", "psi_rad", "vt_fps", "phi_rad", "p_rad_s", "q_rad_s", "r_rad_s")
"""true-state entries of plant.observation.lyapunov_state, after the three set-points"""


@dataclass(frozen=True)
class CollectConfig:
    episodes: int = 2000
    """episodes to collect (paper: 2 million steps = 2,000 x 1,000)"""
    episode_steps: int = 1000
    seed: int = 0
    """episode i is collected with seed + i"""
    episodes_per_shard: int = 20
    action_noise_std: float = 0.05
    """std of the Gaussian noise added to the flown (not the labelled) action, normalized units"""
    noisy_fraction: float = 0.5
    """fraction of episodes flown with injected action noise"""
    teacher: str = "ramp"
    """the teacher that flies and labels: a name in training.teacher.TEACHER_PRESETS (ramp, anchored)"""
    airframe_design: float = 0.0
    airframe_sparse: float = 0.0
    airframe_sparse_rows: int = 3
    airframe_jam: float = 0.0
    airframe_jam_max_norm: float = 0.7
    airframe_jam_aileron: float = 0.0
    airframe_jam_aileron_max_norm: float = 0.3
    airframe_engine: float = 0.0
    airframe_engine_max_scale: float = 0.7
    airframe_dihedral: float = 0.0
    airframe_dihedral_min_scale: float = -1.5
    airframe_wing: float = 0.0
    airframe_wing_min_loss: float = 0.06
    airframe_wing_max_loss: float = 0.36
    """the randomized airframes' joint distribution (plant.randomization.AirframeMix): shares of
    design-airframe and sparse draws, the most rows a sparse draw perturbs; the rest all rows at once;
    the shares of episodes with a damaged semi-wing, with a jam (of the jams, the share on the aileron
    instead of the rudder) and with an engine fault or a weakened or reversed dihedral effect, and
    their severities"""

    LATER_FIELDS: ClassVar[tuple[str, ...]] = ("teacher", "airframe_design", "airframe_sparse",
                                               "airframe_sparse_rows", "airframe_jam", "airframe_jam_max_norm",
                                               "airframe_engine", "airframe_engine_max_scale",
                                               "airframe_jam_aileron", "airframe_jam_aileron_max_norm",
                                               "airframe_dihedral", "airframe_dihedral_min_scale",
                                               "airframe_wing", "airframe_wing_min_loss", "airframe_wing_max_loss")
    """fields added after datasets were collected: hashed only when they differ from their default,
    so a dataset collected before a field existed keeps its identity"""

    def __post_init__(self) -> None:
        try:
            teacher_preset(self.teacher)
        except ValueError as e:
            raise DatasetError(f"collection config: teacher: {e}") from None
        try:
            self.airframes()
        except InvalidValueError as e:
            raise DatasetError(f"collection config: {e}") from None

    def airframes(self) -> AirframeMix:
        return AirframeMix(self.airframe_design, self.airframe_sparse, self.airframe_sparse_rows, self.airframe_jam,
                           self.airframe_jam_max_norm, self.airframe_jam_aileron, self.airframe_jam_aileron_max_norm,
                           self.airframe_engine, self.airframe_engine_max_scale, self.airframe_dihedral,
                           self.airframe_dihedral_min_scale, self.airframe_wing, self.airframe_wing_min_loss,
                           self.airframe_wing_max_loss)

    def randomized(self, rng: np.random.Generator) -> bool:
        """Whether this episode's airframe is randomized: every expert episode's is (draws nothing)."""
        return True

    def student(self) -> StudentStepModel | None:
        """The policy that flies beside the teacher: none for expert data."""
        return None

    def check_inputs(self) -> None:
        """Files the configuration names exist and are the ones it pins: none for expert data."""

    def matches(self, manifest: dict) -> bool:
        """Whether a folder's dataset (its manifest) was collected with this configuration."""
        return manifest.get("config_sha256") == self.config_sha256()

    def config_sha256(self) -> str:
        d = asdict(self)
        for f in fields(self):
            if f.name in self.LATER_FIELDS and d[f.name] == f.default:
                del d[f.name]
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()


@dataclass(frozen=True)
class DaggerConfig(CollectConfig):
    """A DAgger round: the student flies (its ONNX step model in the loop), the teacher labels.

    Each step is flown by the teacher with probability ``teacher_fraction`` (beta of DAgger's mixture
    policy) and by the student otherwise; the label is always the teacher's clean action, so the data
    covers the states the student itself reaches, recoveries from its own mistakes included. The
    student's file is pinned by its sha256 (part of the configuration's identity).
    """

    student_onnx: str = ""
    student_sha256: str = ""
    teacher_fraction: float = 0.5
    noisy_fraction: float = 0.0
    nominal_fraction: float = 0.25
    """fraction of episodes flown with the airframe as designed (no randomization): the evaluation's
    airframe sits at a corner of the paper's ranges, which uniform draws almost never visit"""

    def randomized(self, rng: np.random.Generator) -> bool:
        return not rng.random() < self.nominal_fraction

    def student(self) -> StudentStepModel:
        return StudentStepModel(self.student_onnx, self.student_sha256)

    def check_inputs(self) -> None:
        check_student(self.student_onnx, self.student_sha256)

    def matches(self, manifest: dict) -> bool:
        """Also true when only the student's path differs: the file is pinned by its sha256 (checked by
        ``check_inputs``), so a dataset moved together with its round's student resumes."""
        collected_at = manifest.get("config", {}).get("student_onnx", self.student_onnx)
        return any(CollectConfig.matches(c, manifest) for c in (self, replace(self, student_onnx=collected_at)))


def check_student(path: str, sha256: str) -> None:
    """The DAgger student exists and is the file the configuration pins."""
    if not Path(path).is_file():
        raise DatasetError(f"student {path!r}: no such ONNX file")
    if sha256_file(Path(path)) != sha256:
        raise DatasetError(f"student {path}: sha256 differs from the DAgger configuration's ({sha256[:12]}...)")


class StudentStepModel:
    """The student's ONNX step model (the contract of DESIGN.md: obs (1, 19), state -> action, state)."""

    _cache: dict[str, object] = {}

    def __init__(self, path: str, sha256: str):
        import onnxruntime as ort

        key = f"{path}:{sha256}"
        if key not in self._cache:
            check_student(path, sha256)
            so = ort.SessionOptions()
            so.intra_op_num_threads = so.inter_op_num_threads = 1
            self._cache[key] = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
        self.session = self._cache[key]
        shape = self.session.get_inputs()[1].shape
        self.state = np.zeros((1, int(shape[-1])), np.float32)

    def act(self, controller_inputs: np.ndarray) -> np.ndarray:
        action, self.state = self.session.run(None, {"obs": controller_inputs.astype(np.float32)[None],
                                                     "state": self.state})
        return action[0].astype(np.float64)


def _row_block(n: int) -> dict[str, np.ndarray]:
    cols = {f.name: np.zeros(n, dtype=np.float32) for f in arrow_schema()}
    for c in ("episode", "step"):
        cols[c] = np.zeros(n, dtype=np.int32)
    for c in ("terminated", "truncated"):
        cols[c] = np.zeros(n, dtype=bool)
    return cols


def collect_episode(cfg: CollectConfig, index: int) -> dict[str, np.ndarray] | None:
    """One teacher episode as columns; None if no randomized airframe trims at its start."""
    seed = cfg.seed + index
    rng = np.random.default_rng([seed, 104729])
    noisy = rng.random() < cfg.noisy_fraction
    randomize = cfg.randomized(rng)
    env = FtUavEnv(EnvConfig(episode_steps=cfg.episode_steps, randomize=randomize, airframes=cfg.airframes()))
    try:
        try:
            obs, info = env.reset(seed=seed)
        except TrimError:
            return None
        teacher = LqrTeacher(teacher_preset(cfg.teacher))
        teacher.reset(env.trim_point, env.params)
        student = cfg.student()
        n = cfg.episode_steps
        cols = _row_block(n)
        k = 0
        for k in range(n):
            label = teacher.act(info["state"], info["setpoints"], env.params)
            flown = label + (rng.normal(0.0, cfg.action_noise_std, 4) if noisy else 0.0)
            if student is not None:
                by_student = student.act(info["controller_inputs"])  # stepped every step: its memory stays whole
                if rng.random() >= cfg.teacher_fraction:
                    flown = by_student
            flown = np.clip(flown, ACTION_LOW, ACTION_HIGH)
            st, sp = info["state"], info["setpoints"]
            cols["episode"][k], cols["step"][k] = index, k
            for j, c in enumerate(INPUT_COLS):
                cols[c][k] = info["controller_inputs"][j]
            for j, c in enumerate(LABEL_COLS):
                cols[c][k] = label[j]
            for j, c in enumerate(EXEC_COLS):
                cols[c][k] = flown[j]
            lyap = lyapunov_state(sp.h_ft, sp.psi_rad, sp.vt_fps, *(st[S[n]] for n in _LYAP_TRUE))
            for j, c in enumerate(LYAP_COLS):
                cols[c][k] = lyap[j]
            for j, c in enumerate(PRIV_COLS):
                cols[c][k] = info["privileged"][j]
            obs, r, terminated, truncated, info = env.step(flown)
            cols["reward"][k] = r
            cols["terminated"][k], cols["truncated"][k] = terminated, truncated
            if terminated or truncated:
                break
        return {c: v[: k + 1] for c, v in cols.items()}
    finally:
        env.close()


def _collect_shard(args: tuple[CollectConfig, int, str]) -> dict:
    cfg, shard, folder = args
    first = shard * cfg.episodes_per_shard
    last = min(first + cfg.episodes_per_shard, cfg.episodes)
    parts = [e for e in (collect_episode(cfg, i) for i in range(first, last)) if e is not None]
    if not parts:
        raise DatasetError(f"shard {shard}: no episode could be started (no trimmable airframe)")
    cols = {c: np.concatenate([p[c] for p in parts]) for c in parts[0]}
    entry = write_shard(Path(folder) / f"shard-{shard:05d}.parquet", cols)
    entry["crashes"] = int(sum(bool(p["terminated"][-1]) for p in parts))
    entry["skipped_episodes"] = (last - first) - len(parts)
    return entry


def _write_manifest(folder: Path, manifest: dict) -> None:
    manifest["n_steps"] = int(sum(s["rows"] for s in manifest["shards"]))
    manifest["n_episodes"] = int(sum(s["episodes"] for s in manifest["shards"]))
    manifest["dataset_sha256"] = dataset_hash(manifest)
    content = dataset_content_hash(manifest)
    if content is not None:
        manifest["dataset_content_sha256"] = content
    else:
        manifest.pop("dataset_content_sha256", None)
    tmp = folder / ".manifest.json.tmp"
    tmp.write_text(json.dumps(manifest, indent=1, sort_keys=True))
    tmp.replace(folder / "manifest.json")


def collect(cfg: CollectConfig, folder: str | Path, workers: int | None = None, progress: bool = True,
            command: str | None = None) -> dict:
    folder = Path(folder)
    cfg.check_inputs()
    folder.mkdir(parents=True, exist_ok=True)
    mpath = folder / "manifest.json"
    if mpath.exists():
        manifest = json.loads(mpath.read_text())
        if not cfg.matches(manifest):
            raise DatasetError(f"{folder} holds a dataset of another configuration; use another folder")
    else:
        manifest = {"format": FORMAT_VERSION, "config": asdict(cfg), "config_sha256": cfg.config_sha256(),
                    "seed": cfg.seed, "teacher": "training.teacher.LqrTeacher",
                    "teacher_config": asdict(teacher_preset(cfg.teacher)), "code_commit": git_commit(),
                    "machine": machine(),
                    "command": command or " ".join(sys.argv), "schema": [f.name for f in arrow_schema()],
                    "shards": []}
    done = {s["file"] for s in manifest["shards"]}
    n_shards = -(-cfg.episodes // cfg.episodes_per_shard)
    todo = [i for i in range(n_shards) if f"shard-{i:05d}.parquet" not in done]
    bar = tqdm(total=n_shards, initial=n_shards - len(todo), desc="collect", unit="shard",
               disable=not progress, file=sys.stderr)
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(todo) or 1))
    try:
        tasks = [(cfg, i, str(folder)) for i in todo]
        if n_workers == 1:
            results = map(_collect_shard, tasks)
            for entry in results:
                manifest["shards"].append(entry)
                _write_manifest(folder, manifest)
                bar.update()
        else:
            with mp.get_context("spawn").Pool(n_workers) as pool:
                for entry in pool.imap_unordered(_collect_shard, tasks):
                    manifest["shards"].append(entry)
                    _write_manifest(folder, manifest)
                    bar.update()
    finally:
        bar.close()
    manifest["shards"].sort(key=lambda s: s["file"])
    _write_manifest(folder, manifest)
    return manifest


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="collect the expert dataset with the privileged teacher")
    p.add_argument("--out", required=True)
    p.add_argument("--episodes", type=int, default=CollectConfig.episodes)
    p.add_argument("--steps", type=int, default=CollectConfig.episode_steps)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int)
    p.add_argument("--teacher", default=CollectConfig.teacher, help="teacher preset: ramp (default) or anchored")
    a = p.parse_args(argv)
    m = collect(CollectConfig(episodes=a.episodes, episode_steps=a.steps, seed=a.seed, teacher=a.teacher), a.out,
                a.workers,
                command="python -m training.collect " + " ".join(argv or sys.argv[1:]))
    print(json.dumps({"n_steps": m["n_steps"], "n_episodes": m["n_episodes"], "dataset_sha256": m["dataset_sha256"]}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
