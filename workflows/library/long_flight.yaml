# Issue 12's long-flight check as a campaign: one simulated hour (36,000 steps of 0.1 s) of nominal
# flight through the shipped DT FMU and the baseline FCS from the same seeded test cases (one
# set-point change at 20 s, then an hour of holding it, gusts and sensor noise on). The requirements
# ask for no loss of control, and for the DT's RMS heading and airspeed errors from 60 s on (after the
# set-point change has settled) to be at most 1.5x the FCS's on the same cases. The workflow's fixed
# seed 7 is the case quoted in the issue; --episodes N flies seeds 7..7+N-1. About 1 min a flight.
workflow: long_flight
description: >-
  One simulated hour of nominal flight (36,000 steps) by the shipped DT FMU and the baseline FCS, from
  the same seeded test case; tracking errors after the set-point change has settled, and no crash.
episodes: 1
seed: 7
steps: 36000
fault_time_s: 10.0
setpoint_time_s: 20.0
scenarios: [nominal]
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: fcs
    kind: fcs
requirements:
  - id: REQ-LONG-001
    text: The Decision Transformer student flies one hour of nominal flight without loss of control.
    metric: crash_rate
    scenario: nominal
    controller: dt
    max: 0.0
  - id: REQ-LONG-002
    text: From 60 s on, the DT's RMS heading error is at most 1.5x the baseline FCS's on the same case.
    metric: rms_psi_deg
    scenario: nominal
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-LONG-003
    text: From 60 s on, the DT's RMS airspeed error is at most 1.5x the baseline FCS's on the same case.
    metric: rms_vt_fps
    scenario: nominal
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-LONG-004
    text: Over the whole hour the DT's RMS altitude error is at most 1.5x the baseline FCS's on the same case.
    metric: rms_h_ft
    scenario: nominal
    controller: dt
    max_of: fcs
    factor: 1.5
