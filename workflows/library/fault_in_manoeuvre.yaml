# Held-out timing: the fault matrix's eight scenarios with the fault striking in the middle of the
# manoeuvre, not before it. The matrix (fault_matrix.yaml) switches the fault on at 10 s, in level
# flight, and changes the set-points at 20 s; every training flight and the gate fly that order too, or
# faults at random times with random set-point changes. Here the set-points change at 20 s and the
# fault strikes at 35 s, in the turn and climb, on seeds 100..109 (the matrix flies 0..9), so a student
# that had learnt the matrix's sequence (identify the fault in level flight, then manoeuvre) would show
# it. Same test-case protocol otherwise (trimmed start, gusts and sensor noise).
workflow: fault_in_manoeuvre
description: >-
  The fault matrix's eight scenarios with the fault at 35 s, in the middle of the manoeuvre that the
  set-point change at 20 s starts, on seeds 100..109: the DT student, the baseline FCS and the anchored
  teacher from the same seeded test cases.
episodes: 10
seed: 100
steps: 1000
fault_time_s: 35.0
setpoint_time_s: 20.0
scenarios: [nominal, jammed_rudder, broken_aileron, saturated_elevator, landing_gear,
            shifted_cg, damaged_tail, damaged_wing]
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
requirements:
  - id: REQ-MAN-001
    text: In nominal flight (no fault) the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: nominal
    controller: dt
    max: 0.0
  - id: REQ-MAN-002
    text: With the jammed_rudder fault striking in the manoeuvre, the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: jammed_rudder
    controller: dt
    max: 0.0
  - id: REQ-MAN-003
    text: With the broken_aileron fault striking in the manoeuvre, the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: broken_aileron
    controller: dt
    max: 0.0
  - id: REQ-MAN-004
    text: With the saturated_elevator fault striking in the manoeuvre, the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: saturated_elevator
    controller: dt
    max: 0.0
  - id: REQ-MAN-005
    text: With the landing_gear fault striking in the manoeuvre, the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: landing_gear
    controller: dt
    max: 0.0
  - id: REQ-MAN-006
    text: With the shifted_cg fault striking in the manoeuvre, the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: shifted_cg
    controller: dt
    max: 0.0
  - id: REQ-MAN-007
    text: With the damaged_tail fault striking in the manoeuvre, the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: damaged_tail
    controller: dt
    max: 0.0
  - id: REQ-MAN-008
    text: With the damaged_wing fault striking in the manoeuvre, the Decision Transformer student keeps control in every test case.
    metric: crash_rate
    scenario: damaged_wing
    controller: dt
    max: 0.0
  - id: REQ-MAN-011
    text: In nominal flight (no fault) the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: nominal
    controller: dt
    min_of: fcs
  - id: REQ-MAN-012
    text: With the jammed_rudder fault striking in the manoeuvre, the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: jammed_rudder
    controller: dt
    min_of: fcs
  - id: REQ-MAN-013
    text: With the broken_aileron fault striking in the manoeuvre, the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: broken_aileron
    controller: dt
    min_of: fcs
  - id: REQ-MAN-014
    text: With the saturated_elevator fault striking in the manoeuvre, the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: saturated_elevator
    controller: dt
    min_of: fcs
  - id: REQ-MAN-015
    text: With the landing_gear fault striking in the manoeuvre, the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: landing_gear
    controller: dt
    min_of: fcs
  - id: REQ-MAN-016
    text: With the shifted_cg fault striking in the manoeuvre, the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: shifted_cg
    controller: dt
    min_of: fcs
  - id: REQ-MAN-017
    text: With the damaged_tail fault striking in the manoeuvre, the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: damaged_tail
    controller: dt
    min_of: fcs
  - id: REQ-MAN-018
    text: With the damaged_wing fault striking in the manoeuvre, the Decision Transformer student's mean return is at least the baseline FCS's on the same test cases.
    metric: return_mean
    scenario: damaged_wing
    controller: dt
    min_of: fcs
