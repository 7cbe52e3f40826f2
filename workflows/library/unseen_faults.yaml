# Held-out faults: six faults unlike every training draw and every fault-matrix scenario
# (plant/faults.py HELD_OUT_SCENARIOS; `workflows list scenarios`): a jammed aileron, elevator
# effectiveness below the randomization's range, an overweight airframe with an aft CG, a yaw-moment
# bias past the randomization's range with the rudder free, lost roll and yaw damping, and an aileron
# travel limit. Training and its validation never fly them; they are the check that the DT has not
# been tuned to the matrix. Same test-case protocol as fault_matrix.yaml (trimmed start, fault at
# 10 s, set-point change at 20 s, gusts and sensor noise), on seeds 0..N-1.
workflow: unseen_faults
description: >-
  Six held-out faults (never in training, its validation or the fault matrix), flown by the DT
  student, the baseline FCS and the anchored teacher from the same seeded test cases.
episodes: 10
seed: 0
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [jammed_aileron, elevator_effectiveness_loss, heavy_aft_cg, yaw_moment_bias, lateral_damping_loss,
            aileron_travel_limit]
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-UNSEEN-001
    text: The Decision Transformer keeps control after the held-out fault jammed_aileron in every test case.
    metric: crash_rate
    scenario: jammed_aileron
    controller: dt
    max: 0.0
  - id: REQ-UNSEEN-002
    text: The Decision Transformer keeps control after the held-out fault elevator_effectiveness_loss in every test case.
    metric: crash_rate
    scenario: elevator_effectiveness_loss
    controller: dt
    max: 0.0
  - id: REQ-UNSEEN-003
    text: The Decision Transformer keeps control after the held-out fault heavy_aft_cg in every test case.
    metric: crash_rate
    scenario: heavy_aft_cg
    controller: dt
    max: 0.0
  - id: REQ-UNSEEN-004
    text: The Decision Transformer keeps control after the held-out fault yaw_moment_bias in every test case.
    metric: crash_rate
    scenario: yaw_moment_bias
    controller: dt
    max: 0.0
  - id: REQ-UNSEEN-005
    text: The Decision Transformer keeps control after the held-out fault lateral_damping_loss in every test case.
    metric: crash_rate
    scenario: lateral_damping_loss
    controller: dt
    max: 0.0
  - id: REQ-UNSEEN-006
    text: The Decision Transformer keeps control after the held-out fault aileron_travel_limit in every test case.
    metric: crash_rate
    scenario: aileron_travel_limit
    controller: dt
    max: 0.0
