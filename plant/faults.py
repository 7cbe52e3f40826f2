"""The paper's fault scenarios as data ("Testing Cases and Implementation Details").

Each scenario is a dict of physical-parameter overrides (plant/parameters.py). Scales multiply
the randomized airframe's value, biases add, the rest replace (parameters.compose). Values the
paper leaves open are chosen here and explained in ``notes``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

from plant import parameters
from plant.aircraft_data import SURFACES
from plant.errors import UnknownScenarioError
from plant.sensor_faults import SensorFault

_RUDDER_MAX_DEG = next(s.max_deflection_deg for s in SURFACES if s.name == "rudder")


@dataclass(frozen=True)
class FaultScenario:
    name: str
    title: str
    description: str
    parameters: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    notes: str = ""
    sensors: tuple[SensorFault, ...] = ()
    """sensor faults (plant/sensor_faults.py): what the controller reads, not the aircraft"""

    @property
    def jammed_surfaces(self) -> frozenset[str]:
        """The surfaces this scenario jams: their command moves nothing (so a command gap there says
        nothing about the controller)."""
        return frozenset(k.split(".")[0] for k, v in self.parameters.items() if k.endswith(".jam") and v > 0.5)

    def sensors_at_severity(self, severity: float) -> tuple[SensorFault, ...]:
        return tuple(f.at_severity(severity) for f in self.sensors) if severity > 0.0 else ()

    def at_severity(self, severity: float) -> dict[str, float]:
        """Overrides for a partial fault: every parameter moves linearly from its default
        (severity 0) to the scenario value (severity 1); a switch (jam, float, runaway, engine out)
        engages for any severity > 0."""
        s = min(max(float(severity), 0.0), 1.0)
        out: dict[str, float] = {}
        for name, value in self.parameters.items():
            if name in parameters.SWITCHES:
                out[name] = 1.0 if s > 0.0 and value > 0.5 else 0.0
            elif name in parameters.MULTIPLICATIVE:
                out[name] = 1.0 + s * (value - 1.0)
            elif name in parameters.ADDITIVE:
                out[name] = s * value
            else:
                d = parameters.DEFAULTS[name]
                out[name] = d + s * (value - d)
        return out


def _scenario(name: str, title: str, description: str, notes: str = "", **params: float) -> FaultScenario:
    p = {k.replace("__", "."): v for k, v in params.items()}
    for k in p:
        parameters.check_name(k)
    return FaultScenario(name, title, description, MappingProxyType(p), notes)


SCENARIOS: dict[str, FaultScenario] = {
    s.name: s
    for s in (
        _scenario("nominal", "Nominal", "No fault."),
        _scenario(
            "jammed_rudder",
            "Jammed rudder",
            "Rudder stuck at a deflection of 15 deg (trailing edge left).",
            notes=f"15 deg of the +-{_RUDDER_MAX_DEG:g} deg travel = {15 / _RUDDER_MAX_DEG:g} normalized.",
            rudder__jam=1.0,
            rudder__jam_norm=15.0 / _RUDDER_MAX_DEG,
        ),
        _scenario(
            "broken_aileron",
            "Broken aileron",
            "Aileron effectiveness decreased by 50 % with a parasitic roll moment from the asymmetry.",
            notes=(
                "Parasitic roll moment (left open by the paper): Cl0 += 0.005, the moment of a broken "
                "aileron trailing edge floating about 4 deg; it takes about a fifth of the remaining roll "
                "authority (0.5 * Clda * 20 deg = 0.023)."
            ),
            scale__Clda=0.5,
            bias__Cl0=0.005,
        ),
        _scenario(
            "saturated_elevator",
            "Saturated elevator",
            "Elevator deflection limited to +-5 % of its range.",
            elevator__min_norm=-0.05,
            elevator__max_norm=0.05,
        ),
        _scenario(
            "landing_gear",
            "Deployed landing gear",
            "Sudden deployment of the landing gear, with 3 x CDgear drag (unseen in training).",
            notes="Gear position 1 and the gear drag derivative scaled by 3: Delta CD = 3 * 0.012.",
            gear=1.0,
            scale__CDgear=3.0,
        ),
        _scenario(
            "shifted_cg",
            "Shifted CG",
            "Centre of gravity shifted by +20 %, +40 %, -30 % in x, y, z.",
            notes=(
                "CG coordinates are measured from a datum one reference length from the nominal CG "
                "(L_x = c/2, L_y = L_z = 12 in; plant/aircraft_data.py), so this moves the CG 6.8 in aft "
                "(10 % MAC), 4.8 in right and 3.6 in down (structural z points up)."
            ),
            cg__x=1.2,
            cg__y=1.4,
            cg__z=0.7,
        ),
        _scenario(
            "damaged_tail",
            "Damaged horizontal tail",
            "Partial tail damage: 0.5 CLde; 1.2 CDde, 1.2 CD0; 0.5 Cmde, Cm0, 0.5 Cmq, 0.5 Cmalpha, 0.5 Cmadot.",
            notes=(
                "The paper lists Cm0 without a factor: the lost tail download pitches the nose down, "
                "taken as Cm0 += -0.01 (inside the randomization range of Cm0)."
            ),
            scale__CLde=0.5,
            scale__CDde=1.2,
            scale__CD0=1.2,
            scale__Cmde=0.5,
            bias__Cm0=-0.01,
            scale__Cmq=0.5,
            scale__Cmalpha=0.5,
            scale__Cmadot=0.5,
        ),
        _scenario(
            "damaged_wing",
            "Damaged semi-wing",
            "Damaged right semi-wing: 0.7 CLalpha, CLq, CLadot; 1.2 CD0, CDi; 1.5 CYb, CYp, CYr; "
            "Cl0, -1.0 Clb, -1.0 Clr, 0.5 Clda; Cn0, 0.8 Cnr, 1.5 Cnb, 1.5 Cnda, 1.2 Cna.",
            notes=(
                "The paper lists Cl0 and Cn0 without values. Losing 30 % of the lift of the right "
                "semi-wing, centred at 42 % of the half span, rolls right by about 0.3 * CL/2 * 0.21 = "
                "0.008 (CL = 0.25): Cl0 += 0.008; its extra drag yaws right: Cn0 += 0.002."
            ),
            scale__CLalpha=0.7,
            scale__CLq=0.7,
            scale__CLadot=0.7,
            scale__CD0=1.2,
            scale__CDi=1.2,
            scale__CYb=1.5,
            scale__CYp=1.5,
            scale__CYr=1.5,
            bias__Cl0=0.008,
            scale__Clb=-1.0,
            scale__Clr=-1.0,
            scale__Clda=0.5,
            bias__Cn0=0.002,
            scale__Cnr=0.8,
            scale__Cnb=1.5,
            scale__Cnda=1.5,
            scale__Cna=1.2,
        ),
    )
}
SCENARIO_NAMES: tuple[str, ...] = tuple(SCENARIOS)
"""the paper's scenarios: the fault matrix, and what training validation may fly"""

