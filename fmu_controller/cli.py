"""`workflows build-fmu MODEL.onnx [-o OUT.fmu] [--platforms linux64,win64]`: argument parsing and error reporting only.

`build_fmu_main(argv)` returns the exit status: 0 on success, 2 for bad input (message on stderr,
nothing written), as the workflows CLI does for every sub-command.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from fmu_controller.build import (
    DEFAULT_MAX_STEPS_PER_CALL,
    DEFAULT_PLATFORMS,
    ISA_BASELINE,
    PLATFORMS,
    WIN64_CC,
    BuildOptions,
    build_fmu,
)
from fmu_controller.errors import FmuControllerError

EXIT_OK = 0
EXIT_BAD_INPUT = 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add build-fmu's arguments to `parser` (a sub-parser of the workflows CLI, or a standalone one)."""
    parser.add_argument("model", type=Path, help="ONNX step model following the ftdt step-model contract")
    parser.add_argument("-o", "--out", type=Path, default=None, help="output FMU (default: MODEL with .fmu)")
    parser.add_argument("--model-identifier", default=None, help="name of the FMU binary (default: output stem)")
    parser.add_argument(
        "--isa", default=ISA_BASELINE, help=f"x86-64 ISA baseline, -march value (default {ISA_BASELINE})"
    )
    parser.add_argument("--no-reassociate", action="store_true", help="compile without floating-point reassociation")
    parser.add_argument("--cc", default="gcc", help="C compiler (default gcc)")
    parser.add_argument(
        "--platforms", default=",".join(DEFAULT_PLATFORMS),
        help=f"comma-separated FMI platforms to compile for, linux64 always among them ({', '.join(PLATFORMS)}; "
             f"default {','.join(DEFAULT_PLATFORMS)}; win64 is cross-compiled with mingw-w64)",
    )
    parser.add_argument("--win64-cc", default=WIN64_CC, help=f"C compiler for win64 (default {WIN64_CC})")
    parser.add_argument(
        "--max-steps-per-call", type=int, default=DEFAULT_MAX_STEPS_PER_CALL,
        help="most model steps one fmi2DoStep may run; a longer step is refused "
             f"(default {DEFAULT_MAX_STEPS_PER_CALL})",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object describing the build")


def run(args: argparse.Namespace) -> int:
    """Run build-fmu for parsed arguments; returns the exit status."""
    out = args.out if args.out is not None else args.model.with_suffix(".fmu")
    try:
        options = BuildOptions(cc=args.cc, isa_baseline=args.isa, reassociate=not args.no_reassociate,
                               max_steps_per_call=args.max_steps_per_call, win64_cc=args.win64_cc,
                               platforms=tuple(p.strip() for p in args.platforms.split(",")))
        result = build_fmu(args.model, out, model_identifier=args.model_identifier, options=options)
    except FmuControllerError as exc:
        print(f"build-fmu: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.json:
        print(
            json.dumps(
                {
                    "fmu": str(result.fmu_path),
                    "model_identifier": result.model_identifier,
                    "guid": result.guid,
                    "controller_id": result.contract.controller_id,
                    "n_inputs": result.contract.n_obs,
                    "n_outputs": result.contract.n_action,
                    "state_size": result.contract.state_size,
                    "sample_period_s": result.contract.sample_period_s,
                    "isa_baseline": options.isa_baseline,
                    "max_steps_per_call": options.max_steps_per_call,
                    "platforms": list(options.platforms),
                    "codegen_s": round(result.codegen_s, 3),
                    "compile_s": round(result.compile_s, 3),
                }
            )
        )
    else:
        print(result.fmu_path)
    return EXIT_OK


def build_fmu_main(argv: Sequence[str] | None = None) -> int:
    """Standalone entry point: `python -m fmu_controller.cli MODEL.onnx -o OUT.fmu`."""
    parser = argparse.ArgumentParser(prog="build-fmu", description="Build an FMI 2.0 CS FMU from an ONNX step model")
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(build_fmu_main())
