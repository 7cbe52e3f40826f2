"""The ``workflows`` command line (one console script; see DESIGN.md "Command line").

Bad input exits with status 2 and a message naming the offending key, value or file; ``--json``
prints exactly one JSON object on stdout.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from plant.errors import EnvelopeError, InvalidValueError, TrimError, UnknownParameterError, UnknownScenarioError
from workflows.errors import UsageError

EXIT_USAGE = 2
BAD_INPUT = (UsageError, UnknownScenarioError, UnknownParameterError, EnvelopeError, InvalidValueError)


def _print_json(obj: dict) -> None:
    sys.stdout.write(json.dumps(obj, indent=None, sort_keys=False, allow_nan=False) + "\n")


def cmd_trim(args: argparse.Namespace) -> int:
    from plant.trim import trim

    res = trim(args.altitude_ft, args.airspeed_fps, args.scenario, psi_rad=math.radians(args.heading_deg))
    out = res.to_json(with_matrices=True)
    if args.json:
        _print_json(out)
    else:
        print(f"trim: scenario {res.scenario}, h = {res.h_ft:g} ft, V_T = {res.vt_fps:g} ft/s")
        print(f"  alpha {math.degrees(res.alpha_rad):.3f} deg, beta {math.degrees(res.beta_rad):.3f} deg, "
              f"phi {math.degrees(res.state.phi_rad):.3f} deg, theta {math.degrees(res.state.theta_rad):.3f} deg")
        print("  controls " + ", ".join(f"{k} {v:.4f}" for k, v in out["controls"].items()))
        print("  JSBSim residuals " + ", ".join(f"{k} {v:.2e}" for k, v in out["residuals"].items()))
    return 0


def cmd_episode(args: argparse.Namespace) -> int:
    from workflows.controllers import make_controller
    from workflows.episode import run_episode, spec_from_seed

    spec = spec_from_seed(args.scenario, args.seed, steps=args.steps)
    controller = make_controller(args.controller)
    try:
        res = run_episode(spec, controller)
    finally:
        controller.close()
    summary = res.summary()
    if args.out:
        from workflows.results import write_episode

        write_episode(Path(args.out), res)
    if args.json:
        _print_json(summary)
    else:
        print(f"{res.controller} on {res.scenario} (seed {res.seed}): return {res.ret:.2f} over {res.steps} steps, "
              f"{'CRASH: ' + str(res.crash_reason) if res.crashed else 'no crash'}")
        print(f"  RMS tracking error: h {res.rms_h_ft:.1f} ft, psi {res.rms_psi_deg:.2f} deg, "
              f"V_T {res.rms_vt_fps:.2f} ft/s")
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    from plant.faults import SCENARIOS
    from workflows.controllers import BUILTIN_CONTROLLERS

    if args.what == "scenarios":
        for s in SCENARIOS.values():
            print(f"{s.name:20s} {s.description}")
    elif args.what == "controllers":
        for c in BUILTIN_CONTROLLERS:
            print(c)
        print("PATH.fmu   any controller FMU built by `workflows build-fmu`")
    return 0


def cmd_build_fmu(args: argparse.Namespace) -> int:
    from fmu_controller import build_fmu
    from fmu_controller.errors import FmuControllerError

    out = args.output or str(Path(args.model).with_suffix(".fmu"))
    try:
        res = build_fmu(args.model, out)
    except FmuControllerError as e:
        raise UsageError(str(e)) from e
    print(getattr(res, "fmu_path", out))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="workflows", description="Fault-tolerant flight control: MIL workflows")
    sub = p.add_subparsers(dest="command", required=True)

    t = sub.add_parser("trim", help="casadi trim and linearization, verified in JSBSim")
    t.add_argument("--altitude-ft", type=float, required=True)
    t.add_argument("--airspeed-fps", type=float, required=True)
    t.add_argument("--heading-deg", type=float, default=0.0)
    t.add_argument("--scenario", default="nominal")
    t.add_argument("--json", action="store_true", help="print one JSON object (with A, B)")
    t.set_defaults(func=cmd_trim)

    e = sub.add_parser("episode", help="fly one seeded test episode")
    e.add_argument("--controller", required=True, help="fcs or PATH.fmu")
    e.add_argument("--scenario", required=True)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--steps", type=int, default=1000, help="episode length in 0.1 s steps")
    e.add_argument("--json", action="store_true")
    e.add_argument("--out", help="folder for the episode's trajectory (Parquet) and summary")
    e.set_defaults(func=cmd_episode)

    ls = sub.add_parser("list", help="list scenarios or controllers")
    ls.add_argument("what", choices=("scenarios", "controllers"))
    ls.set_defaults(func=cmd_list)

    b = sub.add_parser("build-fmu", help="package an ONNX step model as an FMI 2.0 co-simulation FMU")
    b.add_argument("model", help="ONNX step model (obs, state) -> (action, state_out)")
    b.add_argument("-o", "--output", help="output .fmu (default: next to the model)")
    b.set_defaults(func=cmd_build_fmu)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BAD_INPUT as e:
        print(f"workflows {args.command}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except TrimError as e:
        print(f"workflows {args.command}: no trim: {e}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    raise SystemExit(main())
