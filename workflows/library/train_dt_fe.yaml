# The recipe of the DT shipped in artifacts/ until 2026-12-24 (its round 15; train_dt.yaml now adds
# the auxiliary head, five more rounds and a weight average); it exports under runs/fe/ with its own
# manifest, for the ablations that fly it (integral_ablation.yaml, fine_errors_ablation.yaml).
# The expert data: 600 episodes of the anchored teacher (571k steps, not the paper's 2M) on a mixture
# of airframes within the paper's randomization ranges (15 % the design airframe, 65 % sparse
# draws of 1-3 rows of the paper's table, 20 % the paper's all-rows draws; redrawn every 20 s) in
# which a fifth of the randomized flights jam the rudder (0.1-0.7 of its travel, either sign, from a
# random time 5-60 s on, for the rest of the flight). The student: the paper-size
# Decision Transformer whose a-tokens carry the flown command, with the neural Lyapunov loss (500
# steps). Then 15 DAgger rounds (the student flies, the anchored teacher labels; 100 flights and 300
# fine-tuning steps each): rounds 1-10 are train_dt_margin.yaml's (the command margin: the output
# tanh stretched to 1.1 times each command's half range; rounds 8-15 jam the rudder in half of
# their randomized flights); rounds 11-15 train a jammed surface's own label to its centre
# (jammed_label: center, on every part of the data); rounds 12-15 lose engine thrust in 30 % of the
# randomized flights without a jam (thrust scale to a random value in [0, 0.7] from a random
# time); rounds 13-15 add the fine error features (fine_errors: the s-token also embeds tanh(e / c)
# of the altitude, heading and airspeed errors, c = 20 ft, 0.035 rad = 2 deg, 4 ft/s; round 13
# widens round 12's embedding by zero columns, so it starts from the DT shipped before); round 15
# flies with the integral action (training/integral.py): the step model keeps leaky integrals of the
# altitude, heading and airspeed errors and of the sideslip (60 s leak; all four integrate only while
# every error is below its limit, 50 ft, 2.9 deg, 5 ft/s, 2.9 deg, and bleed off with 5 s while one is
# outside: a stuck rudder's sideslip switches the term off) and adds them to the
# network's command through half the anchored teacher's own integral gains on the design airframe.
# Round 15 flies round 14's student with it, so round 14 is two candidates: its own export and its
# network with the integral action (no retraining). Only rounds 13-15 may ship: closed-loop
# validation on 80 cases (10 per scenario, seeds from 100,000), then the best of them and both
# round-14 candidates (the one shipped before the integral action) on 800 (100 per scenario, the
# paper's scale, recorded in the manifest); fewest crashes, then the best mean return. Then the ONNX
# step model, with envelope protection (export.envelope, training/envelope.py): an angle-of-attack
# limiter (nose-down elevator, 3 per rad above 12 deg, 4 deg below the plant's stall break at 16 deg)
# and low-speed protection (nose-down elevator, 0.01 per ft/s below 200 ft/s, 60 ft/s below the
# envelope's slowest airspeed and 80 above the speed floor that ends a flight); the validation
# candidates fly without them; along the DT's flights of 17 of the 20 scenarios of
# integral_ablation.yaml they do nothing (training.envelope_trial, seeds 0-4), and the native FMU,
# for linux64 and win64 (export.platforms). Each stage resumes after an interruption.
# Rounds 1-12 are train_dt_jamlabel.yaml's (which shipped its round 12 before; its folders, copied
# into these), and round 13's data is train_dt_rounds.yaml's (flown by the same round-12 student).
# From scratch about 180 min on the 2-core machine (at the 3 h budget), the sum of its stages' times as measured here
# (collection 12 min, first training 10 min, about 9-11 min a DAgger round, 1.5 min per student in
# the first validation stage, about 15 min for the 800 cases). docs/training_history.md gives what it measured.
# Why the fine error features: the features are normalized by the spread of the whole training set
# (altitude error 304 ft, heading error 32 deg), so a standing error of a few feet or a degree is a
# few hundredths of a unit; the DT shipped before held the heading about 0.9 deg off its set-point
# with the aileron near 0 where the teacher's label was +0.06 (most of its aileron label gap).
# Why the centred label: under a jam the anchored teacher designs without the jammed surface, so its
# label for it is the jam's position. The margin arm's round 10, trained on half-jammed rounds, lost
# every yaw-moment-bias flight (unseen_faults.yaml): it read the bias as a rudder stuck where the
# moment points and commanded the rudder there; the rudder works, so the moment grew and the loop
# ran away (26 deg of sideslip). Centred, a jam read where there is none centres the surface.
# Why the engine rounds: no earlier training flight had an engine fault, and the DTs stalled in 6-7
# of 10 engine-out glides where the FCS lost none (train_dt_engine.yaml, at twice this share, kept
# every glide but flew the matrix worse). With them thrust_loss and engine_out are training faults.
# Arms: train_dt_plain.yaml (the plain tanh and ten rounds), train_dt_margin.yaml (its ten rounds
# under the margin), train_dt_engine.yaml, train_dt_jamlabel.yaml (rounds 1-13 without the fine
# features; its round 12 shipped before) and train_dt_rounds.yaml (the same recipe to round 15
# without them); the baselines trained until 2026-12-24 learnt from this recipe's expert data and
# rounds (train_{lstm,tcn,mlp}.yaml now learn from train_dt.yaml's).
# Deviations from the paper: batch 16 at lr 3e-4 for 500 steps instead of 256 at 1e-4. Each window
# is 239 steps (179 burn-in + 60 scored, so training is exactly the FMU's step model); batch 256
# would take about 15 s per step on this CPU. On a GPU raise batch_size and steps (device: auto).
# The airframe mixture, the jams, the engine faults, the command margin, the centred jam label, the
# fine error features and the DAgger rounds are ours: the paper draws every row at once and distils
# teacher data only.
workflow: train_dt_fe
kind: pipeline
description: Teacher dataset on a mixture of design, sparse and all-rows airframes with rudder jams in a fifth of the randomized flights, DT student with command tokens and the Lyapunov loss, 15 DAgger rounds under the command margin (rounds 8-15 jam the rudder in half of their randomized flights, rounds 11-15 train a jammed surface's label to its centre, rounds 12-15 add engine-thrust faults, rounds 13-15 add the fine error features, round 15 flies with the integral action), validation of rounds 13-15 on 80 cases and of the best and round 14 on 800, ONNX step model, FMU for linux64 and win64 under runs/fe/ (the DT shipped until 2026-12-24).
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
  rounds: 15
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
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 15
  validation_final_rounds: [14]
export:
  controller_id: dt
  onnx: runs/fe/dt_controller.onnx
  fmu: runs/fe/dt_controller.fmu
  lyapunov_onnx: runs/fe/lyapunov.onnx
  attention_onnx: runs/fe/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/fe/MANIFEST.json
