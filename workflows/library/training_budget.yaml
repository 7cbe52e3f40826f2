# The training-budget experiment as a model-in-the-loop campaign: the paper-airframes DT
# (train_dt_paper_airframes.yaml, runs/paper_airframes/dt_controller.fmu, the DT shipped until the
# airframe mixture) next to the same recipe at 2.2 times the training steps
# (train_dt_long.yaml, which writes runs/long/dt_long_controller.fmu; run it first, a missing FMU is
# named) and the baseline FCS, on nominal and the seven faults from the same seeded test cases.
workflow: training_budget
description: >-
  The paper-airframes Decision Transformer (shipped until the airframe mixture) against the same
  recipe trained 2.2 times as long, and the baseline FCS, on nominal and the seven fault scenarios of Giral et al.
episodes: 10
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear, shifted_cg,
            damaged_tail, damaged_wing]
controllers:
  - id: dt_paper_airframes
    kind: fmu
    path: runs/paper_airframes/dt_controller.fmu
  - id: dt_long
    kind: fmu
    path: runs/long/dt_long_controller.fmu
  - id: fcs
    kind: fcs
requirements:
  - id: REQ-BUD-001
    text: The DT trained 2.2 times as long flies every test case of the jammed rudder without loss of control.
    metric: crash_rate
    scenario: jammed_rudder
    controller: dt_long
    max: 0.0
