"""The optimisation loop every trainer shares (training/train_dt.py, training/train_student.py):
linear learning-rate warm-up, gradient clipping at norm 1, a JSON log line every 50 steps and a
checkpoint every ``checkpoint_every`` steps and at the end."""

from __future__ import annotations

import json
import time
from collections.abc import Callable

import torch

LOG_EVERY = 50


def optimize(model: torch.nn.Module, opt: torch.optim.Optimizer, *, lr: float, warmup_steps: int, start: int,
             steps: int, checkpoint_every: int, loss_fn: Callable[[], tuple[torch.Tensor, dict]],
             save: Callable[[int], None], log: Callable[[str], None]) -> dict:
    """Step ``opt`` from step ``start`` to ``steps``. ``loss_fn()`` draws a batch and returns the loss
    to minimize and the scalars to log; ``save(step)`` writes the checkpoint. Returns the last log
    line's stats (empty when no step ran: a run resumed at its budget)."""
    t0 = time.perf_counter()
    stats: dict = {}
    step = start
    model.train()
    while step < steps:
        rate = lr * min(1.0, (step + 1) / max(1, warmup_steps))
        for group in opt.param_groups:
            group["lr"] = rate
        loss, scalars = loss_fn()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        step += 1
        if step % LOG_EVERY == 0 or step == steps:
            stats = {"step": step, **{k: float(v) for k, v in scalars.items()}, "lr": rate,
                     "s_per_step": (time.perf_counter() - t0) / LOG_EVERY}
            t0 = time.perf_counter()
            log(json.dumps(stats))
        if step % checkpoint_every == 0:
            save(step)
    save(step)
    return stats
