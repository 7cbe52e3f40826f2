"""Train the Decision Transformer student (with or without the neural Lyapunov term) and export it.

Set-up (data, normalization, return-to-go, Lyapunov function) is apart from the training loop.

Return-to-go: the paper's task continues past any episode, so R_t is the *mean reward over the
next H steps* (H = 50, 5 s; fewer at an episode's end), bounded in [-1, 0] and meaningful at any
time of a flight of any length. At run time R_t is a constant: the ``target_rtg_quantile`` of the
dataset's R_t, asking for expert-level flight.

Training windows match the FMU's step model exactly: with a key/value cache of W - 1 = 179 tokens
per layer, the action at step t depends on tokens up to n_layer * 179 back (each layer's cached keys
saw 179 tokens of the layer below). A window is therefore ``burn_in + K`` steps long and only the
last K steps are scored; their predictions equal what the step model computes in flight. A quarter
of each batch opens at an episode's first step and is scored throughout, so the short context of
a flight's first seconds is trained too (and is exact: nothing precedes it).

Checkpoints rebuild themselves (weights, optimizer, step, model arguments, resolved config, dataset
sha256, normalization, Lyapunov nets): ``train`` resumes from ``OUT/checkpoint.pt`` when it exists and
refuses one made from another dataset or configuration. Runs on a GPU unchanged (``device``).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch

from plant.observation import features
from plant.parameters import PARAMETER_NAMES
from plant.sim import ACTION_HIGH, ACTION_LOW
from training.checkpoint import load_for_resume, save_checkpoint
from training.configs import COMMANDS, JAMMED_LABELS, LYAPUNOV_REFERENCES, TrainDTConfig
from training.dataset import Dataset, load_datasets, training_labels
from training.dt import DecisionTransformer, DTConfig
from training.loop import WeightAverage, optimize
from training.lyapunov import LyapunovConfig, LyapunovNet, OneStepModel, export_lyapunov_onnx, train_lyapunov


def policy_weights(ck: dict) -> dict:
    """The weights a checkpoint's student flies with: the moving average when the run kept one."""
    ema = ck.get("ema")
    return ema["state"] if ema else ck["model"]


def resolve_device(name: str) -> str:
    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    return name


def returns_to_go(rewards: np.ndarray, starts: np.ndarray, horizon: int) -> np.ndarray:
    """Mean reward over the next ``horizon`` steps within each episode (fewer at its end)."""
    out = np.empty(len(rewards), dtype=np.float32)
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        c = np.concatenate([[0.0], np.cumsum(rewards[a:b], dtype=np.float64)])
        idx = np.arange(b - a)
        end = np.minimum(idx + horizon, b - a)
        out[a:b] = (c[end] - c[idx]) / (end - idx)
    return out


@dataclass
class Prepared:
    feats: np.ndarray  # (N, 17) normalized
    mean: np.ndarray
    std: np.ndarray
    rtg: np.ndarray  # (N,)
    target_rtg: float
    window_starts: np.ndarray  # valid first rows of (burn-in + K)-step windows
    burn_in: int
    episode_starts: np.ndarray  # first rows of all episodes (start windows)
    episode_lengths: np.ndarray  # their lengths: a start window longer than its episode is scored to its end
    action_weights: np.ndarray  # (4,) per-command loss weights, mean 1
    window_p: np.ndarray | None = None  # sampling probabilities of window_starts (None: uniform)
    jam_window_starts: np.ndarray | None = None  # window starts whose last step is jammed
    label_weights: np.ndarray | None = None  # (N, 4) per-step label weights (None: all 1)
    labels: np.ndarray | None = None  # (N, 4) the labels trained on (None: the dataset's, the teacher's)
    aux_targets: np.ndarray | None = None  # (N, P) standardized parameter vectors (TrainDTConfig.aux_weight)
    aux_mean: np.ndarray | None = None  # (P,) their normalization, kept by every fine-tuning round
    aux_std: np.ndarray | None = None
    aux_weights: np.ndarray | None = None  # (P,) per-parameter weights of the auxiliary loss (None: all 1)


