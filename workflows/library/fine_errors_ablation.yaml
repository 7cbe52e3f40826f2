# What the fine error features buy, in closed loop: train_dt_fe.yaml's DT (in runs/fe/, shipped until
# 2026-12-24; the fine error features from round 13) against the DT shipped before (round 12 of the same recipe,
# without them: train_dt_jamlabel.yaml's export in runs/jamlabel/), with the engine-fault arm, the
# FCS and the anchored teacher, on jam_label_ablation.yaml's seeded cases: the fault matrix's eight
# scenarios, the six held-out faults of unseen_faults.yaml and the six engine and actuator faults
# (thrust_loss and engine_out are training faults of both DTs). The rounds arm
# (train_dt_rounds.yaml: the same rounds without the features) ships round 12 again by its
# validation, so dt_round12 stands for it too.
# About 25 min on 2 cores (1,000 flights; a run that reuses jam_label_ablation.yaml's episode files,
# copied into its folder, with the DT shipped before renamed dt_round12, flies only
# train_dt_fe.yaml's DT's 200). Run the arms' pipelines first; a missing FMU is named.
workflow: fine_errors_ablation
description: >-
  train_dt_fe.yaml's DT (fine error features) against the DT shipped before (round 12, without them), the
  engine-fault arm's DT, the FCS and the anchored teacher, on the fault matrix, the held-out faults
  and the engine and actuator faults.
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
  - id: dt_round12
    kind: fmu
    path: runs/jamlabel/dt_controller.fmu
  - id: dt_engine
    kind: fmu
    path: runs/engine/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-FINE-001
    text: With the fine error features the DT's nominal mean return is at least the DT's without them (round 12) on the same test cases.
    metric: return_mean
    scenario: nominal
    controller: dt
    min_of: dt_round12
  - id: REQ-FINE-002
    text: With the fine error features the DT keeps control in every nominal flight.
    metric: crash_rate
    scenario: nominal
    controller: dt
    max: 0.0
