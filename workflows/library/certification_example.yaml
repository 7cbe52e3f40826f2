# A certification-style campaign of explicit test cases (issue 13): each case states its initial
# condition, its set-point schedule and its fault schedule; two sweeps expand grids into cases (the
# flight envelope, and the severity of a rudder runaway); requirements bound windows of the flights
# and their envelope, per case or per sweep. `workflows run certification_example.yaml` exits 3 when a
# requirement fails (after writing the report and evidence), 2 on bad input, 0 otherwise.
# Controllers: the shipped DT FMU, the baseline FCS and the anchored privileged teacher.
workflow: certification_example
description: >-
  Explicit test cases with engine, actuator and sensor faults (onsets, clears, a severity ramp, an
  intermittent fault), an envelope sweep and a runaway-severity sweep, flown by the DT student, the
  baseline FCS and the anchored teacher; windowed and envelope requirements per case and per sweep.
steps: 1000
scenarios: []
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: fcs
    kind: fcs
  - id: teacher_anchored
    kind: teacher_anchored
faults:
  aileron_servo_wear:
    title: Worn aileron servo
    description: Aileron servo at a fifth of its rate (12 deg/s) and a third of its bandwidth (tau 0.15 s).
    parameters: {aileron.rate_scale: 0.2, aileron.lag_scale: 0.33}
  heading_drift:
    title: Heading reference drifting
    description: The measured heading drifts by 0.2 deg/s (a failing gyro compass); the aircraft does not.
    sensors: [{signal: psi_rad, kind: drift, value: 0.00349}]
cases:
  - id: climb_turn_thrust_loss
    description: A climb and a turn while the engine loses 60 % of its thrust over 10 s.
    initial: {h_ft: 12000, vt_fps: 300, psi_deg: 0}
    setpoints:
      - {time_s: 15, h_ft: 800, relative: true}
      - {time_s: 30, psi_deg: 60, relative: true}
    faults:
      - {fault: thrust_loss, onset_s: 5, ramp_s: 10, severity: 1.0}
    seed: 11
  - id: rudder_runaway_recovers
    description: The rudder runs away to 40 % of its travel at 10 s; the servo recovers at 35 s.
    initial: {h_ft: 9000, vt_fps: 320, psi_deg: 90}
    setpoints:
      - {time_s: 40, psi_deg: 45, relative: true}
    faults:
      - {fault: rudder_runaway, onset_s: 10, clear_s: 35, severity: 0.4}
    seed: 12
  - id: intermittent_floating_rudder
    description: The rudder linkage comes loose for 2 s in every 6 s between 10 s and 46 s, then holds.
    initial: {h_ft: 16000, vt_fps: 290, psi_deg: -45}
    setpoints:
      - {time_s: 20, psi_deg: 30}
    faults:
      - {fault: floating_rudder, onset_s: 10, clear_s: 46, intermittent: {period_s: 6, on_s: 2}}
    seed: 13
  - id: worn_aileron_servo_turns
    description: Two turns on a worn aileron servo, calm air and clean sensors.
    initial: {h_ft: 14000, vt_fps: 310, psi_deg: 0}
    setpoints:
      - {time_s: 10, psi_deg: 90}
      - {time_s: 35, psi_deg: 0}
    faults:
      - {fault: aileron_servo_wear, onset_s: 5}
    gusts: false
    sensor_noise: false
    seed: 14
  - id: heading_drift_then_clear
    description: The heading sensor drifts for 30 s, then is repaired.
    initial: {h_ft: 10000, vt_fps: 300, psi_deg: 180}
    setpoints:
      - {time_s: 5, vt_fps: -15, relative: true}
    faults:
      - {fault: heading_drift, onset_s: 10, clear_s: 40}
    seed: 15
