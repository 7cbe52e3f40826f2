# The paper's student comparison: the Decision Transformer against the LSTM, TCN and MLP students
# distilled from the same privileged teacher, and the baseline FCS, nominal and after semi-wing
# damage. Every student flies as its controller FMU (one ONNX step-model contract, one FMU build);
# the FMUs come from the training pipeline (issue 3) and do not exist until it ships them, so
# `workflows validate student_comparison.yaml` passes while `workflows run` refuses to start,
# naming the missing FMUs.
workflow: student_comparison
description: >-
  Decision Transformer, LSTM, TCN and MLP students (controller FMUs) and the baseline FCS, nominal
  and with semi-wing damage, each flown from the same seeded test cases (trimmed start inside the
  envelope, fault at 10 s, set-point change at 20 s).
episodes: 3
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, damaged_wing]
# the report's DT attention maps before and after the fault (training/attention.py probe, made with the FMU)
attention_onnx: artifacts/dt_attention.onnx
attention_controller: dt
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: lstm
    kind: fmu
    path: artifacts/lstm_controller.fmu
  - id: tcn
    kind: fmu
    path: artifacts/tcn_controller.fmu
  - id: mlp
    kind: fmu
    path: artifacts/mlp_controller.fmu
  - id: fcs
    kind: fcs
requirements:
  - id: REQ-DT-001
    text: The Decision Transformer flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: dt
    max: 0.0
  - id: REQ-DT-002
    text: The Decision Transformer keeps control after semi-wing damage in every test case.
    metric: crash_rate
    scenario: damaged_wing
    controller: dt
    max: 0.0
  - id: REQ-DT-003
    text: After semi-wing damage the Decision Transformer keeps the RMS altitude error below 500 ft over a 100 s case with a set-point change.
    metric: rms_h_ft
    scenario: damaged_wing
    controller: dt
    max: 500.0