def prepare(ds: Dataset, cfg: TrainDTConfig, normalization: tuple[np.ndarray, np.ndarray, float] | None = None,
            aux_normalization: tuple[np.ndarray, np.ndarray] | None = None) -> Prepared:
    """Normalized features, return-to-go and window tables; ``normalization`` = (mean, std, target_rtg)
    of the run being fine-tuned (DAgger rounds keep the first round's, so the weights stay valid).
    With ``cfg.aux_weight`` > 0, the auxiliary targets: the dataset's parameter vectors
    (``Dataset.privileged``) standardized by ``aux_normalization`` = (mean, std) of the run being
    fine-tuned, or by this dataset's own (a constant parameter's spread floored at 1)."""
    f = features(ds.inputs.astype(np.float64))
    if normalization is None:
        mean, std = f.mean(axis=0), np.maximum(f.std(axis=0), 1e-3)
    else:
        mean, std = (np.asarray(a, dtype=np.float64) for a in normalization[:2])
    rtg = returns_to_go(ds.rewards, ds.starts, cfg.rtg_horizon)
    target = float(np.quantile(rtg, cfg.target_rtg_quantile)) if normalization is None else float(normalization[2])
    burn = burn_in_steps(cfg)
    n = burn + cfg.model.context_steps
    bounds = list(zip(ds.starts[:-1], ds.starts[1:], strict=True))
    ws = [np.arange(a, b - n + 1) for a, b in bounds if b - a >= n]
    if not ws:
        raise ValueError(f"no episode in the dataset is as long as burn-in + context ({n} steps)")
    window_starts = np.concatenate(ws)
    window_p = None
    if cfg.balance_parts and len(ds.part_offsets) > 2:
        part = np.searchsorted(ds.part_offsets, window_starts, side="right") - 1
        count = np.bincount(part, minlength=len(ds.part_offsets) - 1).astype(np.float64)
        window_p = 1.0 / count[part]
        window_p /= window_p.sum()
    if cfg.late_parts < 0 or not (np.isfinite(cfg.late_part_weight) and cfg.late_part_weight > 0.0):
        raise ValueError(f"late_parts {cfg.late_parts!r} must be >= 0 and late_part_weight "
                         f"{cfg.late_part_weight!r} > 0")
    if cfg.late_parts > 0 and cfg.late_part_weight != 1.0:
        n_parts = len(ds.part_offsets) - 1
        if cfg.late_parts > n_parts:
            raise ValueError(f"late_parts {cfg.late_parts} is more than the dataset's {n_parts} parts")
        part = np.searchsorted(ds.part_offsets, window_starts, side="right") - 1
        base = np.full(len(window_starts), 1.0 / len(window_starts)) if window_p is None else window_p
        window_p = base * np.where(part >= n_parts - cfg.late_parts, cfg.late_part_weight, 1.0)
        window_p /= window_p.sum()
    if cfg.start_windows == "all":
        first_rows, first_len = ds.starts[:-1].copy(), np.diff(ds.starts)
    elif cfg.start_windows == "long":
        keep = np.diff(ds.starts) >= n
        first_rows, first_len = ds.starts[:-1][keep], np.full(int(keep.sum()), n)
    else:
        raise ValueError(f"start_windows {cfg.start_windows!r} is not all or long")
    if cfg.lyapunov_reference not in LYAPUNOV_REFERENCES:
        raise ValueError(f"lyapunov_reference {cfg.lyapunov_reference!r} is not one of "
                         f"{', '.join(LYAPUNOV_REFERENCES)}")
    if cfg.jammed_label not in JAMMED_LABELS:
        raise ValueError(f"jammed_label {cfg.jammed_label!r} is not one of {', '.join(JAMMED_LABELS)}")
    labels = training_labels(ds, cfg.jammed_label) if cfg.jammed_label == "center" else None
    if cfg.action_weighting == "inverse_variance":
        w = 1.0 / np.maximum((ds.labels if labels is None else labels).astype(np.float64).var(axis=0), 1e-6)
        w = w / w.mean()
    elif cfg.action_weighting == "uniform":
        w = np.ones(4)
    else:
        raise ValueError(f"action_weighting {cfg.action_weighting!r} is not inverse_variance or uniform")
    if cfg.kept_commands:  # the kept commands' anchor at kept_command_weight times their weight
        w = np.where([c in cfg.kept_commands for c in COMMANDS], w * cfg.kept_command_weight, w)
    if not 0.0 <= cfg.jam_window_fraction <= 1.0:
        raise ValueError(f"jam_window_fraction {cfg.jam_window_fraction!r} is not in [0, 1]")
    jam_starts = None
    if cfg.jam_window_fraction > 0:
        jam_starts = window_starts[ds.jammed[window_starts + n - 1]]
        if len(jam_starts) == 0:
            raise ValueError("jam_window_fraction > 0, but no window of the dataset ends with a jammed surface")
    if not 0.0 <= cfg.jammed_label_weight <= 1.0:
        raise ValueError(f"jammed_label_weight {cfg.jammed_label_weight!r} is not in [0, 1]")
    label_weights = None
    per_channel = np.array([cfg.jammed_label_weights.get(c, cfg.jammed_label_weight) for c in COMMANDS],
                           dtype=np.float32)
    if (per_channel != 1.0).any():
        label_weights = np.where(ds.jammed_channels, per_channel, np.float32(1.0))
    aux = aux_mean = aux_std = None
    if cfg.aux_weight > 0:
        if ds.privileged is None:
            raise ValueError("aux_weight > 0, but the dataset was loaded without its parameter vectors "
                             "(training.dataset.load_datasets(..., privileged=True))")
        if aux_normalization is None:
            pv = ds.privileged.astype(np.float64)
            aux_mean, aux_std = pv.mean(axis=0), pv.std(axis=0)
            aux_std = np.where(aux_std > 1e-6, aux_std, 1.0)
        else:
            aux_mean, aux_std = (np.asarray(a, dtype=np.float64) for a in aux_normalization)
        if aux_mean.shape != (ds.privileged.shape[1],):
            raise ValueError(f"auxiliary normalization has {aux_mean.shape[0]} parameters, the dataset "
                             f"{ds.privileged.shape[1]}")
        aux = ((ds.privileged - aux_mean) / aux_std).astype(np.float32)
        aux_mean, aux_std = aux_mean.astype(np.float32), aux_std.astype(np.float32)
    aux_w = None
    if cfg.aux_parameter_weights and aux is not None:  # PRIV_COLS is PARAMETER_NAMES in order
        aux_w = np.array([cfg.aux_parameter_weights.get(n, 1.0) for n in PARAMETER_NAMES], dtype=np.float32)
    return Prepared(((f - mean) / std).astype(np.float32), mean.astype(np.float32), std.astype(np.float32), rtg,
                    target, window_starts, burn, first_rows, first_len, w.astype(np.float32), window_p, jam_starts,
                    label_weights, labels, aux, aux_mean, aux_std, aux_w)


