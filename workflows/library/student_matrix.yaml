# The student comparison beyond the paper's two scenarios: the Decision Transformer, LSTM, TCN and
# MLP students (their shipped FMUs, trained on the same data under the same protocol) and the
# baseline FCS on every scenario of the fault matrix and on the six held-out faults (never in
# training, its validation or the matrix), from the same seeded test cases. The summary's table
# says which student flies best where; student_comparison.yaml is the paper's Table II (nominal and
# semi-wing damage). `workflows run student_matrix.yaml --episodes 10` for 10 cases a cell.
workflow: student_matrix
description: >-
  Decision Transformer, LSTM, TCN and MLP students (controller FMUs) and the baseline FCS on the
  eight fault-matrix scenarios and the six held-out faults, each flown from the same seeded test
  cases (trimmed start inside the envelope, fault at 10 s, set-point change at 20 s).
episodes: 3
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear, shifted_cg,
            damaged_tail, damaged_wing, jammed_aileron, elevator_effectiveness_loss, heavy_aft_cg,
            yaw_moment_bias, lateral_damping_loss, aileron_travel_limit]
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
  - id: REQ-SM-001
    text: The Decision Transformer student flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: dt
    max: 0.0
  - id: REQ-SM-002
    text: The LSTM student flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: lstm
    max: 0.0
  - id: REQ-SM-003
    text: The TCN student flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: tcn
    max: 0.0
  - id: REQ-SM-004
    text: The MLP student flies the nominal test cases without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: mlp
    max: 0.0
