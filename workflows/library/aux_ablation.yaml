# What the shipped recipe's last changes buy, in closed loop: the shipped DT (train_dt.yaml: the gate's
# polish of the 0.3 / 0.7 weight average of rounds 15 and 18) against each step that led to it, all
# with the shipped envelope: that average unpolished, the DT shipped before the polish (`workflows
# export-round train_dt.yaml --average 15:0.3,18:0.7 --platforms linux64`), train_dt_fe.yaml's DT
# (no auxiliary head, 15 rounds; shipped until 2026-12-24; runs/fe/),
# the head's round 15 (`workflows export-round train_dt_aux.yaml --round 15 --platforms linux64`),
# round 18 after three rounds with aileron jams (`workflows export-round train_dt_aux_ail.yaml --round
# 18 --platforms linux64`) and round 18 with the dihedral faults too, the round the average takes
# (`workflows export-round train_dt_aux_dih.yaml --round 18 --platforms linux64`), the FCS and the
# anchored teacher, on integral_ablation.yaml's seeded cases: the fault matrix's eight scenarios, the
# six held-out faults of unseen_faults.yaml and the six engine and actuator faults. For the shipped
# DT the jammed aileron and the semi-wing damage's reversed dihedral lie inside its training
# families; for train_dt_fe.yaml's DT and the head's round 15 they do not. About 15 min on 2 cores
# (1,600 flights). Run the pipelines and exports first; a missing FMU is named.
workflow: aux_ablation
description: >-
  The shipped DT (the polish of a weight average of rounds 15 and 18 of the auxiliary-head recipe) against
  that average unpolished, the DT shipped before the head, the head's round 15, the aileron-jam rounds' round 18 and the dihedral rounds'
  round 18, the FCS and the anchored teacher, on the fault matrix, the held-out faults and the engine
  and actuator faults.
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
    path: artifacts/dt_controller.fmu
  - id: dt_avg37
    kind: fmu
    path: runs/train_dt_average_r15w0_3_r18w0_7/dt_average_r15w0_3_r18w0_7.fmu
  - id: dt_fe
    kind: fmu
    path: runs/fe/dt_controller.fmu
  - id: dt_aux_round15
    kind: fmu
    path: runs/train_dt_aux_round15/dt_aux_round15.fmu
  - id: dt_ail_round18
    kind: fmu
    path: runs/train_dt_aux_ail_round18/dt_ail_round18.fmu
  - id: dt_dih_round18
    kind: fmu
    path: runs/train_dt_aux_dih_round18/dt_dih_round18.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-AUX-001
    text: The shipped DT's mean return after the jammed rudder is at least that of the DT shipped before it on the same test cases.
    metric: return_mean
    scenario: jammed_rudder
    controller: dt
    min_of: dt_fe
  - id: REQ-AUX-002
    text: The shipped DT's mean return after semi-wing damage is at least that of the DT shipped before it on the same test cases.
    metric: return_mean
    scenario: damaged_wing
    controller: dt
    min_of: dt_fe
  - id: REQ-AUX-003
    text: The shipped DT keeps control in every nominal flight.
    metric: crash_rate
    scenario: nominal
    controller: dt
    max: 0.0
