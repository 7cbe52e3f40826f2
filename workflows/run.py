"""``workflows run``: a campaign of seeded episodes over scenarios x controllers.

Every (scenario, controller, seed) episode runs in a worker process; the parent writes each
finished episode atomically (workflows/results.py), so a killed run loses at most the episodes
in flight and a rerun into the same folder repeats none. The summary is computed from the
episode files alone, sorted, without timestamps: same seeds, same summary.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import multiprocessing as mp
import os
import platform
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from plant.aircraft_data import AIRCRAFT_XML
from workflows.errors import UsageError
from workflows.results import _atomic_write_bytes
from workflows.schema import ControllerSpec, Workflow, load_workflow


@dataclass(frozen=True)
class Task:
    scenario: str
    controller: ControllerSpec
    fmu_path: str | None
    seed: int

    @property
    def stem(self) -> str:
        return f"{self.scenario}__{self.controller.id}__seed{self.seed:05d}"


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _resolve_fmu(spec: ControllerSpec, wf_path: Path) -> str | None:
    if spec.kind != "fmu":
        return None
    for base in (wf_path.parent, Path.cwd(), Path(__file__).resolve().parents[1]):
        p = (base / spec.path).resolve()
        if p.is_file():
            return str(p)
    raise UsageError(f"{wf_path}: controller {spec.id!r}: FMU {spec.path!r} not found")


def _run_task(args: tuple[Task, Workflow]) -> tuple[str, dict, dict]:
    task, wf = args
    from workflows.controllers import FcsController, FmuController
    from workflows.episode import run_episode, spec_from_seed

    spec = spec_from_seed(task.scenario, task.seed, steps=wf.steps, fault_time_s=wf.fault_time_s,
                          setpoint_time_s=wf.setpoint_time_s, gusts=wf.gusts, sensor_noise=wf.sensor_noise)
    ctl = FcsController() if task.controller.kind == "fcs" else FmuController(task.fmu_path, task.controller.id)
    ctl.name = task.controller.id
    try:
        res = run_episode(spec, ctl)
    finally:
        ctl.close()
    return task.stem, res.summary(), res.trajectory


def _write(out: Path, stem: str, summary: dict, traj: dict) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    tdir = out / "trajectories"
    tdir.mkdir(parents=True, exist_ok=True)
    tmp = tdir / f".{stem}.parquet.tmp"
    pq.write_table(pa.table({k: pa.array(v) for k, v in traj.items()}), tmp)
    os.replace(tmp, tdir / f"{stem}.parquet")
    _atomic_write_bytes(out / "episodes" / f"{stem}.json", json.dumps(summary, indent=1).encode())


def aggregate(wf: Workflow, episodes: dict[str, dict]) -> dict:
    scen: dict = {}
    for s in wf.scenarios:
        scen[s] = {}
        for c in wf.controllers:
            rows = [e for e in episodes.values() if e["scenario"] == s and e["controller"] == c.id]
            rows.sort(key=lambda e: e["seed"])
            if not rows:
                continue
            ret = np.array([e["return"] for e in rows])
            scen[s][c.id] = {
                "episodes": len(rows),
                "return_mean": float(ret.mean()),
                "return_std": float(ret.std()),
                "crash_rate": float(np.mean([e["crashed"] for e in rows])),
                "rms_h_ft": float(np.mean([e["rms_h_ft"] for e in rows])),
                "rms_psi_deg": float(np.mean([e["rms_psi_deg"] for e in rows])),
                "rms_vt_fps": float(np.mean([e["rms_vt_fps"] for e in rows])),
                "crash_reasons": sorted({e["crash_reason"] for e in rows if e["crash_reason"]}),
            }
    return scen


def evaluate_requirements(wf: Workflow, scen: dict) -> list[dict]:
    out = []
    for r in wf.requirements:
        cell = scen.get(r.scenario, {}).get(r.controller)
        value = None if cell is None else cell[r.metric]
        ok = value is not None and (r.max is None or value <= r.max) and (r.min is None or value >= r.min)
        out.append({"id": r.id, "text": r.text, "metric": r.metric, "scenario": r.scenario,
                    "controller": r.controller, "max": r.max, "min": r.min, "value": value,
                    "verdict": "pass" if ok else "fail",
                    "test_cases": [f"{r.scenario}__{r.controller}__seed{wf.seed + i:05d}"
                                   for i in range(wf.episodes)]})
    return out


def _git_commit() -> str | None:
    try:
        root = Path(__file__).resolve().parents[1]
        return subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None


def configuration_index(wf_path: Path, wf_sha: str, fmus: dict[str, str]) -> dict:
    pkgs = {}
    for name in ("jsbsim", "casadi", "fmpy", "gymnasium", "numpy", "onnx", "onnxruntime", "pyarrow", "ftdt"):
        try:
            pkgs[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            pkgs[name] = None
    return {
        "workflow_file": {"path": str(wf_path), "sha256": wf_sha},
        "aircraft_file": {"path": str(AIRCRAFT_XML), "sha256": sha256_file(AIRCRAFT_XML)},
        "fmus": {cid: {"path": p, "sha256": sha256_file(Path(p))} for cid, p in sorted(fmus.items())},
        "code_commit": _git_commit(),
        "packages": pkgs,
    }


def run_workflow(name: str, out: Path, episodes: int | None = None, workers: int | None = None,
                 progress: bool = True) -> dict:
    wf, wf_path, wf_sha = load_workflow(name)
    if episodes is not None:
        if episodes < 1:
            raise UsageError(f"--episodes {episodes} must be >= 1")
        wf = Workflow(**{**wf.__dict__, "episodes": episodes})
    fmus = {c.id: _resolve_fmu(c, wf_path) for c in wf.controllers if c.kind == "fmu"}
    for cid, p in fmus.items():  # refuse a corrupt or mismatched FMU before anything runs
        from workflows.controllers import FmuController

        FmuController(p, cid).close()
    config = json.dumps({"workflow_sha256": wf_sha, "episodes": wf.episodes}, sort_keys=True)
    config_sha = hashlib.sha256(config.encode()).hexdigest()

    out.mkdir(parents=True, exist_ok=True)
    marker = out / "run.json"
    if marker.exists():
        prev = json.loads(marker.read_text())
        if prev.get("config_sha256") != config_sha:
            raise UsageError(f"{out} holds a run of a different configuration ({prev.get('workflow')}); "
                             f"use another --out")
    else:
        _atomic_write_bytes(marker, json.dumps({"workflow": wf.workflow, "config_sha256": config_sha}).encode())

    tasks = [Task(s, c, fmus.get(c.id), wf.seed + i)
             for s in wf.scenarios for c in wf.controllers for i in range(wf.episodes)]
    todo = [t for t in tasks if not (out / "episodes" / f"{t.stem}.json").exists()]
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(todo) or 1))
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=wf.workflow, unit="ep",
               disable=not progress, file=sys.stderr)
    try:
        if todo:
            if n_workers == 1:
                for t in todo:
                    _write(out, *_run_task((t, wf)))
                    bar.update()
            else:
                ctx = mp.get_context("spawn")
                with ctx.Pool(n_workers) as pool:
                    for stem, summary, traj in pool.imap_unordered(_run_task, [(t, wf) for t in todo]):
                        _write(out, stem, summary, traj)
                        bar.update()
    finally:
        bar.close()

    episodes_data = {t.stem: json.loads((out / "episodes" / f"{t.stem}.json").read_text()) for t in tasks}
    scen = aggregate(wf, episodes_data)
    summary = {"workflow": wf.workflow, "config_sha256": config_sha, "episodes_per_cell": wf.episodes,
               "scenarios": scen}
    reqs = evaluate_requirements(wf, scen)
    summary["requirements"] = {r["id"]: r["verdict"] for r in reqs}
    _atomic_write_bytes(out / "summary.json", json.dumps(summary, indent=1, sort_keys=True).encode())

    from workflows.report import write_evidence, write_report

    write_evidence(out, wf, reqs, configuration_index(wf_path, wf_sha, fmus), platform_record())
    write_report(out, wf, summary, reqs)
    return summary


def platform_record() -> dict:
    return {"python": sys.version, "platform": platform.platform(), "machine": platform.machine(),
            "cpu_count": os.cpu_count()}
