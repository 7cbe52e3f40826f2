"""Errors raised by the plant package. Every one names the key, value or file at fault."""

from __future__ import annotations


class PlantError(Exception):
    """Base class of every error the plant raises on purpose."""


class UnknownScenarioError(PlantError, KeyError):
    def __init__(self, name: str, known: tuple[str, ...]):
        self.name = name
        super().__init__(f"unknown scenario {name!r}; known scenarios: {', '.join(known)}")

    def __str__(self) -> str:  # KeyError would quote the whole message
        return self.args[0]


class UnknownParameterError(PlantError, KeyError):
    def __init__(self, name: str, known: tuple[str, ...]):
        self.name = name
        super().__init__(
            f"unknown physical parameter {name!r}; known parameters start with: "
            f"{', '.join(sorted({k.split('.')[0] for k in known}))} (see plant.parameters.PARAMETER_NAMES)"
        )

    def __str__(self) -> str:
        return self.args[0]


class InvalidValueError(PlantError, ValueError):
    """A non-finite or out-of-range number offered to the plant (never written into JSBSim)."""


class EnvelopeError(InvalidValueError):
    """An initial condition or set-point outside the aircraft's flight envelope."""


class TrimError(PlantError):
    """The trim problem has no acceptable solution; the message names what saturates."""


class SimulationError(PlantError):
    """A JSBSim call failed; the message names the call."""


class ControllerError(PlantError):
    """The controller in the loop failed (a call that returned an error, non-finite commands): the
    episode records it as a loss of control from that step on, never raises it."""