_AILERON_MAX_DEG = next(s.max_deflection_deg for s in SURFACES if s.name == "aileron")

HELD_OUT_SCENARIOS: dict[str, FaultScenario] = {
    s.name: s
    for s in (
        _scenario(
            "jammed_aileron",
            "Jammed aileron",
            "Aileron stuck at 3 deg (right wing down): roll only through the rudder and sideslip.",
            notes=f"3 deg of the +-{_AILERON_MAX_DEG:g} deg travel = {3 / _AILERON_MAX_DEG:g} normalized. The "
                  "shipped recipes' training draws jam only the rudder, and so does the matrix.",
            aileron__jam=1.0,
            aileron__jam_norm=3.0 / _AILERON_MAX_DEG,
        ),
        _scenario(
            "elevator_effectiveness_loss",
            "Elevator effectiveness loss",
            "Elevator pitch and lift effectiveness at 35 % (0.35 Cmde, 0.35 CLde).",
            notes="Below the paper's randomization range (0.5-1.0) and the damaged tail's 0.5.",
            scale__Cmde=0.35,
            scale__CLde=0.35,
        ),
        _scenario(
            "heavy_aft_cg",
            "Overweight with aft CG",
            "Weight 114 % of design and the CG 10 % further from the datum in x (aft).",
            notes="Weight above the randomization's 0.70-1.05; the matrix's shifted CG moves y and z too and "
                  "keeps the design weight.",
            weight=1.14,
            cg__x=1.1,
        ),
        _scenario(
            "yaw_moment_bias",
            "Yaw moment bias",
            "A steady nose-right yaw moment, Cn0 += 0.015 (a stuck rudder trim tab or asymmetric drag), "
            "with the rudder still free.",
            notes="Above the randomization's Cn0 range (-0.02..+0.009); the jammed rudder of the matrix also "
                  "removes the rudder.",
            bias__Cn0=0.015,
        ),
        _scenario(
            "lateral_damping_loss",
            "Lateral-directional damping loss",
            "Roll and yaw damping at 30 % (0.3 Clp, 0.3 Cnr), as after a damaged vertical fin and wing tips.",
            notes="Below the randomization ranges (Clp 0.5-3, Cnr 0.5-1).",
            scale__Clp=0.3,
            scale__Cnr=0.3,
        ),
        _scenario(
            "aileron_travel_limit",
            "Aileron travel limit",
            "Aileron deflection limited to +-10 % of its range (a jammed linkage stop).",
            notes="The matrix limits only the elevator's travel.",
            aileron__min_norm=-0.10,
            aileron__max_norm=0.10,
        ),
    )
}
"""faults outside the training distribution and the matrix, for the unseen-fault campaign
(workflows/library/unseen_faults.yaml). Never used in training or its validation."""

