"""Benchmark: median fmi2DoStep latency of the paper-size DT controller FMU, on one core.

Prints one JSON object: the FMU's median fmi2DoStep latency through fmpy, next to onnxruntime
(1 thread) re-running the same network over its full 60-step (180-token) window, measured in the
same run, and their ratio. The DT has random weights (3 layers, 4 heads, 128 wide) unless --onnx
gives a step model; the FMU is built from it in a temporary folder.

    python benchmarks/fmu_step.py [--steps 2000] [--onnx MODEL.onnx] [--cpu N]
Target (DESIGN.md, Performance): <= 0.5 ms per fmi2DoStep.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import onnx

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fmu_controller import build_fmu, read_contract  # noqa: E402
from training.dt_graph import DTGraphInputs, dt_step_onnx, dt_window_onnx, random_dt_weights
from training.dt_layout import DTDims  # noqa: E402

TARGET_MS = 0.5
N_HEAD, CONTEXT_STEPS = 4, 60


def _cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def _ort_session(model: onnx.ModelProto):
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    return ort.InferenceSession(model.SerializeToString(), opts, providers=["CPUExecutionProvider"])


def _median_ms(samples: list[float]) -> float:
    return float(np.median(samples) * 1e3)


def bench_fmu(fmu_path: Path, inputs: np.ndarray, warmup: int) -> dict:
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    md = fmpy.read_model_description(str(fmu_path))
    unzip = fmpy.extract(str(fmu_path))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier)
    in_vr = [v.valueReference for v in md.modelVariables if v.causality == "input"]
    out_vr = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    h = float(md.defaultExperiment.stepSize)
    step_s, cycle_s = [], []
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        do_step = slave.fmi2DoStep  # fmpy's checked ctypes call, status returned
        for k, x in enumerate(inputs):
            t0 = time.perf_counter()
            slave.setReal(in_vr, x.tolist())
            t1 = time.perf_counter()
            do_step(slave.component, k * h, h, 1)
            t2 = time.perf_counter()
            slave.getReal(out_vr)
            t3 = time.perf_counter()
            if k >= warmup:
                step_s.append(t2 - t1)
                cycle_s.append(t3 - t0)
        slave.terminate()
    finally:
        slave.freeInstance()
    return {
        "fmu_do_step_median_ms": _median_ms(step_s),
        "fmu_do_step_p90_ms": float(np.percentile(step_s, 90) * 1e3),
        "fmu_set_step_get_median_ms": _median_ms(cycle_s),
    }


def bench_ort_window(window_model: onnx.ModelProto, n_runs: int, warmup: int) -> float:
    session = _ort_session(window_model)
    rng = np.random.default_rng(1)
    feeds = {
        "obs_norm": rng.standard_normal((CONTEXT_STEPS, 17)).astype(np.float32),
        "actions": rng.uniform(-1, 1, (CONTEXT_STEPS, 4)).astype(np.float32),
    }
    samples = []
    for k in range(n_runs + warmup):
        t0 = time.perf_counter()
        session.run(None, feeds)
        if k >= warmup:
            samples.append(time.perf_counter() - t0)
    return _median_ms(samples)


def bench_ort_step(step_model: onnx.ModelProto, inputs: np.ndarray, warmup: int) -> float:
    session = _ort_session(step_model)
    state = np.zeros((1, read_contract(step_model).state_size), np.float32)
    samples = []
    for k, x in enumerate(inputs):
        t0 = time.perf_counter()
        _, state = session.run(None, {"obs": x[None].astype(np.float32), "state": state})
        if k >= warmup:
            samples.append(time.perf_counter() - t0)
    return _median_ms(samples)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="timed FMU steps (after 200 warm-up steps)")
    parser.add_argument("--onnx", type=Path, default=None, help="DT step model to build (default: random weights)")
    parser.add_argument("--cpu", type=int, default=None, help="core to pin to (default: the last one)")
    args = parser.parse_args(argv)

    cpu = args.cpu if args.cpu is not None else max(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    warmup = 200
    weights = random_dt_weights(seed=0)
    if args.onnx is not None:
        step_model = onnx.load(str(args.onnx))
    else:
        step_model = dt_step_onnx(DTGraphInputs(
            weights,
            n_head=N_HEAD,
            context_steps=CONTEXT_STEPS,
            obs_mean=np.zeros(17),
            obs_std=np.ones(17),
            target_rtg=1.0,
            provenance={"weights": "random seed 0", "purpose": "benchmarks/fmu_step.py"},
        ))
    rng = np.random.default_rng(0)
    inputs = rng.standard_normal((args.steps + warmup, 19))

    with tempfile.TemporaryDirectory(prefix="ftdt_bench_") as tmp:
        onnx_path = Path(tmp) / "dt_step.onnx"
        onnx.save(step_model, onnx_path)
        t0 = time.perf_counter()
        built = build_fmu(onnx_path, Path(tmp) / "dt_controller.fmu")
        build_s = time.perf_counter() - t0
        fmu = bench_fmu(built.fmu_path, inputs, warmup)

    window_ms = bench_ort_window(
        dt_window_onnx(weights, n_head=N_HEAD, context_steps=CONTEXT_STEPS, target_rtg=1.0), 300, 30
    )
    ort_step_ms = bench_ort_step(step_model, inputs[:1000], warmup)
    dims = DTDims.from_weights(weights, N_HEAD, CONTEXT_STEPS)
    result = {
        "benchmark": "fmu_step",
        "model": {
            "n_layer": dims.n_layer,
            "n_head": dims.n_head,
            "d_model": dims.d_model,
            "context_steps": dims.context_steps,
            "window_tokens": dims.window_tokens,
            "parameters": int(sum(v.size for v in weights.values())),
            "state_size": read_contract(step_model).state_size,
        },
        **{k: round(v, 4) for k, v in fmu.items()},
        "ort_full_window_median_ms": round(window_ms, 4),
        "ort_step_model_median_ms": round(ort_step_ms, 4),
        "ratio_ort_window_over_fmu": round(window_ms / fmu["fmu_do_step_median_ms"], 2),
        "target_ms": TARGET_MS,
        "meets_target": fmu["fmu_do_step_median_ms"] <= TARGET_MS,
        "timed_steps": args.steps,
        "build_s": round(build_s, 2),
        "isa_baseline": "x86-64-v2 (network kernels also cloned for x86-64-v3 and -v4, chosen at load time)",
        "cpu": _cpu_name(),
        "pinned_core": cpu,
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
