# What the integral action buys, in closed loop: train_dt_fe.yaml's DT (shipped until 2026-12-24, in
# runs/fe/; with the integral action, training/integral.py) against the same recipe without it (train_dt_nointegral.yaml: round 14, the DT
# shipped before; exported to runs/nointegral/), the FCS and the anchored teacher,
# on fine_errors_ablation.yaml's seeded cases: the fault matrix's eight scenarios, the six held-out faults
# of unseen_faults.yaml and the six engine and actuator faults (thrust_loss and engine_out are training
# faults of both DTs). About 20 min on 2 cores (800 flights; a run that reuses fine_errors_ablation.yaml's
# episode files, copied into its folder, flies only that DT's 200). Run the arms' pipelines
# first (train_dt_fe.yaml; train_dt_nointegral.yaml: it resumes train_dt_fe.yaml's folders, minutes); a missing FMU is named.
workflow: integral_ablation
description: >-
  train_dt_fe.yaml's DT (integral action) against the same recipe without it (round 14), the FCS and the
  anchored teacher, on the fault matrix, the held-out faults and the engine and actuator faults.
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
  - id: dt
    kind: fmu
    path: runs/fe/dt_controller.fmu
  - id: dt_nointegral
    kind: fmu
    path: runs/nointegral/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-INT-001
    text: With the integral action the DT's mean return after semi-wing damage is at least the same recipe's without it (round 14) on the same test cases.
    metric: return_mean
    scenario: damaged_wing
    controller: dt
    min_of: dt_nointegral
  - id: REQ-INT-002
    text: With the integral action the DT keeps control in every jammed-rudder flight.
    metric: crash_rate
    scenario: jammed_rudder
    controller: dt
    max: 0.0