_ELEVATOR = next(s for s in SURFACES if s.name == "elevator")
_AILERON = next(s for s in SURFACES if s.name == "aileron")


def _by_name(*scenarios: FaultScenario) -> dict[str, FaultScenario]:
    return {s.name: s for s in scenarios}


ENGINE_ACTUATOR_SCENARIOS: dict[str, FaultScenario] = _by_name(
        _scenario(
            "thrust_loss",
            "Thrust loss",
            "The engine gives half its thrust (engine.thrust_scale = 0.5).",
            notes="JSBSim: propulsion/thrust-scale multiplies the thrust function (throttle x 1,200 lbf x "
                  "density lapse); the throttle still commands the rest.",
            engine__thrust_scale=0.5,
        ),
        _scenario(
            "engine_out",
            "Engine out",
            "The engine stops: no thrust whatever the throttle (engine.out = 1); the aircraft must glide.",
            notes="JSBSim: propulsion/thrust-scale = 0. A feathered propeller: no windmilling drag is added.",
            engine__out=1.0,
        ),
        _scenario(
            "slow_elevator",
            "Slow elevator actuator",
            f"Elevator servo rate limit at 10 % ({0.1 * _ELEVATOR.rate_limit_norm_s * _ELEVATOR.max_deflection_deg:g} "
            "deg/s instead of "
            f"{_ELEVATOR.rate_limit_norm_s * _ELEVATOR.max_deflection_deg:g} deg/s).",
            notes="JSBSim: the actuator's <rate_limit> reads fcs/degrade/elevator-rate-limit-norm_s, written as "
                  "the nominal rate times elevator.rate_scale.",
            elevator__rate_scale=0.1,
        ),
        _scenario(
            "sluggish_aileron",
            "Sluggish aileron actuator",
            f"Aileron servo lag bandwidth at 10 % ({0.1 * _AILERON.lag_rad_s:g} rad/s, a time constant of "
            f"{1 / (0.1 * _AILERON.lag_rad_s):g} s instead of {1 / _AILERON.lag_rad_s:g} s).",
            notes="JSBSim: the actuator's <lag> reads fcs/degrade/aileron-lag-rad_s, written as the nominal "
                  "bandwidth times aileron.lag_scale; JSBSim recomputes the filter when it changes.",
            aileron__lag_scale=0.1,
        ),
        _scenario(
            "floating_rudder",
            "Floating rudder",
            "Rudder disconnected from its actuator: it floats free with the sideslip (half the sideslip angle, "
            "trailing edge downwind), which reduces the directional stability.",
            notes="JSBSim: a switch after the travel limits selects fcs/float/rudder-pos-norm = 0.5 beta / "
                  "25 deg (plant/aircraft_data.py FLOAT_RATIO, float_flow_angle) instead of the actuator.",
            rudder__float=1.0,
        ),
        _scenario(
            "rudder_runaway",
            "Rudder runaway",
            "The rudder servo runs away to its trailing-edge-left stop (rudder.runaway_norm = 1, 25 deg) at its "
            "rate limit, and stays there.",
            notes="JSBSim: a switch ahead of the actuator replaces the command by fcs/runaway/rudder-pos-norm, "
                  "so the surface travels at the actuator's rate and lag, then the travel limits clip it. At "
                  "severity s the stop is s x 25 deg.",
            rudder__runaway=1.0,
            rudder__runaway_norm=1.0,
        ),
)
"""built-in examples of the engine and actuator fault kinds (never in training, its validation or the
matrix); every kind is also a parameter a workflow's own ``faults:`` may set (plant/parameters.py)"""

