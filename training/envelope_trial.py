"""Fly a shipped student's ONNX step model with envelope protection around it, without retraining or
re-exporting: the trial of an ``export.envelope`` setting before a pipeline exports with it.

The student's step model keeps the flown command as the first four floats of its state (the next
a-token of the DT, a_{t-1} of the baselines), so the limiters applied after the step model, with the
limited command written back into those floats, fly exactly as the same limiters inside the graph
(training/envelope.py). Every (scenario, seed) case is the campaigns' seeded test case
(plant.episode.spec_from_seed); the same case is flown with and without the envelope, and the JSON
printed gives, per scenario, crashes, mean return, the largest bank and angle of attack, and the steps
at which a limiter acted::

    python -m training.envelope_trial artifacts/dt_controller.onnx \\
        --envelope '{"bank_max_deg": 45, "bank_gain": 4, "roll_rate_gain": 0.5}' \\
        --scenarios rudder_runaway,jammed_rudder --seeds 10-14
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from plant.signals import N_ACTION
from training.envelope import Envelope
from training.validate import OnnxStudent


class EnvelopedStudent(OnnxStudent):
    """A student's ONNX step model with ``envelope`` (None: as shipped) after it; counts the steps at
    which the envelope changed the command."""

    def __init__(self, path: str | Path, sha256: str, envelope: Envelope | None):
        super().__init__(path, sha256)
        self.envelope, self.active = envelope, 0

    def reset(self, trim) -> None:
        super().reset(trim)
        self.active = 0

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray:
        x = np.asarray(inputs, dtype=np.float64)
        u = super().step(x, plant_info)
        if not np.array_equal(self._student.state[0, :N_ACTION], u.astype(np.float32)):
            raise ValueError(f"{self.path}: its state does not begin with the command it flies (the step-model "
                             "contract of this project's students); the trial cannot write the limited command back")
        if self.envelope is None:
            return u
        v = self.envelope.command(u.astype(np.float32), x.astype(np.float32)).astype(np.float64)
        if not np.array_equal(v, u):
            self.active += 1
            self._student.state[0, :N_ACTION] = v.astype(np.float32)  # the limited command is the next a-token
        return v


def _fly(task: tuple) -> dict:
    from plant.episode import run_episode, spec_from_seed

    path, sha, env, scenario, seed = task
    student = EnvelopedStudent(path, sha, None if env is None else Envelope.from_dict(env))
    r = run_episode(spec_from_seed(scenario, seed), student)
    tr = r.trajectory
    return {"scenario": scenario, "seed": seed, "return": float(r.ret), "crashed": bool(r.crashed),
            "active_steps": student.active, "max_bank_deg": float(np.nanmax(np.degrees(np.abs(tr["phi_rad"])))),
            "max_alpha_deg": float(np.nanmax(np.degrees(tr["alpha_rad"])))}


def trial(path: str | Path, envelope: dict, scenarios: list[str], seeds: list[int],
          workers: int | None = None) -> dict:
    """Per scenario, the student as shipped and with ``envelope``, on the same seeded cases."""
    from plant.faults import get_scenario
    from training.provenance import sha256_file
    from training.validate import map_on_cores

    Envelope.from_dict(envelope)
    for s in scenarios:
        get_scenario(s)
    sha = sha256_file(Path(path))
    out = {"student": str(path), "sha256": sha, "envelope": envelope, "seeds": seeds, "scenarios": {}}
    for arm, env in (("as_shipped", None), ("with_envelope", envelope)):
        flights = map_on_cores(_fly, [(str(path), sha, env, s, k) for s in scenarios for k in seeds], workers)
        for s in scenarios:
            fs = [f for f in flights if f["scenario"] == s]
            out["scenarios"].setdefault(s, {})[arm] = {
                "crashes": sum(f["crashed"] for f in fs), "episodes": len(fs),
                "return_mean": round(float(np.mean([f["return"] for f in fs])), 2),
                "max_bank_deg": round(max(f["max_bank_deg"] for f in fs), 1),
                "max_alpha_deg": round(max(f["max_alpha_deg"] for f in fs), 1),
                "active_steps": [f["active_steps"] for f in fs],
                "lost_seeds": [f["seed"] for f in fs if f["crashed"]]}
    return out


def _seeds(text: str) -> list[int]:
    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-", 1))
            return list(range(lo, hi + 1))
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seeds {text!r}: give a range such as 10-14 or a list such as 1,4,7"
                                         ) from None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("onnx", help="the student's ONNX step model, e.g. artifacts/dt_controller.onnx")
    ap.add_argument("--envelope", required=True, help="JSON mapping of training.envelope.KEYS")
    ap.add_argument("--scenarios", required=True, help="comma-separated scenario names")
    ap.add_argument("--seeds", type=_seeds, default=list(range(10)), help="range (10-14) or list (default 0-9)")
    ap.add_argument("--workers", type=int, default=None)
    a = ap.parse_args(argv)
    try:
        env = json.loads(a.envelope)
        result = trial(a.onnx, env, [s for s in a.scenarios.split(",") if s], a.seeds, a.workers)
    except json.JSONDecodeError as e:
        print(f"envelope_trial: --envelope is not JSON: {e}", file=sys.stderr)
        return 2
    except (ValueError, KeyError, OSError) as e:  # names the key, value or file (DatasetError is a ValueError)
        print(f"envelope_trial: {e}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
