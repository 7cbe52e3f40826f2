"""Errors of the fmu_controller package.

Every message says what is wrong and what to fix, so a user of `workflows build-fmu` can act on it
without reading this code.
"""

from __future__ import annotations


class FmuControllerError(Exception):
    """Base class of all fmu_controller errors."""


class ContractError(FmuControllerError, ValueError):
    """The ONNX file does not follow the step-model contract (DESIGN.md, "The ONNX step-model contract")."""


class FmuBuildError(FmuControllerError, ValueError):
    """Code generation, compilation or packaging of the FMU failed."""
