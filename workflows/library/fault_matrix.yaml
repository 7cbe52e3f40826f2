# The paper's comparison study as a model-in-the-loop campaign: nominal plus the seven faults,
# fault at 10 s, one set-point change at 20 s, 100 s episodes, gusts and sensor noise on.
# `workflows run fault_matrix.yaml --episodes 100` gives the paper's scale.
# Controllers: the Decision Transformer student as its shipped FMU (artifacts/dt_controller.fmu,
# made by train_dt.yaml), the baseline FCS and the privileged teacher (it reads the true state
# and the physical parameters: the upper bound a student can reach).
workflow: fault_matrix
description: >-
  Nominal and the seven fault scenarios of Giral et al., each flown by every controller from the
  same seeded test cases (trimmed start inside the envelope, fault at 10 s, set-point change at 20 s).
episodes: 3
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear, shifted_cg,
            damaged_tail, damaged_wing]
# the report's DT attention maps before and after the fault, and its Lyapunov energy V(s)
attention_onnx: artifacts/dt_attention.onnx
attention_controller: dt
lyapunov_onnx: artifacts/lyapunov.onnx
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher
    kind: teacher
requirements:
  - id: REQ-DT-001
    text: The Decision Transformer student flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: dt
    max: 0.0
  - id: REQ-DT-002
    text: No loss of control after semi-wing damage (Decision Transformer student).
    metric: crash_rate
    scenario: damaged_wing
    controller: dt
    max: 0.0
  - id: REQ-DT-003
    text: After a jammed rudder the Decision Transformer student's RMS heading error is at most the baseline FCS's on the same test cases.
    metric: rms_psi_deg
    scenario: jammed_rudder
    controller: dt
    max_of: fcs
  - id: REQ-DT-010
    text: In nominal the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: nominal
    controller: dt
    min_of: fcs
  - id: REQ-DT-011
    text: In jammed_rudder the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: jammed_rudder
    controller: dt
    min_of: fcs
  - id: REQ-DT-012
    text: In broken_aileron the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: broken_aileron
    controller: dt
    min_of: fcs
  - id: REQ-DT-013
    text: In saturated_elevator the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: saturated_elevator
    controller: dt
    min_of: fcs
  - id: REQ-DT-014
    text: In landing_gear the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: landing_gear
    controller: dt
    min_of: fcs
  - id: REQ-DT-015
    text: In shifted_cg the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: shifted_cg
    controller: dt
    min_of: fcs
  - id: REQ-DT-016
    text: In damaged_tail the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: damaged_tail
    controller: dt
    min_of: fcs
  - id: REQ-DT-017
    text: In damaged_wing the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: damaged_wing
    controller: dt
    min_of: fcs
  - id: REQ-FCS-001
    text: The baseline FCS flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: fcs
    max: 0.0
  - id: REQ-FCS-002
    text: In nominal flight the baseline FCS keeps the RMS altitude error below 500 ft over a 100 s case with a set-point change.
    metric: rms_h_ft
    scenario: nominal
    controller: fcs
    max: 500.0
  - id: REQ-FCS-003
    text: No loss of control after semi-wing damage (baseline FCS).
    metric: crash_rate
    scenario: damaged_wing
    controller: fcs
    max: 0.0
  - id: REQ-TEACHER-001
    text: The privileged teacher flies every test case of semi-wing damage without loss of control.
    metric: crash_rate
    scenario: damaged_wing
    controller: teacher
    max: 0.0
  - id: REQ-TEACHER-002
    text: The privileged teacher flies every nominal test case without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: teacher
    max: 0.0
