"""The FT-UAV airframe as data: geometry, mass, aerodynamic derivatives, actuators, thrust.

This module is the single source of the aircraft's numbers. `plant/aircraft/ftuav/ftuav.xml` is
generated from it (`python -m plant.aircraft_data --write`, checked by a test) and the casadi trim
model in `plant/trim.py` is built from it, so JSBSim and the trim can never disagree on a number.

Where the numbers come from (see also plant/aircraft/README.md):

- Nondimensional stability and control derivatives, geometry, weight and inertia: the North
  American Navion data set of Nelson, *Flight Stability and Automatic Control*, 2nd ed. (1998),
  Appendix B (also Teper, NASA CR-96008), a conventional low-wing single-engine airframe of the
  size of a tactical/MALE UAV (2,750 lb, 33.4 ft span). Nondimensional derivatives transfer
  across speed at these Mach numbers (M < 0.4); the airframe is flown unmanned with a turboprop
  thrust model sized for the paper's envelope (h 4,000-24,000 ft, V_T 260-360 ft/s).
- Derivatives the Navion set does not list (CYp, CYr, CLadot, Cldr) are taken from the Cessna 182
  data of Roskam, *Airplane Flight Dynamics*, Part I, Appendix B, an airframe of the same class.
- Choices made here, with their recipe: CL0 = 0.25 so that trim alpha stays within -2..+3 deg
  over the envelope; Cm0 = 0 so that trim elevator is near zero mid-envelope; CD0 = 0.025 for the
  retractable-gear UAV (the Navion's 0.05 includes a fixed gear and cowl flaps); CDi = 1/(pi e AR)
  with e = 0.8, AR = b^2/S; CDgear = 0.012 (retractable main and nose gear, Roskam Part VI);
  Cna = -0.02 /rad models the P-factor of the single tractor propeller (yaw with alpha).
- Stall: the blended flat-plate lift model of Beard and McLain, *Small Unmanned Aircraft* (2012),
  eq. 4.9, with alpha_0 = 16 deg and blending rate M = 50; post-stall drag 2 sin^2(alpha) blended
  the same way.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass, field
from pathlib import Path

AIRCRAFT_NAME = "ftuav"
AIRCRAFT_ROOT = Path(__file__).resolve().parent  # JSBSim root: holds aircraft/<name>/<name>.xml
AIRCRAFT_XML = AIRCRAFT_ROOT / "aircraft" / AIRCRAFT_NAME / f"{AIRCRAFT_NAME}.xml"

RHO_SL_SLUG_FT3 = 0.0023769  # US 1976 standard atmosphere, sea level


@dataclass(frozen=True)
class Geometry:
    wing_area_ft2: float = 184.0
    span_ft: float = 33.4
    chord_ft: float = 5.7
    # Structural frame (JSBSim): x aft, y right, z up, inches. The aero reference point and the
    # thrust line sit at the nominal CG, so the derivatives (given about the nominal CG) apply
    # unchanged at nominal and JSBSim adds the r x F moments when the CG moves.
    cg_x_in: float = 100.0
    cg_y_in: float = 0.0
    cg_z_in: float = 0.0


@dataclass(frozen=True)
class Mass:
    weight_lbs: float = 2750.0
    # The airframe is split into an empty part at the nominal CG and a ballast point mass that
    # implements weight changes and CG shifts (plant/faults.py). Empty weight is below the lowest
    # randomized weight (0.70 W) so the ballast never goes negative.
    empty_fraction: float = 0.60
    ixx_slug_ft2: float = 1048.0
    iyy_slug_ft2: float = 3000.0
    izz_slug_ft2: float = 3530.0
    ixz_slug_ft2: float = 0.0
    # Reference lengths for CG coordinates (plant/faults.py): a CG coordinate c_i is measured from
    # a datum one reference length from the nominal CG, so nominal c_i = 1 and "scale x_CG by 1.2"
    # moves the CG 0.2 * L_i. L_x = c/2 makes +20 % an aft shift of 10 % MAC (static margin
    # 15 % -> 5 %); L_y = L_z = 12 in.
    cg_ref_x_in: float = 34.2
    cg_ref_y_in: float = 12.0
    cg_ref_z_in: float = 12.0


@dataclass(frozen=True)
class Surface:
    """One actuated surface: normalized command in [-1, 1] maps to +-max_deflection_deg."""

    name: str
    max_deflection_deg: float
    rate_limit_norm_s: float
    lag_rad_s: float


SURFACES: tuple[Surface, ...] = (
    Surface("aileron", 20.0, 60.0 / 20.0, 20.0),
    Surface("elevator", 25.0, 60.0 / 25.0, 20.0),
    Surface("rudder", 25.0, 60.0 / 25.0, 20.0),
)
THROTTLE_RATE_LIMIT_NORM_S = 0.5
THROTTLE_LAG_RAD_S = 5.0

FLOAT_RATIO = 0.5
"""A free (floating) surface, its actuator disconnected, trails at the angle where its hinge moment
vanishes: delta = -(Ch_alpha / Ch_delta) * alpha_local. Plain unbalanced flaps have Ch_alpha about
-0.3 and Ch_delta about -0.6 per rad (Etkin and Reid, *Dynamics of Flight*, sec. 2.6; Roskam Part VI
fig. 10.69), a floating ratio of 0.5."""
AILERON_STATION = 0.75
"""spanwise station of the aileron's centre, fraction of the semi-span: a roll rate p changes its
local angle of attack by p * (0.75 b / 2) / V"""


def float_flow_angle(surface: str) -> str:
    """The local flow angle (rad) a floating surface trails with, in JSBSim function syntax, signed so
    that the surface floats to ``FLOAT_RATIO`` times it (normalized units follow by max deflection):
    a free elevator floats trailing edge up with alpha (-alpha), a free rudder trailing edge left with
    sideslip (+beta), free ailerons antisymmetrically with the roll rate (the down-going wing's aileron
    trailing edge up: +p b / 2V at the aileron station). Each reduces the stick-free stability or damping
    of its axis, as a floating surface does."""
    if surface == "elevator":
        return f"<product>{_v(-1.0)}{_p('aero/alpha-rad')}</product>"
    if surface == "rudder":
        return _p("aero/beta-rad")
    if surface == "aileron":
        return f"<product>{_v(AILERON_STATION)}{_p('velocities/p-aero-rad_sec')}{_p('aero/bi2vel')}</product>"
    raise ValueError(f"no float law for surface {surface!r}")


@dataclass(frozen=True)
class Thrust:
    """Turboprop-equivalent thrust: T = throttle * T_sl * (rho / rho_sl)^lapse, along body x."""

    max_thrust_sl_lbs: float = 1200.0
    density_lapse: float = 0.75


# Coefficient name -> (nominal value, doc). Units: per rad for angles and surface deflections,
# per unit of the nondimensional rate (p b / 2V, q c / 2V, r b / 2V, alphadot c / 2V).
DERIVATIVES: dict[str, tuple[float, str]] = {
    # lift
    "CL0": (0.25, "lift at zero alpha"),
    "CLalpha": (4.44, "lift curve slope"),
    "CLq": (3.8, "lift due to pitch rate"),
    "CLadot": (1.7, "lift due to alpha rate (Roskam C182)"),
    "CLde": (0.355, "lift due to elevator"),
    # drag
    "CD0": (0.025, "zero-lift drag"),
    "CDi": (1.0 / (math.pi * 0.8 * 33.4**2 / 184.0), "induced drag factor k = 1 / (pi e AR), e = 0.8"),
    "CDmach": (0.02, "drag rise, times Mach^2"),
    "CDbeta": (0.2, "drag due to sideslip, times beta^2"),
    "CDde": (0.3, "drag due to elevator, times de^2"),
    "CDgear": (0.012, "landing gear drag, times gear position"),
    # side force
    "CYb": (-0.564, "side force due to sideslip"),
    "CYp": (-0.075, "side force due to roll rate (Roskam C182)"),
    "CYr": (0.214, "side force due to yaw rate (Roskam C182)"),
    "CYdr": (0.157, "side force due to rudder"),
    # roll
    "Cl0": (0.0, "roll moment bias"),
    "Clb": (-0.074, "dihedral effect"),
    "Clp": (-0.41, "roll damping"),
    "Clr": (0.107, "roll due to yaw rate"),
    "Clda": (0.134, "aileron roll power (positive aileron rolls right)"),
    "Cldr": (0.0147, "roll due to rudder (Roskam C182)"),
    # pitch
    "Cm0": (0.0, "pitch moment at zero alpha about the nominal CG"),
    "Cmalpha": (-0.683, "pitch stiffness"),
    "Cmq": (-9.96, "pitch damping"),
    "Cmadot": (-4.36, "pitch due to alpha rate"),
    "Cmde": (-0.923, "elevator pitch power"),
    # yaw
    "Cn0": (0.0, "yaw moment bias"),
    "Cna": (-0.02, "yaw due to alpha (propeller P-factor)"),
    "Cnb": (0.071, "weathercock stability"),
    "Cnp": (-0.0575, "yaw due to roll rate"),
    "Cnr": (-0.125, "yaw damping"),
    "Cnda": (-0.0035, "adverse yaw due to aileron"),
    "Cndr": (-0.072, "rudder yaw power (positive rudder yaws left)"),
}

# Coefficients that also get an additive bias property (the paper's additive randomizations).
BIASED = ("Cl0", "Cm0", "Cn0")

STALL_ALPHA0_RAD = math.radians(16.0)
STALL_BLEND_M = 50.0


@dataclass(frozen=True)
class Airframe:
    geometry: Geometry = field(default_factory=Geometry)
    mass: Mass = field(default_factory=Mass)
    thrust: Thrust = field(default_factory=Thrust)

    @property
    def aspect_ratio(self) -> float:
        return self.geometry.span_ft**2 / self.geometry.wing_area_ft2


AIRFRAME = Airframe()


def derivative(name: str) -> float:
    return DERIVATIVES[name][0]


# ----------------------------------------------------------------------------- XML generation


def _p(prop: str) -> str:
    return f"<property>{prop}</property>"


def _v(x: float) -> str:
    return f"<value>{x:.10g}</value>"


def _coef(name: str, *factors: str) -> str:
    """A force/moment term: qbar * S * [len] * coefficient * scale * factors."""
    return (
        f'      <function name="aero/coefficient/{name}">\n'
        f"        <description>{DERIVATIVES[name][1]}</description>\n"
        f"        <product>{''.join(factors)}{_v(derivative(name))}{_p(f'aero/scale/{name}')}</product>\n"
        f"      </function>\n"
    )


def _bias(name: str, *factors: str) -> str:
    """An additive coefficient term: qbar * S * [len] * (C0 * scale + bias)."""
    return (
        f'      <function name="aero/coefficient/{name}">\n'
        f"        <description>{DERIVATIVES[name][1]}, plus runtime bias</description>\n"
        f"        <product>{''.join(factors)}<sum><product>{_v(derivative(name))}"
        f"{_p(f'aero/scale/{name}')}</product>{_p(f'aero/bias/{name}')}</sum></product>\n"
        f"      </function>\n"
    )


def _stall_sigma() -> str:
    """Beard-McLain blending function sigma(alpha) in JSBSim function syntax."""
    m, a0 = STALL_BLEND_M, STALL_ALPHA0_RAD
    e1 = f"<exp><product>{_v(-m)}<difference>{_p('aero/alpha-rad')}{_v(a0)}</difference></product></exp>"
    e2 = f"<exp><product>{_v(m)}<sum>{_p('aero/alpha-rad')}{_v(a0)}</sum></product></exp>"
    return (
        f"<quotient><sum>{_v(1.0)}{e1}{e2}</sum>"
        f"<product><sum>{_v(1.0)}{e1}</sum><sum>{_v(1.0)}{e2}</sum></product></quotient>"
    )


def generate_xml(af: Airframe = AIRFRAME) -> str:
    g, m, t = af.geometry, af.mass, af.thrust
    qs = _p("aero/qbar-psf") + _p("metrics/Sw-sqft")
    qsb = qs + _p("metrics/bw-ft")
    qsc = qs + _p("metrics/cbarw-ft")
    alpha, beta = _p("aero/alpha-rad"), _p("aero/beta-rad")
    ci2, bi2 = _p("aero/ci2vel"), _p("aero/bi2vel")
    de, da, dr = (_p(f"fcs/{s}-pos-rad") for s in ("elevator", "aileron", "rudder"))
    empty_w = m.weight_lbs * m.empty_fraction
    ballast_w = m.weight_lbs - empty_w

    props = "".join(f'    <property value="1">aero/scale/{n}</property>\n' for n in DERIVATIVES)
    props += "".join(f'    <property value="0">aero/bias/{n}</property>\n' for n in BIASED)
    props += '    <property value="0">aero/gear-pos-norm</property>\n'
    sigma = "aero/stall-sigma"

    fcs_channels = []
    for s in SURFACES:
        # a runaway replaces the command by its stop upstream of the actuator, so the surface runs there
        # at the actuator's rate and lag; rate limit and lag are properties (actuator degradation); a jam
        # or a floating surface replaces the position downstream of the travel limits
        fcs_channels.append(f"""    <channel name="{s.name}">
      <switch name="fcs/{s.name}-runaway">
        <default value="fcs/{s.name}-cmd-norm"/>
        <test value="fcs/runaway/{s.name}-pos-norm">
          fcs/runaway/{s.name}-active GT 0.5
        </test>
        <output>fcs/{s.name}-act-input-norm</output>
      </switch>
      <actuator name="fcs/{s.name}-actuator">
        <input>fcs/{s.name}-act-input-norm</input>
        <lag>fcs/degrade/{s.name}-lag-rad_s</lag>
        <rate_limit>fcs/degrade/{s.name}-rate-limit-norm_s</rate_limit>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/{s.name}-act-norm</output>
      </actuator>
      <fcs_function name="fcs/{s.name}-float">
        <function>
          <product>{_v(FLOAT_RATIO / math.radians(s.max_deflection_deg))}{float_flow_angle(s.name)}</product>
        </function>
        <clipto><min>-1</min><max>1</max></clipto>
        <output>fcs/float/{s.name}-pos-norm</output>
      </fcs_function>
      <pure_gain name="fcs/{s.name}-travel">
        <input>fcs/{s.name}-act-norm</input>
        <gain>1</gain>
        <clipto><min>fcs/limit/{s.name}-min-norm</min><max>fcs/limit/{s.name}-max-norm</max></clipto>
        <output>fcs/{s.name}-lim-norm</output>
      </pure_gain>
      <switch name="fcs/{s.name}-jam">
        <default value="fcs/{s.name}-lim-norm"/>
        <test value="fcs/jam/{s.name}-pos-norm">
          fcs/jam/{s.name}-active GT 0.5
        </test>
        <test value="fcs/float/{s.name}-pos-norm">
          fcs/float/{s.name}-active GT 0.5
        </test>
        <output>fcs/{s.name}-pos-norm</output>
      </switch>
      <pure_gain name="fcs/{s.name}-deflection">
        <input>fcs/{s.name}-pos-norm</input>
        <gain>{math.radians(s.max_deflection_deg):.10g}</gain>
        <output>fcs/{s.name}-pos-rad</output>
      </pure_gain>
    </channel>
