# What the command margin buys, in closed loop: the plain DT (train_dt_plain.yaml, runs/plain/,
# shipped until train_dt_fe.yaml: round 8 of ten DAgger
# rounds with a plain tanh) against the DT of the margin arm (train_dt_margin.yaml, runs/margin/:
# the same expert data and first training, eight rounds that fine-tune under the command margin,
# 1.1 x tanh clipped at the stops), with the baseline FCS and the anchored teacher, from the same
# seeded test cases: the fault matrix's eight scenarios, the six held-out faults of
# unseen_faults.yaml, and the six engine and actuator faults (plant/faults.py
# ENGINE_ACTUATOR_SCENARIOS), which no training flight, validation case or matrix cell contains
# either: a second held-out set, and the one that asks most of the throttle (half thrust, no thrust).
# About 17 min on 2 cores (800 flights). Run train_dt_margin.yaml first; a missing FMU is named.
workflow: margin_ablation
description: >-
  The plain DT (shipped before) against the DT of the command-margin arm, the FCS and the anchored
  teacher, on the fault matrix, the held-out faults and the engine and actuator faults.
episodes: 10
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear, shifted_cg,
            damaged_tail, damaged_wing, jammed_aileron, elevator_effectiveness_loss, heavy_aft_cg,
            yaw_moment_bias, lateral_damping_loss, aileron_travel_limit, thrust_loss, engine_out,
            slow_elevator, sluggish_aileron, floating_rudder, rudder_runaway]
controllers:
  - id: dt_plain
    kind: fmu
    path: runs/plain/dt_controller.fmu
  - id: dt_margin
    kind: fmu
    path: runs/margin/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-MARGIN-001
    text: The DT of the margin arm keeps control in every semi-wing-damage test case.
    metric: crash_rate
    scenario: damaged_wing
    controller: dt_margin
    max: 0.0
  - id: REQ-MARGIN-002
    text: After the landing gear deploys the margin arm's RMS airspeed error is at most the plain DT's.
    metric: rms_vt_fps
    scenario: landing_gear
    controller: dt_margin
    max_of: dt_plain
