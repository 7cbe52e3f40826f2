"""DT training throughput: optimizer steps per second of the paper-size DT on this machine.

Prints one JSON object. Reference in the same run: the same model and batch with plain 60-step
windows (no burn-in), i.e. what a trainer that ignores the step model's receptive field would pay;
the shipped trainer scores the last 60 steps of 239-step windows (see training/train_dt.py).
A second reference is the same exact windows with the whole window's attention in one chunk (every
query against every key, masked to the band: what training/dt.py computed before its chunked
banded attention). A third, in a child process: the exact windows with glibc's default allocator,
which maps and faults in the step's large temporaries afresh every step (the trainers call
training.loop.tune_allocator; the measurement here runs with it, as they do). Beside them, the exact
windows with the forward pass in bfloat16 (TrainDTConfig.precision bf16; its speed-up over float32 is
the ratio measured in the same run, the CPU's bfloat16 instructions reported beside it).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import torch

import training.dt as dt_module
from training.dt import DecisionTransformer, DTConfig
from training.loop import tune_allocator
from training.provenance import cpu_features
from training.train_dt import TrainDTConfig, burn_in_steps


def _time(model, opt, batch: int, steps_in_window: int, scored: int, reps: int,
          bf16: bool = False) -> tuple[float, float]:
    """Median seconds of an optimizer step over ``reps`` (after one warm-up) and the last loss; ``bf16``:
    the forward pass under torch.autocast to bfloat16, as TrainDTConfig(precision="bf16") trains."""
    r = torch.zeros(batch, steps_in_window, 1)
    o = torch.randn(batch, steps_in_window, 17)
    a = torch.rand(batch, steps_in_window, 4)
    y = torch.rand(batch, scored, 4)
    times = []
    for _ in range(reps + 1):
        t = time.perf_counter()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            p = model(r, o, a)[:, -scored:]
        loss = torch.mean((p.float() - y) ** 2)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        times.append(time.perf_counter() - t)
    return sorted(times[1:])[len(times[1:]) // 2], loss.item()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch-size", type=int, default=16)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--default-allocator", action="store_true",
                    help="(the child's reference) time the exact windows only, glibc's allocator untouched")
    a = ap.parse_args()
    cfg = TrainDTConfig(batch_size=a.batch_size)
    torch.manual_seed(0)
    model = DecisionTransformer(DTConfig())
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
    k, burn = cfg.model.context_steps, burn_in_steps(cfg)
    if a.default_allocator:
        t, loss = _time(model, opt, a.batch_size, burn + k, k, a.reps)
        print(json.dumps({"s_per_step": t, "last_loss": loss}))
        return
    tuned = tune_allocator()
    t_exact, loss_exact = _time(model, opt, a.batch_size, burn + k, k, a.reps)
    t_plain, _ = _time(model, opt, a.batch_size, k, k, a.reps)
    t_bf16, _ = _time(model, opt, a.batch_size, burn + k, k, a.reps, bf16=True)
    chunk, dt_module.QUERY_CHUNK_TOKENS = dt_module.QUERY_CHUNK_TOKENS, 10**9
    try:
        t_dense, _ = _time(model, opt, a.batch_size, burn + k, k, a.reps)
    finally:
        dt_module.QUERY_CHUNK_TOKENS = chunk
    child = subprocess.run([sys.executable, __file__, "--default-allocator", "--batch-size", str(a.batch_size),
                            "--reps", str(a.reps)], capture_output=True, text=True, check=True)
    ref = json.loads(child.stdout.strip().splitlines()[-1])
    t_default = ref["s_per_step"]
    print(json.dumps({
        "benchmark": "train_step", "parameters": model.num_parameters(), "batch_size": a.batch_size,
        "threads": torch.get_num_threads(), "window_steps": burn + k, "scored_steps": k,
        "s_per_step": round(t_exact, 3), "steps_per_s": round(1 / t_exact, 3),
        "reference": "same model and batch, plain 60-step windows",
        "reference_s_per_step": round(t_plain, 3), "ratio": round(t_exact / t_plain, 2),
        "query_chunk_tokens": chunk, "reference_dense_attention_s_per_step": round(t_dense, 3),
        "speedup_vs_dense_attention": round(t_dense / t_exact, 2),
        "allocator_tuned": tuned, "reference_default_allocator_s_per_step": round(t_default, 3),
        "speedup_vs_default_allocator": round(t_default / t_exact, 2),
        "same_losses_as_default_allocator": ref["last_loss"] == loss_exact,
        "bf16_s_per_step": round(t_bf16, 3), "speedup_bf16_over_fp32": round(t_exact / t_bf16, 2),
        "cpu_bf16": bool({"avx512_bf16", "amx_bf16"} & set(cpu_features())),
        "paper_budget_3000_steps_at_this_batch_h": round(3000 * t_exact / 3600, 2),
    }))


if __name__ == "__main__":
    main()
