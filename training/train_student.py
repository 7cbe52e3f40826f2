"""Train an LSTM, TCN or MLP student (the paper's baselines) on the DT's data and export it like the DT.

Same dataset, normalization and targets as training/train_dt.py: inputs are the 17 OBSERVATION
features normalized with the dataset's mean/std and, for the sequence models, the previous action
*as flown* (``exec.*``, zeros at an episode's first step, as the step form's initial state); labels
are the teacher's clean actions. Optimizer settings default to the DT's (AdamW, 1e-4, batch 256,
weight decay 1e-4, warm-up), so the comparison differs only in the model. No return-to-go: the
students are plain behaviour cloning.

Windows are ``burn_in + K`` steps from random starts inside one episode; only the last K are scored,
and all of them in a window that starts at the episode's first step (the zero state *is* that
step's history):
- TCN: the memory is finite, R = receptive_field_steps (63 at the defaults). A burn-in of R - 1
  steps means every scored prediction sees exactly the inputs the step model sees in flight.
- LSTM: the memory is unbounded, so no finite window is exact. Training uses truncated windows
  (burn-in 60 + K 60 steps from a zero state), i.e. truncated backpropagation through time from
  random starts, the standard way to train recurrent controllers: gradients through hundreds of
  steps would vanish or explode anyway, the burn-in lets (h, c) forget the zero start before the
  loss is taken, and the forget gates learn to discount what lies further back than a window. In
  flight the step model runs from the episode's first step and its state may hold older context
  than any training window did; that is the approximation.
- MLP: memoryless, windows of one step and no burn-in.

Checkpoints rebuild themselves (weights, optimizer, step, kind, model arguments, resolved config,
dataset sha256, normalization, rng): ``train`` resumes from ``OUT/checkpoint.pt`` when it exists
and refuses one made from another dataset or configuration.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from plant.observation import features
from training.checkpoint import load_for_resume, resumable, save_checkpoint
from training.configs import JAMMED_LABELS
from training.dataset import Dataset, load_datasets, training_labels
from training.loop import optimize
from training.lstm import LSTMConfig, LSTMStudent
from training.mlp import MLPConfig, MLPStudent
from training.tcn import TCNConfig, TCNStudent
from training.train_dt import resolve_device

MODELS = {"lstm": (LSTMStudent, LSTMConfig), "tcn": (TCNStudent, TCNConfig), "mlp": (MLPStudent, MLPConfig)}
LSTM_BURN_IN_STEPS = 60
"""6 s, the DT's context: long enough for (h, c) to forget the zero start (see the module docstring)."""
SEQUENCE_WINDOW_STEPS = 60
"""K scored steps per window for the sequence models, the DT's context_steps."""


@dataclass(frozen=True)
class TrainStudentConfig:
    kind: str = "lstm"
    """lstm | tcn | mlp"""
    steps: int = 3000
    batch_size: int = 256
    """windows per batch (DT: 256)"""
    lr: float = 1e-4
    """DT: 1e-4"""
    weight_decay: float = 1e-4
    warmup_steps: int = 200
    window_steps: int | None = None
    """K scored steps per window; None: 60 for lstm / tcn, 1 for mlp"""
    burn_in_steps: int | None = None
    """unscored steps before each window; None: tcn R - 1 (exact), lstm 60, mlp 0"""
    lstm: LSTMConfig = field(default_factory=LSTMConfig)
    tcn: TCNConfig = field(default_factory=TCNConfig)
    mlp: MLPConfig = field(default_factory=MLPConfig)
    checkpoint_every: int = 200
    seed: int = 0
    device: str = "auto"
    integral_action: dict | None = None
    """None, or the DT's integral term (training.integral.IntegralAction as a dict) in this student's step
    model: kept with the checkpoint, so that its export flies with it; the network learns the label as
    without (a DAgger round's setting, workflows/pipeline.py)"""

    jammed_label: str = "teacher"
    """a jammed surface's own command label (training.configs.JAMMED_LABELS): the teacher's (the jam's
    position, which the anchored teacher gives), or center (0, as the DT's rounds 11-15 train it)"""

    def __post_init__(self) -> None:
        if self.kind not in MODELS:
            raise ValueError(f"kind {self.kind!r}: use one of {', '.join(MODELS)}")
        if self.jammed_label not in JAMMED_LABELS:
            raise ValueError(f"jammed_label {self.jammed_label!r} is not one of {', '.join(JAMMED_LABELS)}")
        if self.integral_action is not None:
            from training.integral import IntegralAction

            object.__setattr__(self, "integral_action", IntegralAction.from_dict(self.integral_action).as_dict())

    @property
    def model(self) -> LSTMConfig | TCNConfig | MLPConfig:
        """The configuration of the model this run trains."""
        return getattr(self, self.kind)


def build_model(kind: str, model_args: dict) -> LSTMStudent | TCNStudent | MLPStudent:
    cls, cfg_cls = MODELS[kind]
    return cls(cfg_cls(**model_args))


