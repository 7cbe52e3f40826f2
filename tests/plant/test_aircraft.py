"""The FT-UAV aircraft: the committed XML, its runtime properties, its static and dynamic stability,
and the casadi linearization checked against finite differences of JSBSim itself."""

from __future__ import annotations

import dataclasses
import math
import re

import jsbsim
import numpy as np
import pytest

from plant import parameters
from plant import properties as P
from plant.aircraft_data import (
    AIRCRAFT_NAME,
    AIRCRAFT_ROOT,
    AIRCRAFT_XML,
    AIRFRAME,
    BIASED,
    DERIVATIVES,
    derivative,
    generate_xml,
)
from plant.faults import get_scenario
from plant.sim import Controls, InitialState, S
from plant.trim import LIN_INPUT_NAMES, LIN_STATE_NAMES
from tests.plant.conftest import CORNERS

LON = [0, 2, 4, 7]  # u, w, q, theta
LAT = [1, 3, 5, 6]  # v, p, r, phi
X = {n: i for i, n in enumerate(LIN_STATE_NAMES)}
U = {n: i for i, n in enumerate(LIN_INPUT_NAMES)}
ACCELERATIONS = (P.UDOT_FT_S2, P.VDOT_FT_S2, P.WDOT_FT_S2, P.PDOT_RAD_S2, P.QDOT_RAD_S2, P.RDOT_RAD_S2)


def test_committed_xml_is_generated_from_aircraft_data():
    assert AIRCRAFT_XML.read_text() == generate_xml(), "run `python -m plant.aircraft_data --write`"


def test_xml_names_every_derivative_with_its_nominal_value():
    xml = AIRCRAFT_XML.read_text()
    for name in DERIVATIVES:
        assert f"<value>{derivative(name):.10g}</value><property>aero/scale/{name}</property>" in xml, name


def _bare_fdm() -> jsbsim.FGFDMExec:
    fdm = jsbsim.FGFDMExec(str(AIRCRAFT_ROOT), None)
    fdm.set_debug_level(0)
    assert fdm.load_model(AIRCRAFT_NAME)
    return fdm


def test_every_scale_and_bias_property_exists_with_its_neutral_value():
    fdm = _bare_fdm()  # as loaded from the file, before the plant writes anything
    pm = fdm.get_property_manager()
    for name in DERIVATIVES:
        assert pm.hasNode(P.aero_scale(name)), name
        assert fdm[P.aero_scale(name)] == 1.0, name
    for name in BIASED:
        assert pm.hasNode(P.aero_bias(name)), name
        assert fdm[P.aero_bias(name)] == 0.0, name


def test_every_property_the_plant_uses_exists_in_jsbsim():
    # JSBSim creates a property on a write to an unknown path, so a typo would fail silently.
    pm = _bare_fdm().get_property_manager()
    paths = [v for k, v in vars(P).items() if k.isupper() and isinstance(v, str) and "/" in v]
    paths += [x for k, v in vars(P).items() if k.isupper() and isinstance(v, tuple) for x in v if "/" in x]
    for f in (P.surface_cmd_norm, P.surface_pos_norm, P.surface_pos_rad, P.surface_actuator_norm,
              P.surface_limit_min_norm, P.surface_limit_max_norm, P.surface_jam_active, P.surface_jam_pos_norm):
        paths += [f(s) for s in P.SURFACE_NAMES]
    for prop in parameters.property_writes(parameters.DEFAULTS):
        paths.append(prop)
    missing = [p for p in paths if not pm.hasNode(p)]
    assert not missing


def test_every_drag_side_and_moment_coefficient_is_scaled():
    xml = AIRCRAFT_XML.read_text()
    coefs = set(re.findall(r'function name="aero/coefficient/(\w+)"', xml))
    assert coefs - {"CDstall"} == {n for n in DERIVATIVES if not n.startswith("CL")}


def test_static_margin_from_the_linear_data():
    sm = -derivative("Cmalpha") / derivative("CLalpha")
    assert 0.05 < sm < 0.25


def _pitch_static_margin(sim, tp, params) -> float:
    """-dCm/dCL about the actual CG, by finite differences of JSBSim's static pitch moment."""
    cm, cl = [], []
    for dw in (-1.0, 1.0):
        st = dataclasses.replace(tp.state, w_fps=tp.state.w_fps + dw)
        sim.initialize(st, tp.controls, params)
        qs = sim.get(P.QBAR_PSF) * AIRFRAME.geometry.wing_area_ft2
        qsc = qs * AIRFRAME.geometry.chord_ft
        # the alpha-dot damping term is dynamic, not static stability
        cm.append((sim.get(P.AERO_MOMENT_BODY[1]) - sim.get(P.aero_coefficient("Cmadot"))) / qsc)
        cl.append(sim.get("aero/force/lift") / qs)
    return -(cm[1] - cm[0]) / (cl[1] - cl[0])


def test_shifted_cg_moves_static_margin_from_15_to_5_percent_mac(sim, design_trim):
    # aircraft_data.Mass: "+20 % is an aft shift of 10 % MAC (static margin 15 % -> 5 %)"
    nominal = _pitch_static_margin(sim, design_trim, {})
    shifted = _pitch_static_margin(sim, design_trim, get_scenario("shifted_cg").parameters)
    assert nominal == pytest.approx(-derivative("Cmalpha") / derivative("CLalpha"), abs=0.01)
    assert nominal - shifted == pytest.approx(0.10, abs=0.005)


def _modes(block: np.ndarray) -> tuple[list[complex], list[float]]:
    ev = np.linalg.eigvals(block)
    oscillatory = sorted((e for e in ev if e.imag > 1e-6), key=abs)
    real = sorted((e.real for e in ev if abs(e.imag) <= 1e-6), key=abs)
    return oscillatory, real


