"""The optimisation loop every trainer shares (training/train_dt.py, training/train_student.py):
linear learning-rate warm-up, then a constant or cosine-decayed rate, gradient clipping at norm 1,
an optional exponential moving average of the weights, a JSON log line every 50 steps and a
checkpoint every ``checkpoint_every`` steps and at the end.

The moving average and the cosine decay are meant to damp the noise of a short, small-batch run (the
jam recipe's seven DAgger rounds validated between -186 and -691). Measured once, as 400 more
fine-tuning steps from that recipe's round 7, they did not help (-228.3 with 11 % crashes against
the round's own -186.1), so no shipped recipe turns them on."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable

import torch

LOG_EVERY = 50
LR_SCHEDULES = ("constant", "cosine")

_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3  # glibc's mallopt parameters (malloc.h)
ALLOCATOR_KEEP_BYTES = 1 << 30
"""what glibc's allocator may keep of freed memory between optimizer steps (tune_allocator)"""


def tune_allocator() -> bool:
    """Let glibc keep the optimizer step's large temporaries instead of returning them to the kernel.

    By default glibc serves every block over its mmap threshold with a fresh mmap and unmaps it when
    freed, so each training step faults its activations in again page by page: the paper-size DT's
    step took 90,000 minor page faults a second on the 2-core VM, 15-20 % of its time in the kernel
    (benchmarks/train_step.py measures it). Raising the mmap and trim thresholds keeps the freed
    blocks in the heap for the next step. Process-wide and idempotent; False where the C library is
    not glibc (nothing changes there)."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name) if name else None
        mallopt = libc.mallopt if libc is not None else None
    except (OSError, AttributeError):
        return False
    if mallopt is None:
        return False
    return all(mallopt(p, v) == 1 for p, v in ((_M_MMAP_THRESHOLD, 1 << 30), (_M_TRIM_THRESHOLD, ALLOCATOR_KEEP_BYTES),
                                                (_M_TOP_PAD, 64 << 20)))


def learning_rate(step: int, *, lr: float, warmup_steps: int, steps: int, schedule: str = "constant",
                  min_ratio: float = 0.1) -> float:
    """Rate of optimizer step ``step`` (0-based) of a run of ``steps``: linear warm-up over
    ``warmup_steps``, then ``lr`` (constant) or a cosine from ``lr`` down to ``min_ratio * lr`` at the
    run's last step (cosine). A function of the step alone, so a resumed run continues the curve."""
    if schedule not in LR_SCHEDULES:
        raise ValueError(f"lr_schedule {schedule!r} is not one of {', '.join(LR_SCHEDULES)}")
    warm = min(1.0, (step + 1) / max(1, warmup_steps))
    if schedule == "constant":
        return lr * warm
    span = max(1, steps - 1 - warmup_steps)
    x = min(1.0, max(0.0, (step - warmup_steps) / span))
    return lr * warm * (min_ratio + (1.0 - min_ratio) * 0.5 * (1.0 + math.cos(math.pi * x)))


class WeightAverage:
    """Exponential moving average of a model's floating-point parameters and buffers. The decay of
    update n is min(decay, (1 + n) / (10 + n)), so a run of a few hundred steps is not dominated by
    its initial weights."""

    def __init__(self, model: torch.nn.Module, decay: float, state: dict | None = None, updates: int = 0):
        if not 0.0 < decay < 1.0:
            raise ValueError(f"ema_decay {decay!r} must be in (0, 1)")
        self.decay, self.updates = decay, updates
        src = state if state is not None else model.state_dict()
        self.state = {k: v.detach().clone() for k, v in src.items()}

    @torch.no_grad()
    def update(self, model: torch.nn.Module) -> None:
        d = min(self.decay, (1 + self.updates) / (10 + self.updates))
        for k, v in model.state_dict().items():
            if v.dtype.is_floating_point:
                self.state[k].mul_(d).add_(v.detach(), alpha=1.0 - d)
            else:
                self.state[k].copy_(v)
        self.updates += 1


def optimize(model: torch.nn.Module, opt: torch.optim.Optimizer, *, lr: float, warmup_steps: int, start: int,
             steps: int, checkpoint_every: int, loss_fn: Callable[[], tuple[torch.Tensor, dict]],
             save: Callable[[int], None], log: Callable[[str], None], schedule: str = "constant",
             min_ratio: float = 0.1, average: WeightAverage | None = None) -> dict:
    """Step ``opt`` from step ``start`` to ``steps``. ``loss_fn()`` draws a batch and returns the loss
    to minimize and the scalars to log; ``save(step)`` writes the checkpoint; ``average`` (if any) is
    updated after every step. Returns the last log line's stats (empty when no step ran: a run
    resumed at its budget)."""
    tune_allocator()
    t0 = time.perf_counter()
    stats: dict = {}
    step = start
    model.train()
    while step < steps:
        rate = learning_rate(step, lr=lr, warmup_steps=warmup_steps, steps=steps, schedule=schedule,
                             min_ratio=min_ratio)
        for group in opt.param_groups:
            group["lr"] = rate
        loss, scalars = loss_fn()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        if average is not None:
            average.update(model)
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
