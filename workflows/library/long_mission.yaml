# Held-out long missions: one simulated hour (36,000 steps) of twelve set-point changes, one every
# 5 min (climbs and descents of 400-1,000 ft, turns of 45-90 deg, speed changes of 15-30 ft/s, some
# combined), with a fault that strikes 30 s into the third manoeuvre (630 s) and stays to the end.
# long_flight.yaml holds one set-point for an hour in nominal flight; training and the gate fly 100 s
# with one set-point change; here the student must keep identifying the fault and tracking through
# eleven more manoeuvres over the hour. Nominal (started at 8,000 and 16,000 ft), the matrix's jammed
# rudder and semi-wing damage and the held-out yaw-moment bias, each at two severities (a sweep), gusts
# and sensor noise on; the shipped DT, the baseline FCS and the anchored teacher fly the same cases.
# Written once as a held-out check (2026-12-25), never used to choose a DT. About 1 min a flight.
workflow: long_mission
description: >-
  One-hour missions of twelve set-point changes, nominal and with a jammed rudder, semi-wing damage or
  the held-out yaw-moment bias striking at 630 s, at two severities or altitudes each: the DT student,
  the baseline FCS and the anchored teacher from the same cases; no loss of control, return and RMS
  tracking errors against the FCS's.
steps: 36000
scenarios: []
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
sweep:
  - id: mission_nominal
    h_ft: [8000, 16000]
    case:
      description: No fault, started at 8,000 and 16,000 ft.
      initial: {vt_fps: 300, psi_deg: 0}
      setpoints:
        - {time_s: 60, h_ft: 800, relative: true}
        - {time_s: 300, psi_deg: 90, relative: true}
        - {time_s: 600, vt_fps: 25, relative: true}
        - {time_s: 900, h_ft: -1000, relative: true}
        - {time_s: 1200, psi_deg: -60, relative: true}
        - {time_s: 1500, vt_fps: -30, relative: true}
        - {time_s: 1800, h_ft: 600, psi_deg: 45, relative: true}
        - {time_s: 2100, psi_deg: 90, relative: true}
        - {time_s: 2400, h_ft: -400, vt_fps: 20, relative: true}
        - {time_s: 2700, psi_deg: -90, relative: true}
        - {time_s: 3000, h_ft: 1000, relative: true}
        - {time_s: 3300, psi_deg: -75, vt_fps: -15, relative: true}
      seed: 31
  - id: mission_jammed_rudder
    severity: [0.5, 1.0]
    case:
      description: The matrix's rudder jam (at half and at its full 15 deg) 30 s into the third manoeuvre.
      initial: {h_ft: 10000, vt_fps: 300, psi_deg: 0}
      setpoints:
        - {time_s: 60, h_ft: 800, relative: true}
        - {time_s: 300, psi_deg: 90, relative: true}
        - {time_s: 600, vt_fps: 25, relative: true}
        - {time_s: 900, h_ft: -1000, relative: true}
        - {time_s: 1200, psi_deg: -60, relative: true}
        - {time_s: 1500, vt_fps: -30, relative: true}
        - {time_s: 1800, h_ft: 600, psi_deg: 45, relative: true}
        - {time_s: 2100, psi_deg: 90, relative: true}
        - {time_s: 2400, h_ft: -400, vt_fps: 20, relative: true}
        - {time_s: 2700, psi_deg: -90, relative: true}
        - {time_s: 3000, h_ft: 1000, relative: true}
        - {time_s: 3300, psi_deg: -75, vt_fps: -15, relative: true}
      faults:
        - {fault: jammed_rudder, onset_s: 630}
      seed: 32
  - id: mission_damaged_wing
    severity: [0.6, 1.0]
    case:
      description: The matrix's semi-wing damage (at 0.6 and at its full severity) 30 s into the third manoeuvre.
      initial: {h_ft: 10000, vt_fps: 300, psi_deg: 0}
      setpoints:
        - {time_s: 60, h_ft: 800, relative: true}
        - {time_s: 300, psi_deg: 90, relative: true}
        - {time_s: 600, vt_fps: 25, relative: true}
        - {time_s: 900, h_ft: -1000, relative: true}
        - {time_s: 1200, psi_deg: -60, relative: true}
        - {time_s: 1500, vt_fps: -30, relative: true}
        - {time_s: 1800, h_ft: 600, psi_deg: 45, relative: true}
        - {time_s: 2100, psi_deg: 90, relative: true}
        - {time_s: 2400, h_ft: -400, vt_fps: 20, relative: true}
        - {time_s: 2700, psi_deg: -90, relative: true}
        - {time_s: 3000, h_ft: 1000, relative: true}
        - {time_s: 3300, psi_deg: -75, vt_fps: -15, relative: true}
      faults:
        - {fault: damaged_wing, onset_s: 630}
      seed: 33
  - id: mission_yaw_moment_bias
    severity: [0.5, 1.0]
    case:
      description: The held-out yaw-moment bias (Cn0 += 0.0075 and 0.015) 30 s into the third manoeuvre.
      initial: {h_ft: 10000, vt_fps: 300, psi_deg: 0}
      setpoints:
        - {time_s: 60, h_ft: 800, relative: true}
        - {time_s: 300, psi_deg: 90, relative: true}
        - {time_s: 600, vt_fps: 25, relative: true}
        - {time_s: 900, h_ft: -1000, relative: true}
        - {time_s: 1200, psi_deg: -60, relative: true}
        - {time_s: 1500, vt_fps: -30, relative: true}
        - {time_s: 1800, h_ft: 600, psi_deg: 45, relative: true}
        - {time_s: 2100, psi_deg: 90, relative: true}
        - {time_s: 2400, h_ft: -400, vt_fps: 20, relative: true}
        - {time_s: 2700, psi_deg: -90, relative: true}
        - {time_s: 3000, h_ft: 1000, relative: true}
        - {time_s: 3300, psi_deg: -75, vt_fps: -15, relative: true}
      faults:
        - {fault: yaw_moment_bias, onset_s: 630}
      seed: 34
