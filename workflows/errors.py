"""Errors of the workflows package. A ``UsageError`` is bad input: the CLI exits with status 2."""

from __future__ import annotations

from plant.errors import ControllerError


class WorkflowError(Exception):
    """Base class of errors raised on purpose by workflows."""


class UsageError(WorkflowError):
    """Bad input (file, key, value, name): nothing was run and nothing written."""


class FmuCallError(WorkflowError, ControllerError):
    """An FMI call returned an error status; names the function and the status."""