def _wn_zeta(e: complex) -> tuple[float, float]:
    return abs(e), -e.real / abs(e)


def test_short_period_and_phugoid(design_trim):
    osc, _ = _modes(design_trim.A[np.ix_(LON, LON)])
    assert len(osc) == 2, "longitudinal block should have two oscillatory modes"
    phugoid, short_period = osc
    wn, zeta = _wn_zeta(short_period)
    assert 2.0 < wn < 10.0 and 0.3 < zeta < 1.0, (wn, zeta)
    wn_ph, _ = _wn_zeta(phugoid)
    assert wn_ph < 0.5, wn_ph


def test_dutch_roll_roll_subsidence_and_spiral(design_trim):
    osc, real = _modes(design_trim.A[np.ix_(LAT, LAT)])
    assert len(osc) == 1 and len(real) == 2
    wn, zeta = _wn_zeta(osc[0])
    assert 1.0 < wn < 5.0 and 0.05 < zeta < 0.5, (wn, zeta)
    spiral, roll = real
    assert roll < -1.0, "roll subsidence should be fast and stable"
    assert abs(spiral) < 0.1, "spiral mode should be slow"


@pytest.mark.parametrize("corner", CORNERS, ids=lambda c: f"h{c[0]:g}_v{c[1]:g}")
def test_nominal_trim_exists_in_every_envelope_corner(trimmed, corner):
    tp = trimmed(*corner)
    assert tp.state.h_ft == corner[0]
    assert math.hypot(tp.state.u_fps, tp.state.v_fps, tp.state.w_fps) == pytest.approx(corner[1], rel=1e-9)
    assert math.radians(-10) < tp.alpha_rad < math.radians(14)


def _accelerations(sim, state: InitialState, controls: Controls, params) -> np.ndarray:
    sim.initialize(state, controls, params)  # JSBSim computes the state derivatives in run_ic
    return np.array([sim.get(p) for p in ACCELERATIONS])


# (xdot row, state column or input column, step): rows and columns in LIN_STATE_NAMES / LIN_INPUT_NAMES
STATE_ENTRIES = [
    ("q_rad_s", "w_fps", 0.5),  # M_w (pitch stiffness)
    ("w_fps", "w_fps", 0.5),  # Z_w (lift curve slope)
    ("u_fps", "u_fps", 0.5),  # X_u (speed stability)
    ("q_rad_s", "q_rad_s", 0.01),  # M_q (pitch damping, with alpha-dot)
    ("p_rad_s", "v_fps", 0.5),  # L_v (dihedral)
    ("r_rad_s", "v_fps", 0.5),  # N_v (weathercock)
    ("p_rad_s", "p_rad_s", 0.01),  # L_p (roll damping)
    ("r_rad_s", "r_rad_s", 0.01),  # N_r (yaw damping)
]
INPUT_ENTRIES = [
    ("q_rad_s", "elevator", 0.02),
    ("w_fps", "elevator", 0.02),
    ("p_rad_s", "aileron", 0.02),
    ("r_rad_s", "rudder", 0.02),
    ("v_fps", "rudder", 0.02),
    ("u_fps", "throttle", 0.02),
]


@pytest.mark.parametrize(("row", "col", "step"), STATE_ENTRIES, ids=lambda x: str(x))
def test_casadi_A_matches_jsbsim_finite_difference(sim, design_trim, row, col, step):
    tp = design_trim
    plus = dataclasses.replace(tp.state, **{col: getattr(tp.state, col) + step})
    minus = dataclasses.replace(tp.state, **{col: getattr(tp.state, col) - step})
    fd = (_accelerations(sim, plus, tp.controls, tp.params) - _accelerations(sim, minus, tp.controls, tp.params))
    fd = fd[X[row]] / (2 * step)
    assert fd == pytest.approx(tp.A[X[row], X[col]], rel=0.05)


@pytest.mark.parametrize(("row", "control", "step"), INPUT_ENTRIES, ids=lambda x: str(x))
def test_casadi_B_matches_jsbsim_finite_difference(sim, design_trim, row, control, step):
    tp = design_trim
    c = tp.controls.as_dict()
    plus = Controls(**(c | {control: c[control] + step}))
    minus = Controls(**(c | {control: c[control] - step}))
    fd = (_accelerations(sim, tp.state, plus, tp.params) - _accelerations(sim, tp.state, minus, tp.params))
    fd = fd[X[row]] / (2 * step)
    assert fd == pytest.approx(tp.B[X[row], U[f"{control}_norm"]], rel=0.05)


def test_actuators_start_at_the_commanded_position(sim, design_trim):
    cmd = Controls(aileron=0.3, elevator=-0.2, rudder=0.1, throttle=0.7)
    sim.initialize(design_trim.state, cmd)
    for s in P.SURFACE_NAMES:
        assert sim.get(P.surface_pos_norm(s)) == pytest.approx(getattr(cmd, s), abs=1e-12), s
    assert sim.get(P.THROTTLE_POS_NORM) == pytest.approx(cmd.throttle, abs=1e-12)


def test_trimmed_flight_stays_trimmed_for_ten_seconds(sim, design_trim):
    tp = design_trim
    sim.initialize(tp.state, tp.controls, tp.params)
    x0 = sim.read_state()
    for _ in range(100):
        sim.advance()
    x = sim.read_state()
    assert abs(x[S["h_ft"]] - x0[S["h_ft"]]) < 2.0
    assert abs(x[S["vt_fps"]] - x0[S["vt_fps"]]) < 0.5
    assert abs(x[S["phi_rad"]]) < math.radians(0.5)
    assert abs(x[S["theta_rad"]] - x0[S["theta_rad"]]) < math.radians(0.2)
    assert sim.time_s == pytest.approx(10.0)