ALL_SCENARIO_NAMES: tuple[str, ...] = SCENARIO_NAMES + tuple(HELD_OUT_SCENARIOS) + tuple(ENGINE_ACTUATOR_SCENARIOS)


_USER_SCENARIOS: dict[str, FaultScenario] = {}
"""faults a workflow file defines (its ``faults:`` section), registered in each process that flies them"""


def define_scenario(name: str, title: str, parameters_: dict[str, float], description: str = "", notes: str = "",
                    severity: float = 1.0, sensors: tuple[SensorFault, ...] = ()) -> FaultScenario:
    """Register a user-defined fault: overrides of the physical-parameter vector, checked name by name
    and value by value (UnknownParameterError, InvalidValueError), at ``severity`` as
    FaultScenario.at_severity scales it. A built-in name cannot be redefined; registering the same
    definition again is a no-op, a different one under a registered name is refused."""
    from plant.errors import InvalidValueError

    if name in SCENARIOS or name in HELD_OUT_SCENARIOS or name in ENGINE_ACTUATOR_SCENARIOS:
        raise InvalidValueError(f"fault {name!r} is a built-in scenario; give the user-defined fault another name")
    if not (0.0 <= float(severity) <= 1.0):
        raise InvalidValueError(f"fault {name!r}: severity = {severity!r} is outside [0, 1]")
    if not parameters_ and not sensors:
        raise InvalidValueError(f"fault {name!r}: neither parameters nor sensors: a fault changes something")
    parameters.validate(parameters_)  # names and values
    full = FaultScenario(name, title, description, MappingProxyType(dict(parameters_)), notes, tuple(sensors))
    scaled = FaultScenario(name, title, description, MappingProxyType(full.at_severity(severity)), notes,
                           full.sensors_at_severity(severity))
    parameters.validate(dict(scaled.parameters))
    known = _USER_SCENARIOS.get(name)
    if known is not None and known != scaled:
        raise InvalidValueError(f"fault {name!r} is already defined differently in this process")
    _USER_SCENARIOS[name] = scaled
    return scaled


def get_scenario(name: str) -> FaultScenario:
    found = (SCENARIOS.get(name) or HELD_OUT_SCENARIOS.get(name) or ENGINE_ACTUATOR_SCENARIOS.get(name)
             or _USER_SCENARIOS.get(name))
    if found is None:
        raise UnknownScenarioError(name, ALL_SCENARIO_NAMES + tuple(_USER_SCENARIOS))
    return found
