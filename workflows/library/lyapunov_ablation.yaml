# The Lyapunov ablation as a model-in-the-loop campaign: the three-round DT with the Lyapunov term
# (train_dt_cpu1h.yaml) and without it (train_dt_cpu1h_nolyap.yaml, lyapunov_gamma 0), the same
# recipe and expert data otherwise, next to the baseline FCS, on nominal and the seven faults from
# the same seeded test cases. Both FMUs are written under runs/ablation/ by those two pipelines (run
# them first; a missing FMU is named). The report's energy plots evaluate the Lyapunov arm's V(s)
# along every controller's flights.
workflow: lyapunov_ablation
description: >-
  Decision Transformer with and without the neural Lyapunov loss (same data, schedule and DAgger
  rounds), and the baseline FCS, on nominal and the seven fault scenarios of Giral et al.
episodes: 10
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear, shifted_cg,
            damaged_tail, damaged_wing]
lyapunov_onnx: runs/ablation/lyapunov.onnx
controllers:
  - id: dt
    kind: fmu
    path: runs/ablation/dt_controller.fmu
  - id: dt_no_lyapunov
    kind: fmu
    path: runs/ablation/dt_no_lyapunov_controller.fmu
  - id: fcs
    kind: fcs
requirements:
  - id: REQ-ABL-001
    text: The DT trained with the Lyapunov term flies every test case of semi-wing damage without loss of control.
    metric: crash_rate
    scenario: damaged_wing
    controller: dt
    max: 0.0
  - id: REQ-ABL-002
    text: The DT trained without the Lyapunov term flies every test case of semi-wing damage without loss of control.
    metric: crash_rate
    scenario: damaged_wing
    controller: dt_no_lyapunov
    max: 0.0