def decrease_hinge(V, g, s0: torch.Tensor, action: torch.Tensor, label: torch.Tensor, margin: float,
                   reference: str = "none") -> torch.Tensor:
    """The Lyapunov decrease hinge per row (TrainDTConfig.lyapunov_reference): with ``none`` the paper's
    relu(V(g(s0, action)) - V(s0) + margin); with ``label`` the requirement is the larger of V(s0) - margin
    and what the label reaches, V(g(s0, label)) (no gradient through it), so the hinge is zero at the label
    where the label cannot decrease V by the margin."""
    s1 = g(s0, action)
    if reference == "label":
        with torch.no_grad():
            required = torch.maximum(V(s0) - margin, V(g(s0, label)))
        return torch.relu(V(s1) - required)
    return torch.relu(V(s1) - V(s0) + margin)  # term for term as the recipes before the reference trained it


def burn_in_steps(cfg: TrainDTConfig) -> int:
    if cfg.burn_in_steps is not None:
        return cfg.burn_in_steps
    m = cfg.model
    return -(-m.n_layer * (3 * m.context_steps - 1) // 3)


def _batch(p: Prepared, ds: Dataset, rng: np.random.Generator, bsz: int, k: int, device: str,
           start_fraction: float, burn_in_weight: float = 0.0, jam_fraction: float = 0.0, with_aux: bool = False):
    """A batch of windows: (rtg, features, flown commands, labels, Lyapunov states, scored-step
    weights, label weights or None), and with ``with_aux`` the auxiliary targets after them."""
    n_first = int(round(start_fraction * bsz))
    first = rng.choice(len(p.episode_starts), size=n_first)
    n_jam = int(round(jam_fraction * (bsz - n_first))) if p.jam_window_starts is not None else 0
    mid = [rng.choice(p.window_starts, size=bsz - n_first - n_jam, p=p.window_p)]
    if n_jam:
        mid.append(rng.choice(p.jam_window_starts, size=n_jam))
    s = np.concatenate([p.episode_starts[first], *mid])
    n = p.burn_in + k
    steps = np.arange(n)[None, :]
    scored = np.full((bsz, n), burn_in_weight, dtype=np.float32)
    scored[:, p.burn_in:] = 1.0
    # a window opening a flight is exact from its first step; past the end of a short (crashed)
    # flight it repeats the last row, unscored and unseen by the scored steps (causal)
    length = np.full(bsz, n)
    length[:n_first] = np.minimum(p.episode_lengths[first], n)
    scored[:n_first] = (steps < length[:n_first, None]).astype(np.float32)
    idx = s[:, None] + np.minimum(steps, length[:, None] - 1)  # (B, burn-in + K)
    t = lambda a: torch.from_numpy(a[idx]).to(device)  # noqa: E731
    out = (t(p.rtg)[..., None], t(p.feats), t(ds.executed), t(ds.labels if p.labels is None else p.labels), t(ds.lyap),
           torch.from_numpy(scored).to(device), None if p.label_weights is None else t(p.label_weights))
    return (*out, t(p.aux_targets)) if with_aux else out


def train(dataset_dir: str | Path | list, out_dir: str | Path, cfg: TrainDTConfig, log=print,
          init_checkpoint: str | Path | None = None) -> dict:
    """Train (or resume) into ``out_dir``; ``dataset_dir`` may list several folders (aggregated).

    ``init_checkpoint``: start from that run's weights, normalization, target return-to-go and
    Lyapunov nets (a DAgger round fine-tuning the previous round's student); its optimizer is not
    carried over. When ``out_dir`` already holds a checkpoint, that one resumes, with the initial
    run's normalization and target return-to-go still.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    device = resolve_device(cfg.device)
    ds = load_datasets(dataset_dir, privileged=cfg.aux_weight > 0)
    ckpt_path = out / "checkpoint.pt"
    init = None
    if init_checkpoint is not None:
        init = torch.load(init_checkpoint, map_location=device, weights_only=False)
    # a fine-tuning run keeps its initial run's normalization, also when it resumes (its weights were
    # trained with it); a first run computes its own from its dataset, the same again on resume
    aux_norm = None if init is None or init.get("aux_mean") is None else (init["aux_mean"], init["aux_std"])
    p = prepare(ds, cfg, None if init is None else (init["obs_mean"], init["obs_std"], init["target_rtg"]), aux_norm)
    cfg_dict = json.loads(json.dumps(asdict(cfg)))

    torch.manual_seed(cfg.seed)
    model_cfg = replace(cfg.model, aux_outputs=len(p.aux_mean)) if cfg.aux_weight > 0 else cfg.model
    model = DecisionTransformer(model_cfg).to(device)
    model.set_normalization(p.mean, p.std)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    V = g = None
    step = 0
    average = None
    rng = np.random.default_rng(cfg.seed)
    ck = load_for_resume(ckpt_path, device, ds.sha256, cfg_dict,
                         defaults=json.loads(json.dumps(asdict(TrainDTConfig()))))
    if ck is None and init is not None:
        model.load_state_dict(model.widen(policy_weights(init)))
        log(f"initialized from {init_checkpoint} (step {init['step']})")
    if ck is not None:
        if init is not None and (not np.array_equal(ck["obs_mean"], p.mean) or not np.array_equal(ck["obs_std"], p.std)
                                 or ck["target_rtg"] != p.target_rtg):
            log(f"{ckpt_path}: normalization differed from its initial run's ({init_checkpoint}); "
                "restored: a resumed run keeps its initial run's normalization")
        model.load_state_dict(ck["model"])
        opt.load_state_dict(ck["optimizer"])
        step = ck["step"]
        if cfg.ema_decay > 0 and ck.get("ema"):
            average = WeightAverage(model, cfg.ema_decay, ck["ema"]["state"], ck["ema"]["updates"])
        rng.bit_generator.state = ck["rng"]
        log(f"resumed from {ckpt_path} at step {step}")
    restored = ck if ck is not None else init  # V and g come with the run this one continues, if any
    if restored is not None and restored.get("lyapunov"):
        V, g = LyapunovNet().to(device), OneStepModel().to(device)
        V.load_state_dict(restored["lyapunov"]["V"])
        g.load_state_dict(restored["lyapunov"]["g"])
    anchor = keep = None
    if cfg.kept_commands:  # the initial network, frozen: its commands are the kept commands' labels
        if init is None:
            raise ValueError(f"kept_commands {list(cfg.kept_commands)!r} keep the initial network's commands; "
                             "the run needs an init_checkpoint")
        anchor = DecisionTransformer(model_cfg).to(device)
        anchor.set_normalization(p.mean, p.std)
        anchor.load_state_dict(model.widen(policy_weights(init)))
        anchor.eval().requires_grad_(False)
        keep = torch.tensor([c in cfg.kept_commands for c in COMMANDS], device=device)
        log(f"kept commands (the initial network's): {', '.join(cfg.kept_commands)}")
    if cfg.ema_decay > 0 and average is None:
        average = WeightAverage(model, cfg.ema_decay)
    if cfg.lyapunov_gamma > 0 and V is None:
        V, g, _ = train_lyapunov(ds.lyap, ds.executed, ds.starts, cfg.lyapunov, device, log)
    if V is not None:
        for net in (V, g):
            net.requires_grad_(False)

    def save(step: int) -> None:
        ck = {"model": model.state_dict(), "optimizer": opt.state_dict(), "step": step,
              "model_args": asdict(model.config), "config": cfg_dict, "dataset_sha256": ds.sha256,
              "dataset_dir": [str(d) for d in dataset_dir] if isinstance(dataset_dir, list) else str(dataset_dir),
              "init_checkpoint": str(init_checkpoint) if init_checkpoint else None,
              "obs_mean": p.mean, "obs_std": p.std, "target_rtg": p.target_rtg,
              "aux_mean": p.aux_mean, "aux_std": p.aux_std,
              "rng": rng.bit_generator.state,
              "lyapunov": {"V": V.state_dict(), "g": g.state_dict()} if V is not None else None}
        if average is not None:
            ck["ema"] = {"state": average.state, "updates": average.updates, "decay": average.decay}
        save_checkpoint(ck, ckpt_path)

    k = cfg.model.context_steps
    aw = torch.from_numpy(p.action_weights).to(device)
    log(f"action loss weights {p.action_weights.round(3).tolist()}")
    auxw = None if p.aux_weights is None else torch.from_numpy(p.aux_weights).to(device)
    if p.aux_weights is not None:
        log("auxiliary loss weights " + ", ".join(f"{n} {w:g}" for n, w in cfg.aux_parameter_weights.items()))

    def arithmetic():  # the forward passes' (TrainDTConfig.precision); float32 when disabled
        return torch.autocast(device_type=torch.device(device).type, dtype=torch.bfloat16,
                              enabled=cfg.precision == "bf16")

    lo, hi = (torch.as_tensor(x, dtype=torch.float32, device=device) for x in (ACTION_LOW, ACTION_HIGH))

    def own_history(rtg, obs, act, label, label_w):  # TrainDTConfig.self_history
        chosen = torch.from_numpy(rng.random(act.shape[0]) < cfg.self_history).to(device)  # (B,)
        with torch.no_grad(), arithmetic():
            flown = model(rtg, obs, act, clip=True).float()  # (B, T, 4) from the recorded history
        err = flown - label
        if label_w is not None:  # an untaught command (a stuck aileron) has no error to carry
            err = torch.where(label_w > 0, err, torch.zeros_like(err))
        own = torch.minimum(torch.maximum(act + err, lo), hi)
        return torch.where(chosen[:, None, None], own, act)

    def loss_fn() -> tuple[torch.Tensor, dict]:
        rtg, obs, act, label, lyap, scored, label_w, *aux_t = _batch(
            p, ds, rng, cfg.batch_size, k, device, cfg.start_fraction, cfg.burn_in_weight, cfg.jam_window_fraction,
            with_aux=cfg.aux_weight > 0)
        if cfg.self_history > 0:
            act = own_history(rtg, obs, act, label, label_w)
        keep_tokens = None  # TrainDTConfig.history_dropout: (B, T), False where a command token is dropped
        if cfg.history_dropout > 0:
            keep_tokens = torch.from_numpy(rng.random(act.shape[:2]) >= cfg.history_dropout).to(device)
        # (B, burn-in + K, 4); only the scored (exact) positions count. Unclipped: with a command margin
        # a label at a stop is a finite pre-activation, and a prediction past it is pulled back
        with arithmetic():
            pred, *aux_pred = (model(rtg, obs, act, clip=False, aux=True, action_keep=keep_tokens) if aux_t
                               else (model(rtg, obs, act, clip=False, action_keep=keep_tokens),))
        pred, aux_pred = pred.float(), [x.float() for x in aux_pred]
        if anchor is not None:
            with torch.no_grad(), arithmetic():
                kept = anchor(rtg, obs, act, clip=False)
            label = torch.where(keep, kept.float(), label)
            if label_w is not None:  # a kept command keeps the initial network's also while jammed
                label_w = torch.where(keep, torch.ones_like(label_w), label_w)
        w = scored / scored.sum()
        sq = (pred - label) ** 2 if label_w is None else label_w * (pred - label) ** 2
        loss_dt = torch.sum(w * torch.mean(aw * sq, dim=-1))
        loss = loss_dt
        extra = {}
        if aux_t:
            sq_aux = (aux_pred[0] - aux_t[0]) ** 2
            loss_aux = torch.sum(w * torch.mean(sq_aux if auxw is None else auxw * sq_aux, dim=-1))
            loss = loss + cfg.aux_weight * loss_aux
            extra["loss_aux"] = loss_aux.detach()
        loss_lyap = torch.zeros(())
        if V is not None and cfg.lyapunov_gamma > 0:
            hinge = decrease_hinge(V, g, lyap.reshape(-1, 7), pred.reshape(-1, 4), label.reshape(-1, 4),
                                   cfg.lyapunov_margin, cfg.lyapunov_reference)
            loss_lyap = torch.sum(w.reshape(-1) * hinge)
            loss = loss + cfg.lyapunov_gamma * loss_lyap
        return loss, {"loss_dt": loss_dt.detach(), "loss_lyapunov": loss_lyap.detach(), **extra}

    stats = optimize(model, opt, lr=cfg.lr, warmup_steps=cfg.warmup_steps, start=step, steps=cfg.steps,
                     checkpoint_every=cfg.checkpoint_every, loss_fn=loss_fn, save=save, log=log,
                     schedule=cfg.lr_schedule, min_ratio=cfg.lr_min_ratio, average=average)
    return {"checkpoint": str(ckpt_path), "dataset_sha256": ds.sha256, "target_rtg": p.target_rtg, **stats}


def export(out_dir: str | Path, onnx_path: str | Path, lyapunov_onnx: str | Path | None = None,
           controller_id: str = "dt", attention_onnx: str | Path | None = None,
           integral_action: dict | None = None, envelope: dict | None = None) -> dict:
    """Export the checkpoint's DT as the ONNX step model (and V as ONNX); returns provenance.

    attention_onnx: also write the attention probe there (training/attention.py; by convention
    ``dt_attention.onnx`` next to the step model), for the campaign report's attention maps.
    integral_action: the step model's integral term (DTConfig.integral_action) in place of the
    checkpoint's: a DAgger round that adds it flies the previous round's student with it.
    envelope: the angle-of-attack and bank limiters on the step model's flown command
    (training.envelope.Envelope as a dict; the pipeline's ``export.envelope``).
    """
    from dataclasses import replace

    from training.attention import export_dt_attention_onnx
    from training.dt_graph import DTGraphInputs
    from training.envelope import Envelope
    from training.export import export_dt_step_model

    ck = torch.load(Path(out_dir) / "checkpoint.pt", map_location="cpu", weights_only=False)
    args = ck["model_args"] if integral_action is None else {**ck["model_args"], "integral_action": integral_action}
    model = DecisionTransformer(DTConfig(**args))
    model.load_state_dict(policy_weights(ck))
    model.eval()
    prov = {"controller_id": controller_id, "training_step": ck["step"], "dataset_sha256": ck["dataset_sha256"],
            "config": ck["config"], "target_rtg": ck["target_rtg"]}
    inputs = DTGraphInputs.from_module(model, ck["obs_mean"], ck["obs_std"], ck["target_rtg"], prov)
    if envelope is not None:
        inputs = replace(inputs, envelope=Envelope.from_dict(envelope))
    export_dt_step_model(model, onnx_path, inputs)
    if lyapunov_onnx and ck.get("lyapunov"):
        V = LyapunovNet()
        V.load_state_dict(ck["lyapunov"]["V"])
        export_lyapunov_onnx(V, str(lyapunov_onnx), prov)
    if attention_onnx:
        export_dt_attention_onnx(model, attention_onnx, inputs)
    return prov


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="train the Decision Transformer student")
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int, default=TrainDTConfig.steps)
    ap.add_argument("--batch-size", type=int, default=TrainDTConfig.batch_size)
    ap.add_argument("--lyapunov-gamma", type=float, default=TrainDTConfig.lyapunov_gamma)
    ap.add_argument("--lyapunov-steps", type=int, default=LyapunovConfig.steps)
    ap.add_argument("--device", default="auto")
    ap.add_argument("--context-steps", type=int, default=DTConfig.context_steps)
    ap.add_argument("--no-action-tokens", action="store_true",
                    help="a-tokens carry no command (DTConfig.action_tokens)")
    ap.add_argument("--burn-in-steps", type=int)
    ap.add_argument("--lr", type=float, default=TrainDTConfig.lr)
    ap.add_argument("--export", help="write the ONNX step model here after training")
    a = ap.parse_args(argv)
    cfg = TrainDTConfig(steps=a.steps, batch_size=a.batch_size, lr=a.lr, lyapunov_gamma=a.lyapunov_gamma,
                        lyapunov=LyapunovConfig(steps=a.lyapunov_steps), device=a.device,
                        burn_in_steps=a.burn_in_steps,
                        model=DTConfig(context_steps=a.context_steps, action_tokens=not a.no_action_tokens))
    res = train(a.dataset, a.out, cfg)
    if a.export:
        export(a.out, a.export, Path(a.export).with_name("lyapunov.onnx"))
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["TrainDTConfig", "export", "policy_weights", "prepare", "returns_to_go", "train"]
