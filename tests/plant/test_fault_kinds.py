"""Engine and actuator fault kinds (issue 13): each one's effect on the JSBSim plant, its severity and
schedule semantics, and defaults that leave the nominal aircraft exactly as it was."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from plant import parameters
from plant import properties as P
from plant.aircraft_data import AILERON_STATION, AIRCRAFT_XML, FLOAT_RATIO, SURFACES
from plant.faults import ENGINE_ACTUATOR_SCENARIOS, get_scenario
from plant.schedule import Event, FaultSchedule, Setpoints
from plant.sim import Controls, InitialState, Simulator
from plant.trim import trim

_SURF = {s.name: s for s in SURFACES}
STATE = InitialState(h_ft=10000.0, u_fps=300.0, v_fps=15.0, w_fps=20.0, p_rad_s=0.2)
CONTROLS = Controls(aileron=0.0, elevator=0.0, rudder=0.0, throttle=0.6)


def faulted(name: str, severity: float = 1.0) -> dict[str, float]:
    return parameters.compose(parameters.DEFAULTS, get_scenario(name).at_severity(severity))


def _surface_after(sim, surface: str, command: float, steps: int) -> list[float]:
    """Surface position after each of ``steps`` control periods of a step command."""
    a = {"aileron": 0.0, "elevator": 0.0, "rudder": 0.0, "throttle": 0.6} | {surface: command}
    sim.set_controls(np.array([a["aileron"], a["elevator"], a["rudder"], a["throttle"]]))
    out = []
    for _ in range(steps):
        sim.advance()
        out.append(sim.get(P.surface_pos_norm(surface)))
    return out


def test_defaults_write_what_the_aircraft_file_declares():
    """The nominal parameter set writes into JSBSim exactly the values the aircraft file starts with, so a
    campaign without the new faults flies as it did before them."""
    xml = AIRCRAFT_XML.read_text()
    declared = {m[1]: float(m[0]) for m in re.findall(r'<property value="([^"]+)">([^<]+)</property>', xml)}
    writes = parameters.property_writes(parameters.DEFAULTS)
    for s in _SURF:
        for prop in (P.surface_rate_limit_norm_s(s), P.surface_lag_rad_s(s), P.surface_float_active(s),
                     P.surface_runaway_active(s), P.surface_runaway_pos_norm(s)):
            assert writes[prop] == declared[prop], prop
    assert writes[P.THRUST_SCALE] == declared[P.THRUST_SCALE] == 1.0
    assert f"<rate_limit>{P.surface_rate_limit_norm_s('elevator')}</rate_limit>" in xml


def test_thrust_loss_halves_the_thrust_and_engine_out_removes_it(sim):
    thrust = {}
    for name in ("nominal", "thrust_loss", "engine_out"):
        sim.initialize(STATE, CONTROLS, faulted(name))
        sim.advance()
        thrust[name] = sim.get(P.THRUST_LBS)
    assert thrust["nominal"] > 300.0
    assert thrust["thrust_loss"] == pytest.approx(0.5 * thrust["nominal"], rel=1e-6)  # same throttle, ~ same air
    assert thrust["engine_out"] == 0.0
    assert faulted("thrust_loss", 0.5)["engine.thrust_scale"] == pytest.approx(0.75)  # a severity ramps it


def test_engine_out_at_half_severity_is_still_out():
    assert get_scenario("engine_out").at_severity(0.5) == {"engine.out": 1.0}
    assert parameters.thrust_factor(faulted("engine_out", 0.5)) == 0.0


def test_slow_elevator_moves_at_a_tenth_of_its_rate(sim):
    rate = _SURF["elevator"].rate_limit_norm_s
    sim.initialize(STATE, CONTROLS, {})
    fast = _surface_after(sim, "elevator", 0.5, 2)
    sim.initialize(STATE, CONTROLS, faulted("slow_elevator"))
    slow = _surface_after(sim, "elevator", 0.5, 5)
    assert fast[0] == pytest.approx(rate * 0.1, rel=0.02)  # nominal: 60 deg/s for 0.1 s
    for k, x in enumerate(slow, start=1):  # 6 deg/s: 0.024 per control period, linear (rate-limited)
        assert x == pytest.approx(0.1 * rate * 0.1 * k, rel=0.02), k


def test_sluggish_aileron_lags_with_a_tenth_of_its_bandwidth(sim):
    """A step of 0.05 (below the rate limit for the lag's whole rise) rises as 1 - exp(-t / tau)."""
    tau = 1.0 / (0.1 * _SURF["aileron"].lag_rad_s)  # 0.5 s
    sim.initialize(STATE, CONTROLS, faulted("sluggish_aileron"))
    x = _surface_after(sim, "aileron", 0.05, 10)
    for k in (2, 5, 10):
        assert x[k - 1] == pytest.approx(0.05 * (1.0 - math.exp(-0.1 * k / tau)), rel=0.02), k
    sim.initialize(STATE, CONTROLS, {})
    tau0 = 1.0 / _SURF["aileron"].lag_rad_s  # nominal: 0.05 s, 98 % there after 0.2 s
    assert _surface_after(sim, "aileron", 0.05, 2)[1] == pytest.approx(0.05 * (1.0 - math.exp(-0.2 / tau0)), rel=0.02)


@pytest.mark.parametrize("command", [-1.0, 0.0, 0.7])
def test_floating_rudder_trails_with_the_sideslip_whatever_the_command(sim, command):
    sim.initialize(STATE, CONTROLS, faulted("floating_rudder"))
    pos = _surface_after(sim, "rudder", command, 3)[-1]
    beta = sim.get(P.BETA_RAD)
    assert beta > 0.02
    # one JSBSim frame behind the sideslip it reads (the FCS runs before the aerodynamics)
    assert pos == pytest.approx(FLOAT_RATIO * beta / math.radians(_SURF["rudder"].max_deflection_deg), rel=0.02)


def test_floating_elevator_and_ailerons_follow_alpha_and_roll_rate():
    """Frame by frame: the FCS of a frame reads the flow of the frame before (it runs before the
    aerodynamics)."""
    with Simulator(substeps=1) as sim:
        sim.initialize(STATE, CONTROLS, {})
        sim.set_parameters({"elevator.float": 1.0, "aileron.float": 1.0})
        for _ in range(3):
            alpha, p, b_over_2v = sim.get(P.ALPHA_RAD), sim.get(P.P_RAD_S), sim.get("aero/bi2vel")
            sim.advance()
            de = sim.get(P.surface_pos_norm("elevator"))
            da = sim.get(P.surface_pos_norm("aileron"))
            assert de == pytest.approx(-FLOAT_RATIO * alpha / math.radians(25.0), rel=1e-9)  # trailing edge up
            assert da == pytest.approx(FLOAT_RATIO * AILERON_STATION * p * b_over_2v / math.radians(20.0), rel=1e-9)
            assert np.sign(da) == np.sign(p)  # the down-going wing's aileron floats up: less roll damping


def test_rudder_runaway_runs_to_its_stop_at_the_rate_limit_and_stays(sim):
    rate = _SURF["rudder"].rate_limit_norm_s  # 2.4 per s
    sim.initialize(STATE, CONTROLS, {})
    sim.set_parameters(faulted("rudder_runaway"))  # a fault in flight (at initialize the actuator starts there)
    x = _surface_after(sim, "rudder", -0.5, 6)
    assert x[0] == pytest.approx(rate * 0.1, rel=0.02) and x[1] == pytest.approx(rate * 0.2, rel=0.02)
    assert x[-1] == pytest.approx(1.0, abs=1e-3)
    assert sim.get(P.surface_cmd_norm("rudder")) == -0.5  # the command is not what moves it
    half = faulted("rudder_runaway", 0.5)
    assert half["rudder.runaway"] == 1.0 and half["rudder.runaway_norm"] == 0.5  # a partial runaway


def test_runaway_is_clipped_by_the_travel_limits(sim):
    sim.initialize(STATE, CONTROLS, {"rudder.runaway": 1.0, "rudder.runaway_norm": 1.0, "rudder.max_norm": 0.3})
    assert _surface_after(sim, "rudder", 0.0, 8)[-1] == pytest.approx(0.3, abs=1e-12)


def test_a_scheduled_engine_out_switches_on_and_clears():
    """Onset and clear through the fault-schedule block, as for every fault."""
    sched = FaultSchedule([Event(1.0, "fault_on", scenario="engine_out"), Event(2.0, "fault_off")], 0.1)
    sched.reset(Setpoints(10000.0, 0.0, 300.0))
    outs = {k: sched.update(k) for k in (9, 10, 19, 20)}
    assert outs[9].fault_overrides == {} and outs[10].fault_overrides == {"engine.out": 1.0}
    assert outs[19].fault_active and outs[20].fault_overrides == {} and not outs[20].fault_active


def test_switch_with_value_zero_never_engages():
    sc = get_scenario("rudder_runaway")
    assert sc.at_severity(0.0)["rudder.runaway"] == 0.0
    from plant.faults import FaultScenario

    off = FaultScenario("x", "x", "", parameters=__import__("types").MappingProxyType({"rudder.float": 0.0}))
    assert off.at_severity(1.0) == {"rudder.float": 0.0}


@pytest.mark.parametrize(("name", "value"), [("engine.thrust_scale", 1.6), ("engine.thrust_scale", -0.1),
                                             ("elevator.rate_scale", 0.0), ("rudder.lag_scale", 1.5),
                                             ("rudder.runaway_norm", 1.2), ("aileron.float", 2.0)])
def test_out_of_range_values_are_refused(name, value):
    from plant.errors import InvalidValueError

    with pytest.raises(InvalidValueError, match=re.escape(name)):
        parameters.validate({name: value})


def test_trim_models_thrust_loss_and_a_runaway_held_at_its_stop():
    nominal = trim(14000.0, 300.0)
    weak = trim(14000.0, 300.0, "thrust_loss")
    assert weak.controls.throttle == pytest.approx(2.0 * nominal.controls.throttle, rel=0.02)
    held = trim(14000.0, 300.0, params={"rudder.runaway": 1.0, "rudder.runaway_norm": 0.1})
    assert held.controls.rudder == 0.1 and abs(math.degrees(held.beta_rad)) > 0.5  # flown in a slip


def test_every_engine_actuator_scenario_has_notes_on_its_jsbsim_model():
    for name, sc in ENGINE_ACTUATOR_SCENARIOS.items():
        assert "JSBSim" in sc.notes, name
        assert get_scenario(name) is sc
