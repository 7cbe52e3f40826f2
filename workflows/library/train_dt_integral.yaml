# The integral-action arm of train_dt.yaml: its rounds 1-15 (the same folders, so it resumes them), then
# two more rounds like its last that fly with the integral action (training/integral.py; dagger.
# integral_action from round 16): the step model keeps leaky integrals of the altitude, heading and
# airspeed errors and of the sideslip (60 s leak; each integrates only while below 50 ft, 2.9 deg,
# 5 ft/s, 2.9 deg) and adds them to the network's command through half the anchored teacher's own
# integral gains on the design airframe. Round 16 flies round 15's student with it. Only rounds 13-17 may
# ship: closed-loop validation on 80 cases, the best on 800. Exports under runs/integral/ (its own
# manifest there), not artifacts/: it does not ship (below).
# Why: the anchored label carries the trim of the true airframe, which the student infers from its
# history; where it infers it wrong it holds a standing offset (train_dt.yaml's round 14, the shipped DT,
# held 2 deg of bank and 1.2 deg of sideslip after semi-wing damage, its aileron 0.18 from the label).
# Measured (2026-12-17; rounds 16-17, their validation and the 800 cases took 84 min beside two RL
# trainings on the 2 cores):
# - round 14 with the integrators added and no retraining (half gains) validated at -143.0 on the 80
#   cases against -151.8 without (semi-wing damage -147.2 vs -165.9, jammed rudder -193.2 vs -238.2); at
#   the teacher's full gains -155.6, with one jammed-rudder loss;
# - the rounds validate at: round 15 -161.6 (-145.2 as round 16 flew it, with the action), round 16
#   -139.7, round 17 -142.0 (0 % crashes); on the 800 cases round 16 scores -147.3 against round 14's -150.9 and is
#   better in seven scenarios (semi-wing damage -135.8 vs -155.3, landing gear -167.9 vs -181.4,
#   nominal -117.3 vs -121.1), but it loses 13 of the 100 jammed-rudder cases (round 14: 1), -274.1 vs
#   -251.2. On the matrix (fault_matrix.yaml --episodes 10) it loses 1 of the 10 jammed-rudder cases,
#   seed 2, the case where the anchored teacher with a 5 s lead pulled -3 g. There the integral term,
#   recomputed from the flight's inputs, stays below 0.07 on every command (the sideslip, 15-22 deg, is
#   past its limit and does not integrate), yet it decides the case: flown in-process, round 16 keeps
#   control without the term (-214.8) and loses it with it, banking to 84 deg after the jam; round 14
#   keeps control with it (-196.8) and without (-251.8). A marginal recovery that a small push on the
#   elevator and throttle tips. Until the gate sees such a regression (its 800-case stage flew only
#   the best of the 80) and the cause is understood, train_dt.yaml keeps round 14.
workflow: train_dt_integral
kind: pipeline
manifest: runs/integral/MANIFEST.json
description: The arm of train_dt.yaml with two more DAgger rounds (16-17) that fly with the integral action (leaky integrals of the tracking errors and the sideslip added to the command through half the teacher's integral gains), validation of rounds 13-17 on 80 cases and of the best on 800; exports under runs/integral/, not artifacts/.
dataset:
  out: runs/data/expert_jam
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
  airframe_design: 0.15
  airframe_sparse: 0.65
  airframe_sparse_rows: 3
  airframe_jam: 0.2
  airframe_jam_max_norm: 0.7
train:
  out: runs/train/dt_fe
  steps: 500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.1
  lyapunov_steps: 1000
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
  action_tokens: true
  start_windows: long
dagger:
  out: runs/data/dagger_fe
  rounds: 17
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  airframe_engine: 0.3
  airframe_engine_from_round: 12
  jammed_label: center
  jammed_label_from_round: 11
  validation_episodes: 10
  validation_from_round: 13
  validation_final_episodes: 100
  validation_final_top: 1
  command_margin: 0.1
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3}
  integral_action_from_round: 16
export:
  controller_id: dt
  onnx: runs/integral/dt_controller.onnx
  fmu: runs/integral/dt_controller.fmu
  lyapunov_onnx: runs/integral/lyapunov.onnx
  attention_onnx: runs/integral/dt_attention.onnx
  platforms: [linux64, win64]
