"""Each fault changes the forces and moments it should, and nothing else.

Every comparison initializes JSBSim twice at the same state and controls, without and with the
fault, and reads the aerodynamic coefficient functions of the aircraft file (each is the force or
moment of one derivative: qbar S [b|c] C_x x) and the body force and moment totals.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from plant import parameters
from plant import properties as P
from plant.aircraft_data import AIRCRAFT_XML, AIRFRAME, BIASED, derivative
from plant.errors import UnknownParameterError, UnknownScenarioError
from plant.faults import (
    ALL_SCENARIO_NAMES,
    ENGINE_ACTUATOR_SCENARIOS,
    HELD_OUT_SCENARIOS,
    SCENARIO_NAMES,
    SCENARIOS,
    get_scenario,
)
from plant.sim import Controls, InitialState

COEFFICIENTS = tuple(re.findall(r'function name="aero/coefficient/(\w+)"', AIRCRAFT_XML.read_text()))
ADOT_TERMS = ("Cmadot",)  # coefficient functions that multiply aero/alphadot-rad_sec
LIFT_SCALES = ("CL0", "CLalpha", "CLq", "CLadot", "CLde")

# A point with every state and control nonzero, so every coefficient function is nonzero.
RICH_STATE = InitialState(h_ft=10000.0, u_fps=300.0, v_fps=15.0, w_fps=20.0, p_rad_s=0.1, q_rad_s=0.05,
                          r_rad_s=-0.08, phi_rad=0.1, theta_rad=0.05)
RICH_CONTROLS = Controls(aileron=0.2, elevator=-0.02, rudder=0.15, throttle=0.6)


def faulted(name: str) -> dict[str, float]:
    return parameters.compose(parameters.DEFAULTS, get_scenario(name).parameters)


def _read(sim) -> dict[str, float]:
    d = {n: sim.get(P.aero_coefficient(n)) for n in COEFFICIENTS}
    for prop in P.AERO_FORCE_WIND + P.AERO_FORCE_BODY + P.AERO_MOMENT_BODY:
        d[prop] = sim.get(prop)
    d["lift"] = sim.get("aero/force/lift")
    d["cl"] = sim.get("aero/cl-total")
    d["adot"] = sim.get("aero/alphadot-rad_sec")
    d["qbar"] = sim.get(P.QBAR_PSF)
    return d


def _pair(sim, name: str, state=RICH_STATE, controls=RICH_CONTROLS) -> tuple[dict, dict]:
    sim.initialize(state, controls, {})
    base = _read(sim)
    sim.initialize(state, controls, faulted(name))
    return base, _read(sim)


def test_scenario_ids_are_the_designs():
    design = ("nominal", "jammed_rudder", "broken_aileron", "saturated_elevator", "landing_gear", "shifted_cg",
              "damaged_tail", "damaged_wing")
    assert SCENARIO_NAMES[: len(design)] == design


@pytest.mark.parametrize("name", ["nominal", "broken_aileron", "landing_gear", "damaged_tail", "damaged_wing",
                                  "elevator_effectiveness_loss", "yaw_moment_bias", "lateral_damping_loss"])
def test_aero_faults_scale_exactly_the_coefficients_they_name(sim, name):
    """Expected faulted coefficient = nominal x scale x (ratio of the state factors that moved), + bias:
    at a frozen state only alpha-dot (through a changed lift or drag), CL (in CDi) and the gear
    position may move."""
    base, f = _pair(sim, name)
    p = faulted(name)
    qs = base["qbar"] * AIRFRAME.geometry.wing_area_ft2
    ref_len = {"Cl0": AIRFRAME.geometry.span_ft, "Cm0": AIRFRAME.geometry.chord_ft, "Cn0": AIRFRAME.geometry.span_ft}
    for n in COEFFICIENTS:
        if n == "CDstall":
            expected = base[n]  # sigma(alpha) only
        elif n == "CDgear":
            expected = qs * derivative(n) * p[f"scale.{n}"] * p["gear"]
        elif n in BIASED:
            expected = qs * ref_len[n] * (derivative(n) * p[f"scale.{n}"] + p[f"bias.{n}"])
        else:
            expected = base[n] * p[f"scale.{n}"]
            if n in ADOT_TERMS:
                expected *= f["adot"] / base["adot"]
            if n == "CDi":
                expected *= (f["cl"] / base["cl"]) ** 2
        assert f[n] == pytest.approx(expected, rel=1e-9, abs=1e-9), n
    lift_changes = any(p[f"scale.{n}"] != 1.0 for n in LIFT_SCALES)
    assert (f["lift"] != pytest.approx(base["lift"], rel=1e-12)) == lift_changes


def test_damaged_tail_changes_pitch_moment_and_drag_not_roll_or_yaw(sim, design_trim):
    tp = design_trim  # beta ~ 0, p = q = r = 0
    base, f = _pair(sim, "damaged_tail", tp.state, tp.controls)
    l, m, n = P.AERO_MOMENT_BODY
    drag = P.AERO_FORCE_WIND[0]
    assert abs(f[m] - base[m]) > 100.0  # ft lbf
    assert f[drag] > base[drag] * 1.1  # 1.2 CD0, 1.2 CDde
    assert f[l] == pytest.approx(base[l], abs=1e-9)
    assert f[n] == pytest.approx(base[n], abs=1e-9)
    assert f[P.AERO_FORCE_WIND[1]] == pytest.approx(base[P.AERO_FORCE_WIND[1]], abs=1e-9)
    assert f["Cm0"] == pytest.approx(-0.01 * base["qbar"] * AIRFRAME.geometry.wing_area_ft2
                                     * AIRFRAME.geometry.chord_ft, rel=1e-9)


def test_broken_aileron_changes_roll_moment_only(sim, design_trim):
    tp = design_trim
    base, f = _pair(sim, "broken_aileron", tp.state, tp.controls)
    l, m, n = P.AERO_MOMENT_BODY
    qsb = base["qbar"] * AIRFRAME.geometry.wing_area_ft2 * AIRFRAME.geometry.span_ft
    # at trim the aileron is ~0: the roll moment change is the parasitic Cl0 = 0.005 less half the aileron's
    expected = 0.005 * qsb - 0.5 * base["Clda"]
    assert f[l] - base[l] == pytest.approx(expected, rel=1e-6)
    assert f[m] == pytest.approx(base[m], abs=1e-9)
    assert f[n] == pytest.approx(base[n], abs=1e-9)
    for prop in P.AERO_FORCE_WIND:
        assert f[prop] == pytest.approx(base[prop], abs=1e-9), prop


def test_broken_aileron_halves_aileron_roll_power(sim):
    _, f0 = _pair(sim, "broken_aileron", RICH_STATE, Controls(aileron=0.0, elevator=-0.02, throttle=0.6))
    base, f1 = _pair(sim, "broken_aileron", RICH_STATE, Controls(aileron=0.5, elevator=-0.02, throttle=0.6))
    l = P.AERO_MOMENT_BODY[0]
    assert f1["Clda"] == pytest.approx(0.5 * base["Clda"], rel=1e-12)
    assert f1[l] - f0[l] == pytest.approx(0.5 * base["Clda"], rel=1e-9)


@pytest.mark.parametrize("command", [-1.0, 0.0, 0.25, 1.0])
def test_jammed_rudder_holds_its_position_whatever_the_command(sim, design_trim, command):
    c = design_trim.controls.as_dict() | {"rudder": command}
    sim.initialize(design_trim.state, Controls(**c), faulted("jammed_rudder"))
    assert sim.get(P.surface_pos_norm("rudder")) == pytest.approx(0.6, abs=1e-12)
    assert sim.get(P.surface_pos_rad("rudder")) == pytest.approx(math.radians(15.0), rel=1e-9)
    sim.set_controls(np.array([c["aileron"], c["elevator"], -command, c["throttle"]]))
    for _ in range(3):
        sim.advance()
        assert sim.get(P.surface_pos_norm("rudder")) == pytest.approx(0.6, abs=1e-12)


@pytest.mark.parametrize(("command", "position"), [(1.0, 0.05), (-1.0, -0.05), (0.02, 0.02)])
def test_saturated_elevator_is_clipped_to_5_percent(sim, design_trim, command, position):
    c = design_trim.controls.as_dict() | {"elevator": command}
    sim.initialize(design_trim.state, Controls(**c), faulted("saturated_elevator"))
    assert sim.get(P.surface_pos_norm("elevator")) == pytest.approx(position, abs=1e-12)
    for _ in range(3):
        sim.advance()
    assert sim.get(P.surface_pos_norm("elevator")) == pytest.approx(position, abs=1e-12)
    assert sim.get(P.surface_cmd_norm("elevator")) == command  # the command itself is not touched


def test_landing_gear_adds_three_times_gear_drag(sim, design_trim):
    base, f = _pair(sim, "landing_gear", design_trim.state, design_trim.controls)
    qs = base["qbar"] * AIRFRAME.geometry.wing_area_ft2
    delta = 3.0 * derivative("CDgear") * qs
    drag = P.AERO_FORCE_WIND[0]  # JSBSim reports drag positive along wind x
    assert base["CDgear"] == 0.0
    assert f["CDgear"] == pytest.approx(delta, rel=1e-12)
    assert f[drag] - base[drag] == pytest.approx(delta, rel=1e-9)
    for prop in P.AERO_FORCE_WIND[1:] + P.AERO_MOMENT_BODY:
        assert f[prop] == pytest.approx(base[prop], abs=1e-9), prop


def test_shifted_cg_moves_the_cg_by_the_documented_amounts(sim, design_trim):
    sim.initialize(design_trim.state, design_trim.controls, {})
    cg0 = np.array([sim.get(P.CG_X_IN), sim.get(P.CG_Y_IN), sim.get(P.CG_Z_IN)])
    w0, m0 = sim.get(P.WEIGHT_LBS), sim.get(P.MASS_SLUG)
    sim.initialize(design_trim.state, design_trim.controls, faulted("shifted_cg"))
    cg = np.array([sim.get(P.CG_X_IN), sim.get(P.CG_Y_IN), sim.get(P.CG_Z_IN)])
    # structural frame (x aft, y right, z up): 0.2 * c/2 aft, 0.4 * 12 in right, -0.3 * 12 in in z
    np.testing.assert_allclose(cg - cg0, [6.84, 4.8, -3.6], atol=1e-9)
    assert sim.get(P.WEIGHT_LBS) == pytest.approx(w0, rel=1e-12)
    assert sim.get(P.MASS_SLUG) == pytest.approx(m0, rel=1e-12)


def test_shifted_cg_adds_the_moment_of_the_aero_force_about_the_new_cg(sim, design_trim):
    base, f = _pair(sim, "shifted_cg", design_trim.state, design_trim.controls)
    for prop in P.AERO_FORCE_BODY + P.AERO_FORCE_WIND:
        assert f[prop] == pytest.approx(base[prop], abs=1e-9), prop
    # arm from the new CG to the aero reference point, body axes (x fwd, y right, z down), ft
    arm = np.array([6.84, -4.8, -3.6]) / 12.0
    force = np.array([base[p] for p in P.AERO_FORCE_BODY])
    expected = np.array([base[p] for p in P.AERO_MOMENT_BODY]) + np.cross(arm, force)
    np.testing.assert_allclose([f[p] for p in P.AERO_MOMENT_BODY], expected, rtol=1e-6, atol=1e-6)


def test_weight_scale_changes_weight_not_cg(sim, design_trim):
    sim.initialize(design_trim.state, design_trim.controls, {"weight": 0.7})
    assert sim.get(P.WEIGHT_LBS) == pytest.approx(0.7 * AIRFRAME.mass.weight_lbs, rel=1e-12)
    assert sim.get(P.CG_X_IN) == pytest.approx(AIRFRAME.geometry.cg_x_in, abs=1e-9)
    assert sim.get(P.CG_Y_IN) == pytest.approx(AIRFRAME.geometry.cg_y_in, abs=1e-9)
    assert sim.get(P.CG_Z_IN) == pytest.approx(AIRFRAME.geometry.cg_z_in, abs=1e-9)


@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_severity_zero_is_nominal_and_one_is_the_scenario(name):
    sc = get_scenario(name)
    zero = sc.at_severity(0.0)
    assert set(zero) == set(sc.parameters)
    for k, v in zero.items():
        assert v == pytest.approx(parameters.DEFAULTS[k], abs=1e-15), k
    full = sc.at_severity(1.0)
    assert set(full) == set(sc.parameters)
    for k, v in full.items():
        assert v == pytest.approx(sc.parameters[k], abs=1e-15), k
    assert sc.at_severity(2.0) == full and sc.at_severity(-1.0) == zero  # clamped


def test_half_severity_interpolates_and_engages_a_jam():
    assert get_scenario("broken_aileron").at_severity(0.5) == pytest.approx({"scale.Clda": 0.75, "bias.Cl0": 0.0025})
    assert get_scenario("saturated_elevator").at_severity(0.5) == pytest.approx(
        {"elevator.min_norm": -0.525, "elevator.max_norm": 0.525})
    jam = get_scenario("jammed_rudder").at_severity(0.5)
    assert jam == pytest.approx({"rudder.jam": 1.0, "rudder.jam_norm": 0.3})
    assert get_scenario("jammed_rudder").at_severity(1e-6)["rudder.jam"] == 1.0


def test_compose_multiplies_scales_adds_biases_replaces_the_rest():
    base = {"scale.Clda": 0.8, "bias.Cl0": -0.01, "cg.x": 1.1, "weight": 0.9, "gear": 0.0, "elevator.max_norm": 0.9}
    out = parameters.compose(base, {"scale.Clda": 0.5, "bias.Cl0": 0.005, "cg.x": 1.2, "weight": 1.1, "gear": 1.0,
                                    "elevator.max_norm": 0.05})
    assert out == pytest.approx({"scale.Clda": 0.4, "bias.Cl0": -0.005, "cg.x": 1.32, "weight": 0.99, "gear": 1.0,
                                 "elevator.max_norm": 0.05})
    assert base["scale.Clda"] == 0.8  # not modified in place
    with pytest.raises(UnknownParameterError):
        parameters.compose(base, {"scale.Bogus": 1.0})


@pytest.mark.parametrize("name", ALL_SCENARIO_NAMES)
def test_every_scenario_validates_on_the_extreme_randomized_airframe(name):
    from plant.randomization import PAPER_TABLE

    for pick in (0, 1):  # all lows, all highs
        airframe = {n: (row.low, row.high)[pick] for row in PAPER_TABLE for n in row.names}
        parameters.validate(parameters.compose(airframe, get_scenario(name).parameters))


def test_unknown_scenario_error_lists_the_known_ones():
    with pytest.raises(UnknownScenarioError) as info:
        get_scenario("wing_off")
    for name in ALL_SCENARIO_NAMES:
        assert name in str(info.value)


# ------------------------------------------------------------------------ held-out faults

def test_held_out_faults_are_apart_from_the_matrix_and_validation():
    from training.validate import validate_student

    assert not set(HELD_OUT_SCENARIOS) & set(SCENARIOS)
    assert ALL_SCENARIO_NAMES == SCENARIO_NAMES + tuple(HELD_OUT_SCENARIOS) + tuple(ENGINE_ACTUATOR_SCENARIOS)
    assert validate_student.__defaults__[1] == SCENARIO_NAMES  # training validation never flies them
    for name, sc in HELD_OUT_SCENARIOS.items():
        assert get_scenario(name) is sc and sc.parameters and sc.notes


def _outside_training(name: str) -> bool:
    """Some parameter of the fault lies outside what any training draw (the paper's table) reaches,
    or it acts on something the table never touches (a jam, a travel limit)."""
    from plant.randomization import PAPER_TABLE

    ranges = {n: (row.low, row.high) for row in PAPER_TABLE for n in row.names}
    for n, v in get_scenario(name).parameters.items():
        if n not in ranges:
            return True
        lo, hi = ranges[n]
        base = 0.0 if n.startswith("bias.") else 1.0
        if not lo <= v <= hi and not (n.startswith("bias.") and lo <= base + v <= hi):
            return True
    return False


@pytest.mark.parametrize("name", HELD_OUT_SCENARIOS)
def test_held_out_fault_is_outside_the_training_distribution(name):
    assert _outside_training(name)


def test_jammed_aileron_holds_3_deg_whatever_the_command(sim, design_trim):
    c = design_trim.controls.as_dict() | {"aileron": -1.0}
    sim.initialize(design_trim.state, Controls(**c), faulted("jammed_aileron"))
    for _ in range(3):
        sim.advance()
        assert sim.get(P.surface_pos_rad("aileron")) == pytest.approx(math.radians(3.0), rel=1e-9)


def test_aileron_travel_limit_clips_the_command(sim, design_trim):
    c = design_trim.controls.as_dict() | {"aileron": 1.0}
    sim.initialize(design_trim.state, Controls(**c), faulted("aileron_travel_limit"))
    assert sim.get(P.surface_pos_norm("aileron")) == pytest.approx(0.10, abs=1e-12)