sweep:
  - id: envelope_slow_elevator
    h_ft: [6000, 14000, 22000]
    vt_fps: [275, 345]
    case:
      initial: {psi_deg: 30}
      setpoints:
        - {time_s: 20, h_ft: 500, relative: true}
      faults:
        - {fault: slow_elevator, onset_s: 10}
      seed: 21
  - id: runaway_severity
    severity: [0.2, 0.5, 0.8]
    case:
      initial: {h_ft: 14000, vt_fps: 310, psi_deg: 0}
      faults:
        - {fault: rudder_runaway, onset_s: 10}
      seed: 22
  - id: half_thrust_start
    h_ft: [8000, 20000]
    vt_fps: [290, 350]
    case:
      description: Trimmed with the engine already at half thrust (a point where that has no trim is reported).
      initial: {psi_deg: 0}
      faults:
        - {fault: thrust_loss, onset_s: 0}
      seed: 23
requirements:
  - id: REQ-CERT-001
    text: The DT keeps control at every point of the envelope sweep with a slow elevator servo.
    metric: crash_rate
    scenario: envelope_slow_elevator
    controller: dt
    max: 0.0
  - id: REQ-CERT-002
    text: After the thrust loss, the DT holds altitude within 300 ft RMS from 30 s after its onset to the end.
    metric: rms_h_ft
    scenario: climb_turn_thrust_loss
    controller: dt
    max: 300.0
    window: {event: fault, start_s: 30.0}
  - id: REQ-CERT-003
    text: While the rudder runs away, the DT banks at most 45 deg (from the runaway to the servo's recovery).
    metric: max_bank_deg
    scenario: rudder_runaway_recovers
    controller: dt
    max: 45.0
    window: {event: fault, start_s: 0.0, end_s: 25.0}
  - id: REQ-CERT-004
    text: With the rudder floating on and off, the DT's RMS heading error from 20 s after the heading change is at most the FCS's.
    metric: rms_psi_deg
    scenario: intermittent_floating_rudder
    controller: dt
    max_of: fcs
    window: {event: setpoint, start_s: 20.0}
  - id: REQ-CERT-005
    text: On a worn aileron servo the DT's load factor stays within 0..2.5 g.
    metric: max_nz_g
    scenario: worn_aileron_servo_turns
    controller: dt
    max: 2.5
  - id: REQ-CERT-006
    text: On a worn aileron servo the DT's load factor stays within 0..2.5 g (lower bound).
    metric: min_nz_g
    scenario: worn_aileron_servo_turns
    controller: dt
    min: 0.0
  - id: REQ-CERT-007
    text: The DT keeps control at every severity of the rudder runaway.
    metric: crash_rate
    scenario: runaway_severity
    controller: dt
    max: 0.0
  - id: REQ-CERT-008
    text: The DT never descends below 5,000 ft over the envelope sweep.
    metric: min_h_ft
    scenario: envelope_slow_elevator
    controller: dt
    min: 5000.0
  - id: REQ-CERT-009
    text: The baseline FCS keeps control at every point of the half-thrust sweep that trims.
    metric: crash_rate
    scenario: half_thrust_start
    controller: fcs
    max: 0.0
  - id: REQ-CERT-010
    text: The DT banks at most 60 deg at every severity of the rudder runaway.
    metric: max_bank_deg
    scenario: runaway_severity
    controller: dt
    max: 60.0
  - id: REQ-CERT-011
    text: After the climb command, the DT's altitude settles within 50 ft of the set-point in at most 30 s, the engine losing thrust.
    metric: settling_time_h_s
    band: 50.0
    scenario: climb_turn_thrust_loss
    controller: dt
    max: 30.0
    window: {event: setpoint, start_s: 0.0}
  - id: REQ-CERT-012
    text: The DT's heading overshoots the 60 deg turn (15 s after the climb command) by at most 5 deg.
    metric: overshoot_psi_deg
    scenario: climb_turn_thrust_loss
    controller: dt
    max: 5.0
    window: {event: setpoint, start_s: 15.0}
  - id: REQ-CERT-013
    text: Once the rudder servo recovers (25 s after the runaway), the DT is back within 5 deg of its heading in at most 25 s.
    metric: settling_time_psi_s
    band: 5.0
    scenario: rudder_runaway_recovers
    controller: dt
    max: 25.0
    window: {event: fault, start_s: 25.0}