""")
    # fcs/<surface>-cmd-norm are JSBSim's own FCS properties; only ours are declared.
    fcs_props = "".join(
        f'    <property value="-1">fcs/limit/{s.name}-min-norm</property>\n'
        f'    <property value="1">fcs/limit/{s.name}-max-norm</property>\n'
        f'    <property value="0">fcs/jam/{s.name}-active</property>\n'
        f'    <property value="0">fcs/jam/{s.name}-pos-norm</property>\n'
        f'    <property value="{s.rate_limit_norm_s:.10g}">fcs/degrade/{s.name}-rate-limit-norm_s</property>\n'
        f'    <property value="{s.lag_rad_s:.10g}">fcs/degrade/{s.name}-lag-rad_s</property>\n'
        f'    <property value="0">fcs/float/{s.name}-active</property>\n'
        f'    <property value="0">fcs/runaway/{s.name}-active</property>\n'
        f'    <property value="0">fcs/runaway/{s.name}-pos-norm</property>\n'
        for s in SURFACES
    )
    fcs_props += '    <property value="0">fcs/throttle-cmd-norm</property>\n'
    fcs_props += '    <property value="1">propulsion/thrust-scale</property>\n'

    return f"""<?xml version="1.0"?>
<!-- GENERATED from plant/aircraft_data.py (python -m plant.aircraft_data with the write flag). Do not edit. -->
<fdm_config name="{AIRCRAFT_NAME}" version="2.0" release="BETA">
  <fileheader>
    <author>ftdt project</author>
    <description>FT-UAV: Navion-derived fixed-wing UAV for fault-tolerant control research</description>
    <reference refID="Nelson1998" author="R. C. Nelson" title="Flight Stability and Automatic Control, 2nd ed., App. B" date="1998"/>
    <reference refID="Roskam" author="J. Roskam" title="Airplane Flight Dynamics and Automatic Flight Controls, Part I, App. B" date="1995"/>
    <reference refID="BeardMcLain" author="R. W. Beard, T. W. McLain" title="Small Unmanned Aircraft, eq. 4.9" date="2012"/>
  </fileheader>

  <metrics>
    <wingarea unit="FT2">{g.wing_area_ft2}</wingarea>
    <wingspan unit="FT">{g.span_ft}</wingspan>
    <chord unit="FT">{g.chord_ft}</chord>
    <htailarea unit="FT2">43.0</htailarea>
    <htailarm unit="FT">16.0</htailarm>
    <vtailarea unit="FT2">12.5</vtailarea>
    <vtailarm unit="FT">16.0</vtailarm>
    <location name="AERORP" unit="IN"><x>{g.cg_x_in}</x><y>{g.cg_y_in}</y><z>{g.cg_z_in}</z></location>
    <location name="EYEPOINT" unit="IN"><x>60</x><y>0</y><z>20</z></location>
    <location name="VRP" unit="IN"><x>0</x><y>0</y><z>0</z></location>
  </metrics>

  <mass_balance>
    <ixx unit="SLUG*FT2">{m.ixx_slug_ft2}</ixx>
    <iyy unit="SLUG*FT2">{m.iyy_slug_ft2}</iyy>
    <izz unit="SLUG*FT2">{m.izz_slug_ft2}</izz>
    <ixz unit="SLUG*FT2">{m.ixz_slug_ft2}</ixz>
    <emptywt unit="LBS">{empty_w:.10g}</emptywt>
    <location name="CG" unit="IN"><x>{g.cg_x_in}</x><y>{g.cg_y_in}</y><z>{g.cg_z_in}</z></location>
    <pointmass name="ballast">
      <weight unit="LBS">{ballast_w:.10g}</weight>
      <location name="POINTMASS" unit="IN"><x>{g.cg_x_in}</x><y>{g.cg_y_in}</y><z>{g.cg_z_in}</z></location>
    </pointmass>
  </mass_balance>

  <ground_reactions>
    <contact type="STRUCTURE" name="NOSE">
      <location unit="IN"><x>20</x><y>0</y><z>-40</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.5</dynamic_friction>
      <spring_coeff unit="LBS/FT">20000</spring_coeff><damping_coeff unit="LBS/FT/SEC">2000</damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_MAIN">
      <location unit="IN"><x>110</x><y>-60</y><z>-40</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.5</dynamic_friction>
      <spring_coeff unit="LBS/FT">20000</spring_coeff><damping_coeff unit="LBS/FT/SEC">2000</damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_MAIN">
      <location unit="IN"><x>110</x><y>60</y><z>-40</z></location>
      <static_friction>0.8</static_friction><dynamic_friction>0.5</dynamic_friction>
      <spring_coeff unit="LBS/FT">20000</spring_coeff><damping_coeff unit="LBS/FT/SEC">2000</damping_coeff>
    </contact>
  </ground_reactions>

  <external_reactions>
    <force name="thrust" frame="BODY" unit="LBS">
      <location unit="IN"><x>{g.cg_x_in}</x><y>{g.cg_y_in}</y><z>{g.cg_z_in}</z></location>
      <direction><x>1</x><y>0</y><z>0</z></direction>
    </force>
  </external_reactions>

  <flight_control name="FCS">
{fcs_props}{''.join(fcs_channels)}    <channel name="throttle">
      <actuator name="fcs/throttle-actuator">
        <input>fcs/throttle-cmd-norm</input>
        <lag>{THROTTLE_LAG_RAD_S}</lag>
        <rate_limit>{THROTTLE_RATE_LIMIT_NORM_S}</rate_limit>
        <clipto><min>0</min><max>1</max></clipto>
        <output>fcs/throttle-pos-norm</output>
      </actuator>
      <fcs_function name="propulsion/thrust-lbs">
        <function>
          <product>{_p('fcs/throttle-pos-norm')}{_p('propulsion/thrust-scale')}{_v(t.max_thrust_sl_lbs)}<pow><quotient>{_p('atmosphere/rho-slugs_ft3')}{_v(RHO_SL_SLUG_FT3)}</quotient>{_v(t.density_lapse)}</pow></product>
        </function>
        <output>external_reactions/thrust/magnitude</output>
      </fcs_function>
    </channel>
  </flight_control>

  <aerodynamics>
{props}
    <function name="{sigma}">
      <description>Beard-McLain stall blending sigma(alpha), 0 attached, 1 separated</description>
      {_stall_sigma()}
    </function>
    <function name="aero/cl-attached">
      <description>attached-flow lift coefficient (all linear lift terms)</description>
      <sum>
        <product>{_v(derivative('CL0'))}{_p('aero/scale/CL0')}</product>
        <product>{_v(derivative('CLalpha'))}{_p('aero/scale/CLalpha')}{alpha}</product>
        <product>{_v(derivative('CLq'))}{_p('aero/scale/CLq')}{_p('velocities/q-aero-rad_sec')}{ci2}</product>
        <product>{_v(derivative('CLadot'))}{_p('aero/scale/CLadot')}{_p('aero/alphadot-rad_sec')}{ci2}</product>
        <product>{_v(derivative('CLde'))}{_p('aero/scale/CLde')}{de}</product>
      </sum>
    </function>
    <function name="aero/cl-total">
      <description>lift coefficient with stall: (1 - sigma) CL_att + sigma 2 |sin a| sin a cos a</description>
      <sum>
        <product><difference>{_v(1.0)}{_p(sigma)}</difference>{_p('aero/cl-attached')}</product>
        <product>{_p(sigma)}{_v(2.0)}<abs><sin>{alpha}</sin></abs><sin>{alpha}</sin><cos>{alpha}</cos></product>
      </sum>
    </function>

    <axis name="LIFT">
      <function name="aero/force/lift">
        <product>{qs}{_p('aero/cl-total')}</product>
      </function>
    </axis>

    <axis name="DRAG">
{_coef('CD0', qs)}{_coef('CDi', qs, _p('aero/cl-total'), _p('aero/cl-total'))}{_coef('CDmach', qs, _p('velocities/mach'), _p('velocities/mach'))}{_coef('CDbeta', qs, beta, beta)}{_coef('CDde', qs, de, de)}{_coef('CDgear', qs, _p('aero/gear-pos-norm'))}      <function name="aero/coefficient/CDstall">
        <description>separated-flow drag 2 sin^2(alpha), blended by sigma</description>
        <product>{qs}{_p(sigma)}{_v(2.0)}<sin>{alpha}</sin><sin>{alpha}</sin></product>
      </function>
    </axis>

    <axis name="SIDE">
{_coef('CYb', qs, beta)}{_coef('CYp', qs, _p('velocities/p-aero-rad_sec'), bi2)}{_coef('CYr', qs, _p('velocities/r-aero-rad_sec'), bi2)}{_coef('CYdr', qs, dr)}    </axis>

    <axis name="ROLL">
{_bias('Cl0', qsb)}{_coef('Clb', qsb, beta)}{_coef('Clp', qsb, _p('velocities/p-aero-rad_sec'), bi2)}{_coef('Clr', qsb, _p('velocities/r-aero-rad_sec'), bi2)}{_coef('Clda', qsb, da)}{_coef('Cldr', qsb, dr)}    </axis>

    <axis name="PITCH">
{_bias('Cm0', qsc)}{_coef('Cmalpha', qsc, alpha)}{_coef('Cmq', qsc, _p('velocities/q-aero-rad_sec'), ci2)}{_coef('Cmadot', qsc, _p('aero/alphadot-rad_sec'), ci2)}{_coef('Cmde', qsc, de)}    </axis>

    <axis name="YAW">
{_bias('Cn0', qsb)}{_coef('Cna', qsb, alpha)}{_coef('Cnb', qsb, beta)}{_coef('Cnp', qsb, _p('velocities/p-aero-rad_sec'), bi2)}{_coef('Cnr', qsb, _p('velocities/r-aero-rad_sec'), bi2)}{_coef('Cnda', qsb, da)}{_coef('Cndr', qsb, dr)}    </axis>
  </aerodynamics>
</fdm_config>
"""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help=f"write {AIRCRAFT_XML}")
    args = parser.parse_args(argv)
    xml = generate_xml()
    if args.write:
        AIRCRAFT_XML.parent.mkdir(parents=True, exist_ok=True)
        AIRCRAFT_XML.write_text(xml)
        print(AIRCRAFT_XML)
    else:
        print(xml)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
