# The paper's Table I (comparison study) as a campaign: nominal and the seven faults, each flown by the
# Decision Transformer and the paper's other controllers from the same seeded test cases (trimmed start
# inside the envelope, fault at 10 s, set-point change at 20 s, 100 s, gusts and sensor noise on):
#   dt                the shipped Decision Transformer student (artifacts/dt_controller.fmu, train_dt.yaml)
#   rl                SAC on the nominal airframe, no randomization (train_rl.yaml), the paper's "RL"
#   rl_dr             RecurrentPPO (LSTM) under the paper's randomization (train_rl_dr.yaml), "RL+DR"
#   fcs_rl            the FCS with an RL gain scheduler (RecurrentPPO) in one FMU (train_fcs_rl.yaml), "FCS+RL"
#   fcs               the baseline cascaded-PID FCS, engaged at each case's trim
#   teacher_anchored  the privileged teacher that labels the DT's data (true state and parameters)
# Every learned controller flies as its native controller FMU. The three RL FMUs do not exist until their
# pipelines ship them to artifacts/, so `workflows validate rl_comparison.yaml` passes while
# `workflows run rl_comparison.yaml` refuses to start (exit 2), naming the missing FMUs.
# `workflows run rl_comparison.yaml --episodes 10` gives the issue's table; --episodes 100 the paper's scale.
workflow: rl_comparison
description: >-
  Nominal and the seven fault scenarios of Giral et al.'s comparison study, flown by the Decision
  Transformer, the RL baselines (RL, RL+DR, FCS+RL), the baseline FCS and the anchored teacher from the
  same seeded test cases (trimmed start inside the envelope, fault at 10 s, set-point change at 20 s).
episodes: 3
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear, shifted_cg,
            damaged_tail, damaged_wing]
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: rl
    kind: fmu
    path: artifacts/rl_controller.fmu
  - id: rl_dr
    kind: fmu
    path: artifacts/rl_dr_controller.fmu
  - id: fcs_rl
    kind: fmu
    path: artifacts/fcs_rl_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
