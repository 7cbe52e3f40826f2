# What each step of the plain recipe buys, in closed loop: the plain DT (train_dt_plain.yaml,
# runs/plain/, shipped until train_dt_fe.yaml: airframe mixture, command tokens, rudder jams in the
# data and three DAgger rounds flown half jammed), the
# DT shipped until 2026-12-16 (train_dt_nojam.yaml, runs/nojam/: the same mixture without jams),
# the DT of train_dt_jam.yaml (runs/jam/: jams, seven rounds only) and the DT of the
# paper-airframes recipe (train_dt_paper_airframes.yaml, runs/paper_airframes/: all-rows airframes,
# a-tokens without command), with the baseline FCS and the anchored teacher, on the fault matrix's
# eight scenarios and the six held-out faults (unseen_faults.yaml) from the same seeded test cases.
# Run the arms' pipelines first (or, for the no-jam arm, `git show 013c2fd:artifacts/dt_controller.fmu
# > runs/nojam/dt_controller.fmu`, the FMU it shipped); a missing FMU is named. The arms
# train_dt_allrows40.yaml (more all-rows draws) and train_dt_no_command_tokens.yaml (the mixture
# without command tokens) are defined but not yet flown here.
workflow: training_ablation
description: >-
  Ablation of the plain DT recipe (shipped before): rudder jams and jam-flown DAgger rounds
  against the same recipe without them and with seven rounds, and the airframe mixture and command tokens against
  the paper's all-rows airframes and token-less a-tokens, on the fault matrix and the held-out faults.
episodes: 10
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear, shifted_cg,
            damaged_tail, damaged_wing, jammed_aileron, elevator_effectiveness_loss, heavy_aft_cg,
            yaw_moment_bias, lateral_damping_loss, aileron_travel_limit]
controllers:
  - id: dt_plain
    kind: fmu
    path: runs/plain/dt_controller.fmu
  - id: dt_nojam
    kind: fmu
    path: runs/nojam/dt_controller.fmu
  - id: dt_jam
    kind: fmu
    path: runs/jam/dt_controller.fmu
  - id: dt_paper_airframes
    kind: fmu
    path: runs/paper_airframes/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-ABL-001
    text: The plain DT flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: dt_plain
    max: 0.0
