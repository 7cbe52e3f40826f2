"""Training pipelines as workflows (``kind: pipeline``): collect the expert dataset with the
privileged teacher, train a student, export its ONNX step model, build its FMU, write a manifest.

Each stage resumes: the dataset collection skips finished shards, training continues from its
checkpoint, export and FMU build are redone from the checkpoint (they take seconds). torch is
imported only here, when a pipeline runs; campaigns never need it.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from workflows.errors import UsageError


@dataclass(frozen=True)
class DatasetStage:
    out: str
    """dataset folder"""
    episodes: int = 2000
    steps: int = 1000
    seed: int = 0
    episodes_per_shard: int = 20


@dataclass(frozen=True)
class TrainStage:
    out: str
    """checkpoint folder"""
    model: str = "dt"
    """dt (Decision Transformer), or a student baseline: lstm, tcn, mlp (default sizes)"""
    steps: int = 3000
    batch_size: int = 256
    lr: float = 1e-4
    weight_decay: float = 1e-4
    lyapunov_gamma: float = 0.1
    lyapunov_steps: int = 2000
    context_steps: int = 60
    d_model: int = 128
    n_layer: int = 3
    n_head: int = 4
    seed: int = 0


@dataclass(frozen=True)
class ExportStage:
    controller_id: str
    onnx: str
    fmu: str
    lyapunov_onnx: str | None = None


@dataclass(frozen=True)
class Pipeline:
    workflow: str
    kind: str
    """pipeline"""
    dataset: DatasetStage
    train: TrainStage
    export: ExportStage
    description: str = ""
    manifest: str = "artifacts/MANIFEST.json"
    """manifest to add this pipeline's artifacts to"""


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _resolve(base: Path, p: str) -> Path:
    q = Path(p)
    return q if q.is_absolute() else (base / q)


def run_pipeline(pl: Pipeline, wf_path: Path, wf_sha: str, root: Path | None = None, log=print) -> dict:
    try:
        import torch  # noqa: F401
    except ImportError:
        raise UsageError("training pipelines need torch: pip install torch==2.13.0, "
                         "then pip install -e '.[training]'") from None
    from fmu_controller import build_fmu
    from training.collect import CollectConfig, collect
    from training.dt import DTConfig
    from training.lyapunov import LyapunovConfig
    from training.train_dt import TrainDTConfig, export, train

    base = root or Path.cwd()
    d, t, e = pl.dataset, pl.train, pl.export
    ds_dir = _resolve(base, d.out)
    log(f"[1/4] dataset -> {ds_dir}")
    manifest = collect(CollectConfig(episodes=d.episodes, episode_steps=d.steps, seed=d.seed,
                                     episodes_per_shard=d.episodes_per_shard), ds_dir,
                       command=f"workflows run {wf_path}")
    run_dir = _resolve(base, t.out)
    log(f"[2/4] train {t.model} -> {run_dir}")
    onnx_path, fmu_path = _resolve(base, e.onnx), _resolve(base, e.fmu)
    lyap_path = _resolve(base, e.lyapunov_onnx) if e.lyapunov_onnx else None
    if t.model == "dt":
        cfg = TrainDTConfig(steps=t.steps, batch_size=t.batch_size, lr=t.lr, weight_decay=t.weight_decay,
                            lyapunov_gamma=t.lyapunov_gamma, lyapunov=LyapunovConfig(steps=t.lyapunov_steps),
                            model=DTConfig(d_model=t.d_model, n_layer=t.n_layer, n_head=t.n_head,
                                           context_steps=t.context_steps), seed=t.seed)
        res = train(ds_dir, run_dir, cfg, log=lambda m: log(f"  {m}"))
        log(f"[3/4] export -> {onnx_path}")
        prov = export(run_dir, onnx_path, lyap_path, controller_id=e.controller_id)
    elif t.model in ("lstm", "tcn", "mlp"):
        from training import train_student

        scfg = train_student.TrainStudentConfig(kind=t.model, steps=t.steps, batch_size=t.batch_size, lr=t.lr,
                                                weight_decay=t.weight_decay, seed=t.seed)
        res = train_student.train(ds_dir, run_dir, scfg, log=lambda m: log(f"  {m}"))
        log(f"[3/4] export -> {onnx_path}")
        prov = train_student.export(run_dir, onnx_path, controller_id=e.controller_id)
        lyap_path = None
    else:
        raise UsageError(f"{wf_path}: train.model: {t.model!r} is not one of dt, lstm, tcn, mlp")
    log(f"[4/4] FMU -> {fmu_path}")
    build_fmu(onnx_path, fmu_path)

    mpath = _resolve(base, pl.manifest)
    entries = json.loads(mpath.read_text()) if mpath.is_file() else {"artifacts": {}}
    files = [onnx_path, fmu_path] + ([lyap_path] if lyap_path else [])
    for f in files:
        entries["artifacts"][f.name] = {
            "sha256": _sha(f), "workflow": str(wf_path.name), "workflow_sha256": wf_sha,
            "command": f"workflows run {wf_path.name}", "code_commit": manifest.get("code_commit"),
            "dataset_sha256": manifest["dataset_sha256"], "dataset_steps": manifest["n_steps"],
            "training_steps": prov["training_step"], "controller_id": e.controller_id,
        }
    mpath.parent.mkdir(parents=True, exist_ok=True)
    mpath.write_text(json.dumps(entries, indent=1, sort_keys=True) + "\n")
    summary = {"workflow": pl.workflow, "dataset_sha256": manifest["dataset_sha256"],
               "dataset_steps": manifest["n_steps"],
               "training": res, "artifacts": {f.name: _sha(f) for f in files}}
    return summary
