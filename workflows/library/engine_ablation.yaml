# What the engine-fault rounds buy, in closed loop: the plain DT (train_dt_plain.yaml, runs/plain/,
# shipped until train_dt_fe.yaml: round 8 of ten
# DAgger rounds with a plain tanh), round 10 of the command-margin arm (train_dt_margin.yaml, ten
# rounds under the command margin; the engine arm's starting point, exported from
# runs/train/dt_margin/round-10 into runs/margin10/, see docs/training_history.md) and the DT of the engine-fault
# arm (train_dt_engine.yaml, runs/engine/: those ten rounds plus three whose flights lose engine
# thrust), with the baseline FCS and the anchored teacher, from the same seeded test cases: the fault
# matrix's eight scenarios, the six held-out faults of unseen_faults.yaml, and the six engine and
# actuator faults (plant/faults.py ENGINE_ACTUATOR_SCENARIOS). For the engine arm, thrust_loss and
# engine_out lie inside its training family (thrust scale 0-0.7 from a random time); the other
# sixteen faults and scenarios stay as unseen for it as for the others.
# About 25 min on 2 cores (1,000 flights). Run train_dt_engine.yaml first; a missing FMU is named.
workflow: engine_ablation
description: >-
  The plain DT (shipped before), the DT of the command-margin arm and the DT of the engine-fault
  arm against the
  FCS and the anchored teacher, on the fault matrix, the held-out faults and the engine and actuator
  faults.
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
    path: runs/margin10/dt_controller.fmu
  - id: dt_engine
    kind: fmu
    path: runs/engine/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-ENGINE-001
    text: The DT of the engine-fault arm keeps control in every engine-out glide.
    metric: crash_rate
    scenario: engine_out
    controller: dt_engine
    max: 0.0
  - id: REQ-ENGINE-002
    text: With the engine out the engine-fault arm's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: engine_out
    controller: dt_engine
    min_of: fcs
  - id: REQ-ENGINE-003
    text: In nominal flight the engine-fault arm's mean return is at least the plain DT's on the same test cases.
    metric: return_mean
    scenario: nominal
    controller: dt_engine
    min_of: dt_plain
