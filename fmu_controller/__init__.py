"""Package an ONNX step model as a native FMI 2.0 Co-Simulation FMU (DESIGN.md).

Public API:
    build_fmu(onnx_path, out_path, ...)  -> BuildResult      (fmu_controller.build)
    read_contract(onnx_path) -> Contract, write_metadata(model, ...)   (fmu_controller.contract)
    ContractError, FmuBuildError                              (fmu_controller.errors)
This package must not know about JSBSim or the plant; exporters pass the signal names in.
"""

from fmu_controller.build import BuildOptions, BuildResult, build_fmu
from fmu_controller.contract import Contract, SignalSpec, read_contract, write_metadata
from fmu_controller.errors import ContractError, FmuBuildError, FmuControllerError

__all__ = [
    "BuildOptions",
    "BuildResult",
    "Contract",
    "ContractError",
    "FmuBuildError",
    "FmuControllerError",
    "SignalSpec",
    "build_fmu",
    "read_contract",
    "write_metadata",
]
