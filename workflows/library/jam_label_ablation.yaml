# What the centred jam label and the engine-fault rounds of the shipped recipe buy, in closed loop:
# the DT shipped until the fine error features (round 12 of train_dt_jamlabel.yaml, exported into
# runs/jamlabel/: the command-margin arm's ten rounds plus rounds 11-12 that train a jammed surface's
# label to its centre, 12 with engine faults; id dt_round12), the plain DT shipped before
# (train_dt_plain.yaml, runs/plain/), the margin arm's round 10 (train_dt_margin.yaml, exported into
# runs/margin10/, see docs/training_history.md) and the engine-fault arm's DT (train_dt_engine.yaml, runs/engine/),
# with the baseline FCS and the anchored teacher, on the same seeded cases as engine_ablation.yaml:
# the fault matrix's eight scenarios, the six held-out faults of unseen_faults.yaml and the six
# engine and actuator faults. For that DT and the engine arm, thrust_loss and engine_out are
# training faults; the yaw-moment bias, whose failure led to the centred label, stays out of every
# training flight.
# About 30 min on 2 cores (1,200 flights; a run that reuses engine_ablation.yaml's episode files,
# copied into its folder, flies only that DT's 200). Run the arms' pipelines first; a
# missing FMU is named.
workflow: jam_label_ablation
description: >-
  The DT with the centred jam label and engine-fault rounds (round 12) against the plain DT shipped before, the
  command-margin arm's round 10, the engine-fault arm's DT, the FCS and the anchored teacher, on
  the fault matrix, the held-out faults and the engine and actuator faults.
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
  - id: dt_round12
    kind: fmu
    path: runs/jamlabel/dt_controller.fmu
  - id: dt_plain
    kind: fmu
    path: runs/plain/dt_controller.fmu
  - id: dt_margin
    kind: fmu
    path: runs/margin10/dt_controller.fmu
  - id: dt_engine
    kind: fmu
    path: runs/engine/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-JAMLABEL-001
    text: The DT with the centred jam label keeps control in every yaw-moment-bias flight.
    metric: crash_rate
    scenario: yaw_moment_bias
    controller: dt_round12
    max: 0.0
  - id: REQ-JAMLABEL-002
    text: Under the yaw-moment bias the centred-label DT's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: yaw_moment_bias
    controller: dt_round12
    min_of: fcs
  - id: REQ-JAMLABEL-003
    text: After the rudder jams the centred-label DT's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: jammed_rudder
    controller: dt_round12
    min_of: fcs
