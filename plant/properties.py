"""Every JSBSim property path the project uses, in one place (STYLE: units in names)."""

from __future__ import annotations

# initial conditions
IC_H_SL_FT = "ic/h-sl-ft"
IC_U_FPS = "ic/u-fps"
IC_V_FPS = "ic/v-fps"
IC_W_FPS = "ic/w-fps"
IC_P_RAD_S = "ic/p-rad_sec"
IC_Q_RAD_S = "ic/q-rad_sec"
IC_R_RAD_S = "ic/r-rad_sec"
IC_PHI_RAD = "ic/phi-rad"
IC_THETA_RAD = "ic/theta-rad"
IC_PSI_RAD = "ic/psi-true-rad"
IC_LAT_DEG = "ic/lat-geod-deg"
IC_LON_DEG = "ic/long-gc-deg"
IC_TERRAIN_FT = "ic/terrain-elevation-ft"

# state
H_SL_FT = "position/h-sl-ft"
VT_FPS = "velocities/vt-fps"
ALPHA_RAD = "aero/alpha-rad"
BETA_RAD = "aero/beta-rad"
PHI_RAD = "attitude/phi-rad"
THETA_RAD = "attitude/theta-rad"
PSI_RAD = "attitude/psi-rad"
P_RAD_S = "velocities/p-rad_sec"
Q_RAD_S = "velocities/q-rad_sec"
R_RAD_S = "velocities/r-rad_sec"
U_FPS = "velocities/u-fps"
V_FPS = "velocities/v-fps"
W_FPS = "velocities/w-fps"
NX_G = "accelerations/Nx"
NY_G = "accelerations/Ny"
NZ_G = "accelerations/Nz"
HDOT_FPS = "velocities/h-dot-fps"
QBAR_PSF = "aero/qbar-psf"

# state derivatives (trim residuals)
UDOT_FT_S2 = "accelerations/udot-ft_sec2"
VDOT_FT_S2 = "accelerations/vdot-ft_sec2"
WDOT_FT_S2 = "accelerations/wdot-ft_sec2"
PDOT_RAD_S2 = "accelerations/pdot-rad_sec2"
QDOT_RAD_S2 = "accelerations/qdot-rad_sec2"
RDOT_RAD_S2 = "accelerations/rdot-rad_sec2"

# atmosphere, mass
RHO_SLUG_FT3 = "atmosphere/rho-slugs_ft3"
SOUND_FPS = "atmosphere/a-fps"
GRAVITY_FT_S2 = "accelerations/gravity-ft_sec2"
RADIUS_FT = "position/radius-to-vehicle-ft"
WIND_NORTH_FPS = "atmosphere/wind-north-fps"
WIND_EAST_FPS = "atmosphere/wind-east-fps"
WIND_DOWN_FPS = "atmosphere/wind-down-fps"
MASS_SLUG = "inertia/mass-slugs"
WEIGHT_LBS = "inertia/weight-lbs"
CG_X_IN = "inertia/cg-x-in"
CG_Y_IN = "inertia/cg-y-in"
CG_Z_IN = "inertia/cg-z-in"
IXX_SLUG_FT2 = "inertia/ixx-slugs_ft2"
IYY_SLUG_FT2 = "inertia/iyy-slugs_ft2"
IZZ_SLUG_FT2 = "inertia/izz-slugs_ft2"
IXZ_SLUG_FT2 = "inertia/ixz-slugs_ft2"
BALLAST_WEIGHT_LBS = "inertia/pointmass-weight-lbs[0]"
BALLAST_X_IN = "inertia/pointmass-location-X-inches[0]"
BALLAST_Y_IN = "inertia/pointmass-location-Y-inches[0]"
BALLAST_Z_IN = "inertia/pointmass-location-Z-inches[0]"

# controls (our FCS in the aircraft file)
SURFACE_NAMES = ("aileron", "elevator", "rudder")
THROTTLE_CMD_NORM = "fcs/throttle-cmd-norm"
THROTTLE_POS_NORM = "fcs/throttle-pos-norm"
GEAR_POS_NORM = "aero/gear-pos-norm"
THRUST_SCALE = "propulsion/thrust-scale"
"""multiplies the engine's thrust (engine faults: thrust loss, engine out)"""
THRUST_LBS = "external_reactions/thrust/magnitude"


def surface_cmd_norm(surface: str) -> str:
    return f"fcs/{surface}-cmd-norm"


def surface_pos_norm(surface: str) -> str:
    return f"fcs/{surface}-pos-norm"


def surface_pos_rad(surface: str) -> str:
    return f"fcs/{surface}-pos-rad"


def surface_actuator_norm(surface: str) -> str:
    return f"fcs/{surface}-act-norm"


def surface_limit_min_norm(surface: str) -> str:
    return f"fcs/limit/{surface}-min-norm"


def surface_limit_max_norm(surface: str) -> str:
    return f"fcs/limit/{surface}-max-norm"


def surface_jam_active(surface: str) -> str:
    return f"fcs/jam/{surface}-active"


def surface_jam_pos_norm(surface: str) -> str:
    return f"fcs/jam/{surface}-pos-norm"


def surface_actuator_input_norm(surface: str) -> str:
    """what the actuator drives toward: the command, or the stop of a runaway"""
    return f"fcs/{surface}-act-input-norm"


def surface_rate_limit_norm_s(surface: str) -> str:
    return f"fcs/degrade/{surface}-rate-limit-norm_s"


def surface_lag_rad_s(surface: str) -> str:
    return f"fcs/degrade/{surface}-lag-rad_s"


def surface_float_active(surface: str) -> str:
    return f"fcs/float/{surface}-active"


def surface_float_pos_norm(surface: str) -> str:
    return f"fcs/float/{surface}-pos-norm"


def surface_runaway_active(surface: str) -> str:
    return f"fcs/runaway/{surface}-active"


def surface_runaway_pos_norm(surface: str) -> str:
    return f"fcs/runaway/{surface}-pos-norm"


def aero_scale(coefficient: str) -> str:
    return f"aero/scale/{coefficient}"


def aero_bias(coefficient: str) -> str:
    return f"aero/bias/{coefficient}"


def aero_coefficient(coefficient: str) -> str:
    return f"aero/coefficient/{coefficient}"


# aerodynamic force and moment totals (stability/body axes as JSBSim reports them)
AERO_FORCE_WIND = ("forces/fwx-aero-lbs", "forces/fwy-aero-lbs", "forces/fwz-aero-lbs")
AERO_FORCE_BODY = ("forces/fbx-aero-lbs", "forces/fby-aero-lbs", "forces/fbz-aero-lbs")
AERO_MOMENT_BODY = ("moments/l-aero-lbsft", "moments/m-aero-lbsft", "moments/n-aero-lbsft")
