"""The fault-schedule block: events fire at the right control step, never early, never skipped."""

from __future__ import annotations

import math

import pytest

from plant.errors import InvalidValueError, UnknownScenarioError
from plant.faults import SCENARIO_NAMES, get_scenario
from plant.schedule import Event, FaultSchedule, Setpoints

START = Setpoints(h_ft=10000.0, psi_rad=0.0, vt_fps=300.0)


def test_grid_events_fire_at_step_round_t_over_dt_exactly():
    # 1,001 events at t = k / 10 (the decimal a user writes) and t = k * 0.1 (the float a loop makes)
    for make in (lambda k: k / 10, lambda k: k * 0.1):
        events = [Event(make(k), "setpoint", h_ft=float(k)) for k in range(1001)]
        sched = FaultSchedule(events, dt_s=0.1)
        out = sched.reset(START)
        assert out.setpoints.h_ft == 0.0 and len(out.fired) == 1
        for step in range(1, 1001):
            out = sched.update(step)
            assert len(out.fired) == 1 and out.fired[0].time_s == make(step), step
            assert out.setpoints.h_ft == float(step)
            assert step == round(out.fired[0].time_s / 0.1)


def test_off_grid_event_fires_at_the_next_step_not_earlier():
    sched = FaultSchedule([Event(2.31, "setpoint", vt_fps=320.0)], dt_s=0.1)
    sched.reset(START)
    fired_at = [k for k in range(1, 40) if sched.update(k).fired]
    assert fired_at == [24]


def test_late_update_fires_every_pending_event_once():
    sched = FaultSchedule([Event(1.0, "setpoint", h_ft=1.0), Event(2.0, "setpoint", h_ft=2.0)], dt_s=0.1)
    sched.reset(START)
    out = sched.update(30)
    assert [e.time_s for e in out.fired] == [1.0, 2.0] and out.setpoints.h_ft == 2.0
    assert sched.update(31).fired == []


def test_relative_setpoints_add_and_return():
    events = [
        Event(2.0, "setpoint", h_ft=1000.0, psi_rad=math.pi / 2, vt_fps=30.0, relative=True),
        Event(6.0, "setpoint", h_ft=-1000.0, psi_rad=-math.pi / 2, vt_fps=-30.0, relative=True),
    ]
    sched = FaultSchedule(events)
    sched.reset(START)
    sp = [sched.update(k).setpoints for k in range(1, 80)]
    assert sp[18] == START  # step 19
    assert sp[19] == Setpoints(11000.0, math.pi / 2, 330.0)  # step 20
    assert sp[59] == START


def test_absolute_setpoint_changes_only_what_it_names():
    sched = FaultSchedule([Event(0.5, "setpoint", psi_rad=1.0)])
    sched.reset(START)
    assert sched.update(5).setpoints == Setpoints(START.h_ft, 1.0, START.vt_fps)


def test_events_are_applied_in_time_order_whatever_the_list_order():
    sched = FaultSchedule([Event(2.0, "setpoint", h_ft=2.0), Event(1.0, "setpoint", h_ft=1.0)])
    sched.reset(START)
    assert sched.update(10).setpoints.h_ft == 1.0
    assert sched.update(20).setpoints.h_ft == 2.0


def test_fault_on_and_off():
    sched = FaultSchedule([Event(1.0, "fault_on", scenario="jammed_rudder"), Event(3.0, "fault_off")])
    out = sched.reset(START)
    assert (out.fault_name, out.fault_active, out.fault_overrides) == ("nominal", False, {})
    assert not sched.update(9).fault_active
    out = sched.update(10)
    assert out.fault_name == "jammed_rudder" and out.fault_active
    assert out.fault_overrides == dict(get_scenario("jammed_rudder").parameters)
    assert sched.update(29).fault_active
    out = sched.update(30)
    assert (out.fault_name, out.fault_active, out.fault_overrides) == ("nominal", False, {})


def test_fault_on_with_severity_and_a_fault_replacing_another():
    sched = FaultSchedule([Event(0.0, "fault_on", scenario="broken_aileron", severity=0.5),
                           Event(1.0, "fault_on", scenario="landing_gear")])
    out = sched.reset(START)
    assert out.fault_overrides == get_scenario("broken_aileron").at_severity(0.5)
    out = sched.update(10)
    assert out.fault_name == "landing_gear"
    assert out.fault_overrides == get_scenario("landing_gear").at_severity(1.0)  # broken aileron is gone


