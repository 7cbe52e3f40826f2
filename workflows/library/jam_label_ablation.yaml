# What the centred jam label buys, in closed loop: the shipped DT (train_dt.yaml, round 8), round 10
# of the command-margin arm (train_dt_margin.yaml; exported into runs/margin10/, see the README), the
# engine-fault arm's DT (train_dt_engine.yaml, runs/engine/) and the centred-jam-label arm's
# (train_dt_jamlabel.yaml, runs/jamlabel/: the margin arm's ten rounds plus two that train a jammed
# surface's label to its centre, the second with engine faults), with the baseline FCS and the
# anchored teacher, on the same seeded cases as engine_ablation.yaml: the fault matrix's eight
# scenarios, the six held-out faults of unseen_faults.yaml and the six engine and actuator faults.
# For the centred-label arm, thrust_loss and engine_out are training faults (its round 12); the
# yaw-moment bias, which the jam-trained DTs read as a jammed rudder, stays held out.
# About 30 min on 2 cores (1,200 flights; a run that reuses engine_ablation.yaml's episode files,
# copied into its folder, flies only the new DT's 200). Run train_dt_jamlabel.yaml first; a missing
# FMU is named.
workflow: jam_label_ablation
description: >-
  The shipped DT, the command-margin arm's round 10, the engine-fault arm's DT and the
  centred-jam-label arm's DT against the FCS and the anchored teacher, on the fault matrix, the
  held-out faults and the engine and actuator faults.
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
    path: artifacts/dt_controller.fmu
  - id: dt_margin
    kind: fmu
    path: runs/margin10/dt_controller.fmu
  - id: dt_engine
    kind: fmu
    path: runs/engine/dt_controller.fmu
  - id: dt_jamlabel
    kind: fmu
    path: runs/jamlabel/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-JAMLABEL-001
    text: The DT of the centred-jam-label arm keeps control in every yaw-moment-bias flight.
    metric: crash_rate
    scenario: yaw_moment_bias
    controller: dt_jamlabel
    max: 0.0
  - id: REQ-JAMLABEL-002
    text: Under the yaw-moment bias the centred-jam-label arm's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: yaw_moment_bias
    controller: dt_jamlabel
    min_of: fcs
  - id: REQ-JAMLABEL-003
    text: After the rudder jams the centred-jam-label arm's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: jammed_rudder
    controller: dt_jamlabel
    min_of: fcs
