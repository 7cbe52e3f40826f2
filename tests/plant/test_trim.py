"""casadi trim: verified in a fresh JSBSim for every scenario, refused with a reason where none exists."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from plant import properties as P
from plant.errors import EnvelopeError, TrimError, UnknownScenarioError
from plant.faults import SCENARIO_NAMES
from plant.sim import S, Simulator
from plant.trim import (
    HDOT_TOL_FPS,
    LIN_INPUT_NAMES,
    LIN_STATE_NAMES,
    TOLERANCES,
    Configuration,
    model_xdot,
    read_configuration,
    trim,
)

# Feasible points per scenario (2-3 each, where the scenario trims; see the infeasible cases below).
FEASIBLE = [
    ("nominal", 14000.0, 310.0),
    ("nominal", 4000.0, 360.0),
    ("nominal", 24000.0, 260.0),
    ("jammed_rudder", 14000.0, 310.0),
    ("jammed_rudder", 24000.0, 260.0),
    ("broken_aileron", 14000.0, 310.0),
    ("broken_aileron", 4000.0, 360.0),
    ("saturated_elevator", 4000.0, 260.0),
    ("saturated_elevator", 24000.0, 360.0),
    ("landing_gear", 4000.0, 260.0),
    ("landing_gear", 24000.0, 260.0),
    ("shifted_cg", 14000.0, 310.0),
    ("shifted_cg", 24000.0, 260.0),
    ("damaged_tail", 14000.0, 310.0),
    ("damaged_tail", 4000.0, 360.0),
    ("damaged_wing", 14000.0, 310.0),
    ("damaged_wing", 24000.0, 360.0),
]
JSON_KEYS = {"scenario", "controls", "state", "residuals"}  # DESIGN.md, `workflows trim --json`


def _ids(case) -> str:
    return f"{case[0]}-h{case[1]:g}-v{case[2]:g}"


def test_feasible_table_covers_every_scenario():
    assert {c[0] for c in FEASIBLE} == set(SCENARIO_NAMES)


@pytest.mark.parametrize("case", FEASIBLE, ids=_ids)
def test_trim_verifies_in_a_fresh_jsbsim(trimmed, case):
    scenario, h, vt = case
    tp = trimmed(h, vt, scenario)
    with Simulator() as sim:  # independent of the residuals the trim reports about itself
        sim.initialize(tp.state, tp.controls, tp.params)
        measured = {
            "udot_ft_s2": sim.get(P.UDOT_FT_S2),
            "vdot_ft_s2": sim.get(P.VDOT_FT_S2),
            "wdot_ft_s2": sim.get(P.WDOT_FT_S2),
            "pdot_deg_s2": math.degrees(sim.get(P.PDOT_RAD_S2)),
            "qdot_deg_s2": math.degrees(sim.get(P.QDOT_RAD_S2)),
            "rdot_deg_s2": math.degrees(sim.get(P.RDOT_RAD_S2)),
        }
        x = sim.read_state()
    for k, tol in TOLERANCES.items():
        assert abs(measured[k]) < tol, (k, measured[k])
        assert tp.residuals[k] == pytest.approx(measured[k], abs=1e-9), k
    assert abs(x[S["hdot_fps"]]) < HDOT_TOL_FPS and abs(tp.hdot_fps) < HDOT_TOL_FPS
    assert x[S["h_ft"]] == pytest.approx(h, abs=1e-6)
    assert x[S["vt_fps"]] == pytest.approx(vt, rel=1e-9)
    assert tp.scenario == scenario


@pytest.mark.parametrize("case", FEASIBLE, ids=_ids)
def test_trim_controls_respect_the_scenario_limits(trimmed, case):
    tp = trimmed(case[1], case[2], case[0])
    p, c = tp.params, tp.controls
    for s in P.SURFACE_NAMES:
        assert p[f"{s}.min_norm"] - 1e-9 <= getattr(c, s) <= p[f"{s}.max_norm"] + 1e-9, s
    assert 0.0 <= c.throttle <= 1.0
    if case[0] == "saturated_elevator":
        assert abs(c.elevator) <= 0.05 + 1e-9
    if case[0] != "jammed_rudder":  # no jam: a trim needs at most 5 deg of sideslip or bank
        assert abs(tp.beta_rad) <= math.radians(5.0) + 1e-9
        assert abs(tp.state.phi_rad) <= math.radians(5.0) + 1e-9


def test_nominal_trim_is_wings_level_without_sideslip(design_trim):
    assert abs(design_trim.beta_rad) < math.radians(0.2)
    assert abs(design_trim.state.phi_rad) < math.radians(0.2)
    assert design_trim.state.p_rad_s == design_trim.state.q_rad_s == design_trim.state.r_rad_s == 0.0


@pytest.mark.parametrize(("h", "vt"), [(14000.0, 310.0), (24000.0, 260.0)])
def test_jammed_rudder_trims_with_the_rudder_at_the_jam(trimmed, h, vt):
    tp = trimmed(h, vt, "jammed_rudder")
    assert tp.controls.rudder == pytest.approx(15.0 / 25.0, abs=1e-12)
    assert abs(tp.beta_rad) > math.radians(1.0) or abs(tp.state.phi_rad) > math.radians(1.0)
    with Simulator() as sim:
        sim.initialize(tp.state, tp.controls, tp.params)
        assert sim.get(P.surface_pos_norm("rudder")) == pytest.approx(0.6, abs=1e-12)


def test_trim_is_the_same_point_whatever_the_heading(design_trim):
    tp = trim(14000.0, 310.0, psi_rad=1.0)
    assert tp.state.psi_rad == 1.0
    np.testing.assert_allclose(tp.controls.as_array(), design_trim.controls.as_array(), atol=1e-4)
    # JSBSim's Earth rotates: the Coriolis force of an eastward component moves alpha by ~0.003 deg
    assert tp.alpha_rad == pytest.approx(design_trim.alpha_rad, abs=math.radians(0.05))


def test_trim_on_a_randomized_airframe_uses_its_parameters():
    tp = trim(14000.0, 310.0, params={"weight": 0.8, "scale.CLalpha": 0.7})
    assert tp.params["weight"] == 0.8 and tp.params["scale.CLalpha"] == 0.7
    assert max(abs(v) / TOLERANCES[k] for k, v in tp.residuals.items()) < 1.0


def test_configuration_vector_has_one_layout(design_trim):
    """The trim problem takes the configuration as numbers: as_vector and from_vector share one
    layout that covers every field, so a field added to Configuration cannot be dropped or shifted."""
    with Simulator() as sim:
        sim.initialize(design_trim.state, design_trim.controls, design_trim.params)
        cfg = read_configuration(sim)
    v = cfg.as_vector()
    assert len(v) == Configuration.size() == 12
    assert Configuration.from_vector(v) == cfg
    assert [name for name, _ in Configuration.layout()] == list(Configuration.__dataclass_fields__)
    assert v[0] == cfg.mass_slug and v[1:4] == list(cfg.cg_in) and v[-1] == cfg.radius_ft
    with pytest.raises(ValueError, match="12 entries, got 11"):
        Configuration.from_vector(v[:-1])


def test_casadi_model_is_balanced_at_the_trim(design_trim):
    tp = design_trim
    with Simulator() as sim:
        sim.initialize(tp.state, tp.controls, tp.params)
        cfg = read_configuration(sim)
    xdot = model_xdot(tp.state, tp.controls, tp.params, cfg)
    assert np.max(np.abs(xdot[:3])) < TOLERANCES["udot_ft_s2"]
    assert np.max(np.abs(np.degrees(xdot[3:6]))) < TOLERANCES["pdot_deg_s2"]
    assert abs(xdot[9]) < HDOT_TOL_FPS


def test_trim_without_polish_verifies_in_jsbsim():
    tp = trim(14000.0, 310.0, polish=False)
    assert abs(tp.residuals["wdot_ft_s2"]) < TOLERANCES["wdot_ft_s2"]


INFEASIBLE = [
    ("saturated_elevator", 4000.0, 360.0, "elevator"),
    ("landing_gear", 14000.0, 310.0, "throttle"),
    ("jammed_rudder", 4000.0, 360.0, "bank"),
]


@pytest.mark.parametrize(("scenario", "h", "vt", "what"), INFEASIBLE, ids=[c[0] for c in INFEASIBLE])
def test_infeasible_trim_names_what_saturates(scenario, h, vt, what):
    with pytest.raises(TrimError) as info:
        trim(h, vt, scenario)
    msg = str(info.value)
    assert what in msg
    assert repr(scenario) in msg and f"h={h:g}" in msg and f"V_T={vt:g}" in msg


@pytest.mark.parametrize(
    ("h", "vt", "what"),
    [(3999.0, 300.0, "altitude"), (24001.0, 300.0, "altitude"), (14000.0, 259.0, "airspeed"),
     (14000.0, 361.0, "airspeed"), (math.nan, 300.0, "altitude"), (14000.0, math.inf, "airspeed")],
)
def test_out_of_envelope_raises_envelope_error(h, vt, what):
    with pytest.raises(EnvelopeError, match=what):
        trim(h, vt)


def test_unknown_scenario_lists_the_known_ones():
    with pytest.raises(UnknownScenarioError) as info:
        trim(14000.0, 310.0, "bird_strike")
    msg = str(info.value)
    assert "'bird_strike'" in msg
    for name in SCENARIO_NAMES:
        assert name in msg
    assert isinstance(info.value, KeyError)


def test_to_json_is_serializable_with_the_design_keys(design_trim):
    d = json.loads(json.dumps(design_trim.to_json()))
    assert JSON_KEYS <= set(d)
    assert d["scenario"] == "nominal"
    assert set(d["residuals"]) == set(TOLERANCES)
    assert set(d["controls"]) == {"aileron", "elevator", "rudder", "throttle"}
    assert {"h_ft", "u_fps", "w_fps", "theta_rad", "alpha_rad", "beta_rad"} <= set(d["state"])
    lin = d["linearization"]
    assert lin["state_names"] == list(LIN_STATE_NAMES) and lin["input_names"] == list(LIN_INPUT_NAMES)
    assert np.array(lin["A"]).shape == (10, 10) and np.array(lin["B"]).shape == (10, 4)
    assert "linearization" not in design_trim.to_json(with_matrices=False)


def test_verification_failure_names_the_largest_residual(monkeypatch):
    import plant.trim as T

    polished = {"done": False}
    real_polish, real_residuals = T._polish, T.jsbsim_residuals

    def polish(*args, **kwargs):
        out = real_polish(*args, **kwargs)
        polished["done"] = True
        return out

    def residuals(*args, **kwargs):  # the final verification sees an rdot of 1 deg/s^2 (twice its tolerance)
        r, hdot = real_residuals(*args, **kwargs)
        if polished["done"]:
            r = r | {"rdot_deg_s2": r["rdot_deg_s2"] + 1.0}
        return r, hdot

    monkeypatch.setattr(T, "_polish", polish)
    monkeypatch.setattr(T, "jsbsim_residuals", residuals)
    with pytest.raises(TrimError) as info:
        T.trim(14000.0, 310.0)
    assert "rdot_deg_s2" in str(info.value)
    assert "largest remaining imbalance: rdot" in str(info.value)


def test_built_problem_is_shared_by_configurations_and_keeps_no_state():
    """The NLP is built once per structure (which surfaces are jammed) and takes the configuration
    and the point as inputs: a trim after others of the same structure equals the trim from a
    freshly built problem, and a new structure gets its own problem."""
    import plant.trim as trim_module

    point = ("shifted_cg", 9000.0, 290.0, {"scale.CLalpha": 0.95, "weight": 1.05})
    trim(14000.0, 310.0, "nominal")
    trim(6000.0, 340.0, "damaged_wing")
    after_others = trim(point[1], point[2], point[0], point[3])
    structures = set(trim_module._PROBLEMS)
    trim(14000.0, 310.0, "jammed_rudder")
    jammed = tuple(n == "rudder.jam" for n in trim_module._STRUCTURAL)
    assert len(trim_module._PROBLEMS) == len(structures) + (1 if jammed not in structures else 0)
    trim_module._PROBLEMS.clear()
    fresh = trim(point[1], point[2], point[0], point[3])
    np.testing.assert_allclose(after_others.controls.as_array(), fresh.controls.as_array(), atol=1e-9)
    np.testing.assert_allclose(after_others.A, fresh.A, atol=1e-9)
    assert (after_others.alpha_rad, after_others.beta_rad) == pytest.approx((fresh.alpha_rad, fresh.beta_rad),
                                                                             abs=1e-12)


def test_configuration_is_read_once_per_airframe_and_altitude(monkeypatch):
    """The trim reads JSBSim's configuration at (airframe, altitude) and keeps it: at that altitude
    it reads the same bit for bit whatever the airspeed, heading and attitude of the state, and a
    trim with a kept configuration equals one that reads it afresh (the teacher's retries of a failed
    trim ask three airspeeds at one altitude)."""
    import plant.trim as trim_module
    from plant import parameters
    from plant.sim import Controls, InitialState

    full = parameters.validate({"weight": 0.8, "cg.x": 1.1, "cg.z": 0.9})
    for h in (900.0, 14000.0, 23500.0):
        reads = []
        for u, psi, theta in ((180.0, -2.5, 0.15), (420.0, 1.0, -0.1), (300.0, 0.0, 0.0)):
            with Simulator() as sim:
                sim.initialize(InitialState(h_ft=h, u_fps=u, psi_rad=psi, theta_rad=theta), Controls(), full)
                reads.append(read_configuration(sim))
        assert reads[0] == reads[1] == reads[2]
        assert trim_module._configuration(full, h) == reads[0]
    assert trim_module._configuration(full, 14000.0) != trim_module._configuration(parameters.validate({}), 14000.0)

    trim_module._CONFIGURATIONS.clear()
    fresh = trim(9000.0, 290.0, params={"weight": 0.9})
    news = []
    monkeypatch.setattr(trim_module, "Simulator", lambda *a, **k: news.append(1) or Simulator(*a, **k))
    kept = trim(9000.0, 290.0, params={"weight": 0.9})  # read again: the kept configuration
    assert np.array_equal(kept.A, fresh.A) and np.array_equal(kept.B, fresh.B)
    assert kept.controls == fresh.controls and kept.residuals == fresh.residuals
    assert len(news) == 1  # the verification's JSBSim only: the configuration was not read again
    for i in range(trim_module._CONFIGURATIONS_KEPT + 5):
        trim_module._configuration(parameters.validate({}), 1000.0 + i)
    assert len(trim_module._CONFIGURATIONS) == trim_module._CONFIGURATIONS_KEPT