requirements:
  - id: REQ-MISSION-001
    text: Over the hour's missions in nominal flight, the Decision Transformer student keeps control in every case.
    metric: crash_rate
    scenario: mission_nominal
    controller: dt
    max: 0.0
  - id: REQ-MISSION-002
    text: Over the hour's missions in nominal flight, the DT's mean return is at least the baseline FCS's on the same cases.
    metric: return_mean
    scenario: mission_nominal
    controller: dt
    min_of: fcs
  - id: REQ-MISSION-003
    text: Over the hour's missions in nominal flight, from 60 s on, the DT's RMS heading error is at most 1.5x the baseline FCS's.
    metric: rms_psi_deg
    scenario: mission_nominal
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-004
    text: Over the hour's missions in nominal flight, from 60 s on, the DT's RMS altitude error is at most 1.5x the baseline FCS's.
    metric: rms_h_ft
    scenario: mission_nominal
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-005
    text: Over the hour's missions in nominal flight, from 60 s on, the DT's RMS airspeed error is at most 1.5x the baseline FCS's.
    metric: rms_vt_fps
    scenario: mission_nominal
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-006
    text: Over the hour's missions with the jammed_rudder, the Decision Transformer student keeps control in every case.
    metric: crash_rate
    scenario: mission_jammed_rudder
    controller: dt
    max: 0.0
  - id: REQ-MISSION-007
    text: Over the hour's missions with the jammed_rudder, the DT's mean return is at least the baseline FCS's on the same cases.
    metric: return_mean
    scenario: mission_jammed_rudder
    controller: dt
    min_of: fcs
  - id: REQ-MISSION-008
    text: Over the hour's missions with the jammed_rudder, from 60 s on, the DT's RMS heading error is at most 1.5x the baseline FCS's.
    metric: rms_psi_deg
    scenario: mission_jammed_rudder
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-009
    text: Over the hour's missions with the jammed_rudder, from 60 s on, the DT's RMS altitude error is at most 1.5x the baseline FCS's.
    metric: rms_h_ft
    scenario: mission_jammed_rudder
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-010
    text: Over the hour's missions with the jammed_rudder, from 60 s on, the DT's RMS airspeed error is at most 1.5x the baseline FCS's.
    metric: rms_vt_fps
    scenario: mission_jammed_rudder
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-011
    text: Over the hour's missions with the semi-wing damage, the Decision Transformer student keeps control in every case.
    metric: crash_rate
    scenario: mission_damaged_wing
    controller: dt
    max: 0.0
  - id: REQ-MISSION-012
    text: Over the hour's missions with the semi-wing damage, the DT's mean return is at least the baseline FCS's on the same cases.
    metric: return_mean
    scenario: mission_damaged_wing
    controller: dt
    min_of: fcs
  - id: REQ-MISSION-013
    text: Over the hour's missions with the semi-wing damage, from 60 s on, the DT's RMS heading error is at most 1.5x the baseline FCS's.
    metric: rms_psi_deg
    scenario: mission_damaged_wing
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-014
    text: Over the hour's missions with the semi-wing damage, from 60 s on, the DT's RMS altitude error is at most 1.5x the baseline FCS's.
    metric: rms_h_ft
    scenario: mission_damaged_wing
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-015
    text: Over the hour's missions with the semi-wing damage, from 60 s on, the DT's RMS airspeed error is at most 1.5x the baseline FCS's.
    metric: rms_vt_fps
    scenario: mission_damaged_wing
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-016
    text: Over the hour's missions with the yaw-moment bias (held out), the Decision Transformer student keeps control in every case.
    metric: crash_rate
    scenario: mission_yaw_moment_bias
    controller: dt
    max: 0.0
  - id: REQ-MISSION-017
    text: Over the hour's missions with the yaw-moment bias (held out), the DT's mean return is at least the baseline FCS's on the same cases.
    metric: return_mean
    scenario: mission_yaw_moment_bias
    controller: dt
    min_of: fcs
  - id: REQ-MISSION-018
    text: Over the hour's missions with the yaw-moment bias (held out), from 60 s on, the DT's RMS heading error is at most 1.5x the baseline FCS's.
    metric: rms_psi_deg
    scenario: mission_yaw_moment_bias
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-019
    text: Over the hour's missions with the yaw-moment bias (held out), from 60 s on, the DT's RMS altitude error is at most 1.5x the baseline FCS's.
    metric: rms_h_ft
    scenario: mission_yaw_moment_bias
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
  - id: REQ-MISSION-020
    text: Over the hour's missions with the yaw-moment bias (held out), from 60 s on, the DT's RMS airspeed error is at most 1.5x the baseline FCS's.
    metric: rms_vt_fps
    scenario: mission_yaw_moment_bias
    controller: dt
    max_of: fcs
    factor: 1.5
    window: {event: start, start_s: 60.0}
