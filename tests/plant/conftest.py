"""Shared, session-scoped trim points for the plant tests.

A trim costs 0.1-0.3 s; every test that needs one asks ``trimmed(h, V, scenario)`` and the suite
trims each point once (about 25 points in all).
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

from plant.sim import Simulator
from plant.trim import TrimResult, trim

DESIGN_POINT = (14000.0, 310.0)
CORNERS = ((4000.0, 260.0), (4000.0, 360.0), (24000.0, 260.0), (24000.0, 360.0))


@pytest.fixture(scope="session")
def trimmed() -> Callable[..., TrimResult]:
    cache: dict[tuple[float, float, str], TrimResult] = {}

    def get(h_ft: float, vt_fps: float, scenario: str = "nominal") -> TrimResult:
        key = (float(h_ft), float(vt_fps), scenario)
        if key not in cache:
            cache[key] = trim(h_ft, vt_fps, scenario)
        return cache[key]

    return get


@pytest.fixture(scope="session")
def design_trim(trimmed) -> TrimResult:
    """Nominal trim at the envelope centre (the FCS design point)."""
    return trimmed(*DESIGN_POINT)


@pytest.fixture
def sim():
    with Simulator() as s:
        yield s