def test_reset_restarts_the_schedule():
    sched = FaultSchedule([Event(1.0, "fault_on", scenario="shifted_cg")])
    sched.reset(START)
    assert sched.update(10).fault_active
    assert not sched.reset(START).fault_active
    assert sched.update(10).fault_active


def test_unknown_scenario_is_refused_with_the_known_names():
    with pytest.raises(UnknownScenarioError) as info:
        Event(1.0, "fault_on", scenario="engine_fire")
    assert "engine_fire" in str(info.value)
    assert all(n in str(info.value) for n in SCENARIO_NAMES)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"time_s": math.nan, "kind": "setpoint", "h_ft": 1.0}, "time_s"),
        ({"time_s": math.inf, "kind": "setpoint", "h_ft": 1.0}, "time_s"),
        ({"time_s": -0.1, "kind": "setpoint", "h_ft": 1.0}, "time_s"),
        ({"time_s": 1.0, "kind": "fault_on", "scenario": "jammed_rudder", "severity": 1.5}, "severity"),
        ({"time_s": 1.0, "kind": "fault_on", "scenario": "jammed_rudder", "severity": -0.1}, "severity"),
        ({"time_s": 1.0, "kind": "fault_on", "scenario": "jammed_rudder", "severity": math.nan}, "severity"),
        ({"time_s": 1.0, "kind": "fault_on"}, "scenario"),
        ({"time_s": 1.0, "kind": "explode"}, "explode"),
        ({"time_s": 1.0, "kind": "setpoint"}, "h_ft"),
        ({"time_s": 1.0, "kind": "setpoint", "vt_fps": math.nan}, "vt_fps"),
        ({"time_s": 1.0, "kind": "fault_on", "scenario": "thrust_loss", "ramp_s": -1.0}, "ramp_s"),
        ({"time_s": 1.0, "kind": "fault_off", "ramp_s": 2.0}, "ramp_s"),
    ],
)
def test_invalid_events_raise_naming_the_field(kwargs, message):
    with pytest.raises(InvalidValueError, match=message):
        Event(**kwargs)


def test_a_severity_ramp_moves_linearly_and_reports_each_change():
    sched = FaultSchedule([Event(1.0, "fault_on", scenario="thrust_loss", severity=0.8, ramp_s=2.0),
                           Event(2.0, "setpoint", h_ft=11000.0), Event(5.0, "fault_off")])
    assert not sched.reset(START).changed
    assert not sched.update(9).changed  # nothing before the onset
    sev = {k: sched.update(k) for k in range(10, 32)}
    for k in range(10, 31):
        assert sev[k].changed and sev[k].fault_severity == pytest.approx(0.8 * (k - 10) / 20.0), k
        assert sev[k].fault_overrides == pytest.approx({"engine.thrust_scale": 1.0 - 0.5 * 0.8 * (k - 10) / 20.0})
    assert sev[20].setpoints.h_ft == 11000.0  # a set-point change does not stop the ramp
    assert not sev[31].changed and sev[31].fault_severity == pytest.approx(0.8)  # the ramp is over
    off = sched.update(50)
    assert off.changed and not off.fault_active


def test_a_ramp_starts_from_the_severity_of_the_same_fault_in_force():
    sched = FaultSchedule([Event(0.0, "fault_on", scenario="thrust_loss", severity=0.5),
                           Event(1.0, "fault_on", scenario="thrust_loss", severity=1.0, ramp_s=1.0)])
    sched.reset(START)
    assert sched.update(10).fault_severity == pytest.approx(0.5)
    assert sched.update(15).fault_severity == pytest.approx(0.75)
    assert sched.update(20).fault_severity == pytest.approx(1.0)


def test_without_ramps_changed_is_exactly_an_event_firing():
    sched = FaultSchedule([Event(1.0, "fault_on", scenario="jammed_rudder")])
    sched.reset(START)
    assert [sched.update(k).changed for k in range(8, 13)] == [False, False, True, False, False]
