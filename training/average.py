"""Weight averages of checkpoints of one training run (a "model soup" of its DAgger rounds).

Rounds that fine-tune the same first training stay close in weight space, so the average of two of
them is a network in its own right, somewhere between what each learned: round 15 of
train_dt_aux.yaml flies the matrix best, a later round with a new fault kind flies that fault, and a
mixture of the two can keep most of both. The pipeline's gate flies such averages as further
candidates (workflows.pipeline.DaggerStage.validation_averages), so an average ships only where it
beats the rounds themselves on the validation cases.
"""

from __future__ import annotations

import io
import math
from pathlib import Path

from training.provenance import atomic_write_bytes

SAME_KEYS = ("model_args", "obs_mean", "obs_std", "target_rtg", "aux_mean", "aux_std")
"""checkpoint entries that must agree between the averaged checkpoints (the network's shape and the
normalization its inputs and outputs go through); the rest is taken from the last checkpoint"""


def _same(a, b) -> bool:
    import numpy as np

    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):
        return a == b


def check_average(n: int, weights: list[float]) -> None:
    """ValueError unless ``weights`` are one per each of ``n`` >= 2 checkpoints, positive and summing to 1."""
    if n < 2 or n != len(weights):
        raise ValueError(f"average of {n} checkpoints with {len(weights)} weights: needs 2 or more, one weight each")
    if not all(isinstance(w, int | float) and math.isfinite(w) and w > 0 for w in weights) \
            or abs(sum(weights) - 1.0) > 1e-6:
        raise ValueError(f"average weights {list(weights)!r} must be positive and sum to 1")


def average_checkpoints(paths: list[Path], weights: list[float], out: Path) -> Path:
    """Write to ``out`` the last checkpoint of ``paths`` with its networks' floating-point weights
    (``model``, and the Lyapunov networks' where there are some) replaced by the ``weights``-weighted mean
    of all of them. ValueError names the file and the entry where the checkpoints cannot be averaged
    (different shapes or normalization, weights not positive or not summing to 1)."""
    import torch

    check_average(len(paths), weights)
    ckpts = [torch.load(p, map_location="cpu", weights_only=False) for p in paths]
    last = ckpts[-1]
    for p, c in zip(paths, ckpts, strict=True):
        for key in SAME_KEYS:
            if not _same(c.get(key), last.get(key)):
                raise ValueError(f"{p}: checkpoint entry {key!r} differs from {paths[-1]}'s; only checkpoints of "
                                 "one run (the same network and normalization) can be averaged")

    def mean(states: list[dict], where: str) -> dict:
        out_state = {}
        for name, t in states[-1].items():
            for p, s in zip(paths, states, strict=True):
                if name not in s or s[name].shape != t.shape:
                    raise ValueError(f"{p}: {where} tensor {name!r} is missing or has another shape")
            out_state[name] = (sum(w * s[name].double() for w, s in zip(weights, states, strict=True)).to(t.dtype)
                               if t.is_floating_point() else t.clone())
        return out_state

    avg = dict(last)
    avg["model"] = mean([c["model"] for c in ckpts], "model")
    if isinstance(last.get("lyapunov"), dict):
        avg["lyapunov"] = {k: (mean([c["lyapunov"][k] for c in ckpts], f"lyapunov.{k}") if isinstance(v, dict) else v)
                           for k, v in last["lyapunov"].items()}
    avg["averaged_from"] = [{"checkpoint": str(p), "weight": float(w)} for p, w in zip(paths, weights, strict=True)]
    buf = io.BytesIO()
    torch.save(avg, buf)
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(out, buf.getvalue())
    return out