def window_steps(cfg: TrainStudentConfig) -> int:
    if cfg.window_steps is not None:
        return cfg.window_steps
    return 1 if cfg.kind == "mlp" else SEQUENCE_WINDOW_STEPS


def burn_in_steps(cfg: TrainStudentConfig) -> int:
    if cfg.burn_in_steps is not None:
        return cfg.burn_in_steps
    return {"tcn": cfg.tcn.receptive_field_steps - 1, "lstm": LSTM_BURN_IN_STEPS, "mlp": 0}[cfg.kind]


def previous_actions(executed: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """a_{t-1} per row: the action flown at the previous step of the same episode, zeros at its first."""
    prev = np.zeros_like(executed)
    prev[1:] = executed[:-1]
    prev[starts[:-1]] = 0.0
    return prev


@dataclass
class Prepared:
    feats: np.ndarray  # (N, 17) normalized
    prev_actions: np.ndarray  # (N, 4) a_{t-1} as flown
    mean: np.ndarray
    std: np.ndarray
    window_starts: np.ndarray  # valid first rows of (burn-in + K)-step windows
    at_episode_start: np.ndarray  # (len(window_starts),) bool: the window starts an episode
    burn_in: int
    window: int


def prepare(ds: Dataset, cfg: TrainStudentConfig,
            normalization: tuple[np.ndarray, np.ndarray] | None = None) -> Prepared:
    """Windows and normalized features of ``ds``; ``normalization`` (mean, std) keeps a previous run's,
    as a DAgger round does for the weights it fine-tunes (None: this dataset's own)."""
    f = features(ds.inputs.astype(np.float64))
    if normalization is None:
        mean, std = f.mean(axis=0), np.maximum(f.std(axis=0), 1e-3)
    else:
        mean, std = (np.asarray(a, dtype=np.float64) for a in normalization)
    burn, k = burn_in_steps(cfg), window_steps(cfg)
    n = burn + k
    ws = [np.arange(a, b - n + 1) for a, b in zip(ds.starts[:-1], ds.starts[1:], strict=True) if b - a >= n]
    if not ws:
        raise ValueError(f"no episode in the dataset is as long as burn-in + window ({n} steps)")
    starts = np.concatenate(ws)
    return Prepared(((f - mean) / std).astype(np.float32), previous_actions(ds.executed, ds.starts),
                    mean.astype(np.float32), std.astype(np.float32), starts, np.isin(starts, ds.starts[:-1]),
                    burn, k)


def _resumable(config: dict) -> dict:
    """What must match to resume: everything but the step budget, where it runs, other kinds' sizes."""
    return resumable(config, set(MODELS) - {config["kind"]})


def _batch(p: Prepared, labels: np.ndarray, rng: np.random.Generator, bsz: int, device: str):
    pick = rng.integers(len(p.window_starts), size=bsz)
    idx = p.window_starts[pick][:, None] + np.arange(p.burn_in + p.window)[None, :]  # (B, burn-in + K)
    scored = (np.arange(p.burn_in + p.window) >= p.burn_in)[None, :] | p.at_episode_start[pick][:, None]
    t = lambda a: torch.from_numpy(a[idx]).to(device)  # noqa: E731
    return t(p.feats), t(p.prev_actions), t(labels), torch.from_numpy(scored).to(device)


def train(dataset_dir: str | Path | list, out_dir: str | Path, cfg: TrainStudentConfig, log=print,
          init_checkpoint: str | Path | None = None) -> dict:
    """``dataset_dir``: one dataset folder, or several aggregated (training.dataset.load_datasets), for
    example the DT's expert data and its DAgger rounds, so a baseline learns from the same data.

    ``init_checkpoint``: start from that run's weights and normalization (a DAgger round fine-tuning
    the previous round's student); its optimizer is not carried over. When ``out_dir`` already holds a
    checkpoint, that one resumes, with the initial run's normalization still."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    device = resolve_device(cfg.device)
    ds = load_datasets(dataset_dir)
    init = None
    if init_checkpoint is not None:
        init = torch.load(init_checkpoint, map_location=device, weights_only=False)
        if init["kind"] != cfg.kind:
            raise ValueError(f"{init_checkpoint}: a {init['kind']} checkpoint cannot start a {cfg.kind} run")
    p = prepare(ds, cfg, None if init is None else (init["obs_mean"], init["obs_std"]))
    labels = training_labels(ds, cfg.jammed_label)
    ckpt_path = out / "checkpoint.pt"
    cfg_dict = json.loads(json.dumps(asdict(cfg)))

    torch.manual_seed(cfg.seed)
    model = build_model(cfg.kind, asdict(cfg.model)).to(device)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    step = 0
    rng = np.random.default_rng(cfg.seed)
    ck = load_for_resume(ckpt_path, device, ds.sha256, cfg_dict, key=_resumable,
                         defaults=json.loads(json.dumps(asdict(TrainStudentConfig(kind=cfg.kind)))))
    if ck is None and init is not None:
        model.load_state_dict(init["model"])
        log(f"initialized from {init_checkpoint} (step {init['step']})")
    if ck is not None:
        model.load_state_dict(ck["model"])
        opt.load_state_dict(ck["optimizer"])
        step = ck["step"]
        rng.bit_generator.state = ck["rng"]
        log(f"resumed from {ckpt_path} at step {step}")

    def save(step: int) -> None:
        ck = {"model": model.state_dict(), "optimizer": opt.state_dict(), "step": step, "kind": cfg.kind,
              "model_args": asdict(cfg.model), "config": cfg_dict, "dataset_sha256": ds.sha256,
              "dataset_dir": [str(d) for d in dataset_dir] if isinstance(dataset_dir, list) else str(dataset_dir),
              "init_checkpoint": str(init_checkpoint) if init_checkpoint else None,
              "obs_mean": p.mean, "obs_std": p.std,
              "burn_in_steps": p.burn_in, "window_steps": p.window, "rng": rng.bit_generator.state}
        save_checkpoint(ck, ckpt_path)

    log(f"{cfg.kind}: {model.num_parameters()} parameters, windows {p.burn_in} + {p.window} steps, "
        f"{len(p.window_starts)} window starts")

    def loss_fn() -> tuple[torch.Tensor, dict]:
        obs, prev, label, scored = _batch(p, labels, rng, cfg.batch_size, device)
        pred = model(obs, prev)  # (B, burn-in + K, 4)
        err = ((pred - label) ** 2).mean(dim=-1)  # (B, burn-in + K)
        loss = (err * scored).sum() / scored.sum()
        return loss, {"loss_bc": loss.detach()}

    stats = optimize(model, opt, lr=cfg.lr, warmup_steps=cfg.warmup_steps, start=step, steps=cfg.steps,
                     checkpoint_every=cfg.checkpoint_every, loss_fn=loss_fn, save=save, log=log)
    return {"checkpoint": str(ckpt_path), "kind": cfg.kind, "dataset_sha256": ds.sha256,
            "parameters": model.num_parameters(), **stats}


def load_checkpoint_model(out_dir: str | Path) -> tuple[LSTMStudent | TCNStudent | MLPStudent, dict]:
    """The checkpoint's model (eval mode, CPU) and the checkpoint itself."""
    ck = torch.load(Path(out_dir) / "checkpoint.pt", map_location="cpu", weights_only=False)
    model = build_model(ck["kind"], ck["model_args"])
    model.load_state_dict(ck["model"])
    return model.eval(), ck


def export(out_dir: str | Path, onnx_path: str | Path, controller_id: str | None = None,
           integral_action: dict | None = None, envelope: dict | None = None) -> dict:
    """Export the checkpoint's student as the ONNX step model (verified against its step); returns provenance.
    integral_action: the DT's integral term (training.integral.IntegralAction as a dict) added in the
    step model, the network unchanged, in place of the checkpoint's own (TrainStudentConfig.integral_action).
    envelope: the angle-of-attack and bank limiters (training.envelope.Envelope as a dict) on the flown command."""
    from training.envelope import Envelope
    from training.export_students import export_student_step_model
    from training.integral import IntegralAction

    model, ck = load_checkpoint_model(out_dir)
    cid = controller_id or ck["kind"]
    prov = {"controller_id": cid, "kind": ck["kind"], "training_step": ck["step"],
            "dataset_sha256": ck["dataset_sha256"], "config": ck["config"], "parameters": model.num_parameters()}
    integral_action = integral_action if integral_action is not None else ck["config"].get("integral_action")
    ia = None if integral_action is None else IntegralAction.from_dict(integral_action)
    export_student_step_model(model, onnx_path, ck["obs_mean"], ck["obs_std"], prov, controller_id=cid,
                              integral_action=ia,
                              envelope=None if envelope is None else Envelope.from_dict(envelope))
    return prov


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="train an LSTM / TCN / MLP student (the paper's baselines)")
    ap.add_argument("--kind", required=True, choices=sorted(MODELS))
    ap.add_argument("--dataset", required=True, nargs="+", help="dataset folder(s); several are aggregated")
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int, default=TrainStudentConfig.steps)
    ap.add_argument("--batch-size", type=int, default=TrainStudentConfig.batch_size)
    ap.add_argument("--lr", type=float, default=TrainStudentConfig.lr)
    ap.add_argument("--window-steps", type=int, help="scored steps per window (default: 60, mlp 1)")
    ap.add_argument("--burn-in-steps", type=int, help="unscored steps per window (default: tcn R - 1, lstm 60)")
    ap.add_argument("--device", default="auto")
    ap.add_argument("--export", help="write the ONNX step model here after training")
    a = ap.parse_args(argv)
    cfg = TrainStudentConfig(kind=a.kind, steps=a.steps, batch_size=a.batch_size, lr=a.lr,
                             window_steps=a.window_steps, burn_in_steps=a.burn_in_steps, device=a.device)
    res = train(a.dataset if len(a.dataset) > 1 else a.dataset[0], a.out, cfg)
    if a.export:
        res["export"] = export(a.out, a.export)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["TrainStudentConfig", "build_model", "burn_in_steps", "export", "load_checkpoint_model", "prepare",
           "previous_actions", "train"]
