# Held-out sensor and actuator faults: ten faults no training flight or gate flies. Six are new to
# every campaign: biased or mis-scaled sensors the controllers read (the aircraft, the reward and the
# metrics keep the true state), an aileron runaway, a stuck elevator, a weak engine with a slow
# aileron servo (the thrust at 70 % alone lies at the edge of the engine-fault family that DAgger
# rounds 12-20 fly, thrust scale 0-0.7; with the slow servo it is no training case); four are the built-in actuator faults that the ablation campaigns fly
# (aux_ablation.yaml): a slow elevator servo, a sluggish aileron servo, a floating rudder and a rudder
# runaway. Defined before any of them was flown with the shipped DT (2026-12-24) and not tuned since;
# two faults flown with them that day (an icing-like lift and drag change, a steady roll moment) are
# left out because they lie inside the paper's randomization table, which the training draws from.
# Same test-case protocol as fault_matrix.yaml (trimmed start, fault at 10 s, set-point change at
# 20 s, gusts and sensor noise), on seeds 2000..2009, apart from every other campaign's. The anchored
# teacher is not flown: it reads the true state, so a sensor fault does not reach it.
# Requirements: the DT keeps control after every fault that leaves the aircraft controllable with its
# remaining surfaces and true sensors (the sensor faults, the degraded servos, the floating rudder).
# The two hardovers and the stuck elevator are reported without one: the baseline FCS loses control
# there too (aileron runaway 10 of 10, rudder runaway 3, stuck elevator 4, on these seeds, 2026-12-24).
workflow: sensor_actuator_faults
description: >-
  Ten held-out sensor and actuator faults (sensor biases and scale, aileron and rudder runaways, a
  stuck elevator, degraded servos, a floating rudder), flown by the DT student and the baseline FCS
  from the same seeded test cases.
episodes: 10
seed: 2000
steps: 1000
fault_time_s: 10.0
setpoint_time_s: 20.0
faults:
  aileron_runaway:
    title: Aileron runs away to 30 % of its travel
    parameters: {aileron.runaway: 1, aileron.runaway_norm: 0.3}
  elevator_jam:
    title: Elevator stuck near trim (-5 % of its travel)
    parameters: {elevator.jam: 1, elevator.jam_norm: -0.05}
  bank_sensor_bias:
    title: Bank angle reads 3 deg high
    sensors: [{signal: phi_rad, kind: bias, value: 0.052}]
  sideslip_sensor_bias:
    title: Sideslip reads 2 deg high
    sensors: [{signal: beta_rad, kind: bias, value: 0.035}]
  airspeed_scale:
    title: Airspeed reads 5 % low
    sensors: [{signal: vt_fps, kind: scale, value: 0.95}]
  weak_engine_slow_aileron:
    title: 70 % thrust and the aileron servo at a fifth of its rate
    parameters: {engine.thrust_scale: 0.7, aileron.rate_scale: 0.2}
scenarios: [aileron_runaway, elevator_jam, bank_sensor_bias, sideslip_sensor_bias, airspeed_scale,
            weak_engine_slow_aileron, slow_elevator, sluggish_aileron, floating_rudder, rudder_runaway]
controllers:
  - id: dt
    kind: fmu
    path: artifacts/dt_controller.fmu
  - id: fcs
    kind: fcs
requirements:
  - id: REQ-SA-001
    text: The Decision Transformer keeps control when the bank angle reads 3 deg high, in every test case.
    metric: crash_rate
    scenario: bank_sensor_bias
    controller: dt
    max: 0.0
  - id: REQ-SA-002
    text: The Decision Transformer keeps control when the sideslip reads 2 deg high, in every test case.
    metric: crash_rate
    scenario: sideslip_sensor_bias
    controller: dt
    max: 0.0
  - id: REQ-SA-003
    text: The Decision Transformer keeps control when the airspeed reads 5 % low, in every test case.
    metric: crash_rate
    scenario: airspeed_scale
    controller: dt
    max: 0.0
  - id: REQ-SA-004
    text: The Decision Transformer keeps control with 70 % thrust and a slow aileron servo, in every test case.
    metric: crash_rate
    scenario: weak_engine_slow_aileron
    controller: dt
    max: 0.0
  - id: REQ-SA-005
    text: The Decision Transformer keeps control with the elevator servo at 10 % of its rate, in every test case.
    metric: crash_rate
    scenario: slow_elevator
    controller: dt
    max: 0.0
  - id: REQ-SA-006
    text: The Decision Transformer keeps control with a sluggish aileron servo, in every test case.
    metric: crash_rate
    scenario: sluggish_aileron
    controller: dt
    max: 0.0
  - id: REQ-SA-007
    text: The Decision Transformer keeps control with a floating rudder, in every test case.
    metric: crash_rate
    scenario: floating_rudder
    controller: dt
    max: 0.0
