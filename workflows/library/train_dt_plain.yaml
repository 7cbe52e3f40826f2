# The plain-tanh recipe, shipped in artifacts/ until train_dt_fe.yaml replaced it (its DT flies as
# dt_plain in the ablation campaigns; it writes under runs/plain/): 600 episodes of the anchored
# teacher (571k steps, not the paper's 2M) on a mixture of airframes within the paper's
# randomization ranges (15 % the design airframe, 65 % sparse draws of 1-3 rows of the paper's table, 20 % the paper's all-rows draws; redrawn every 20 s) in which a
# fifth of the randomized flights jam the rudder (0.1-0.7 of its travel, either sign, from a random
# time 5-60 s on, for the rest of the flight), the paper-size Decision Transformer whose a-tokens
# carry the flown command, with the neural Lyapunov loss (500 steps), ten DAgger rounds (the student
# flies, the anchored teacher labels; 100 flights and 300 fine-tuning steps each; rounds 8-10 jam
# the rudder in half of their randomized flights), closed-loop validation of the first training and
# every round on 80 cases (10 per scenario, seeds from 100,000), then the best three again on 800
# cases (100 per scenario, the paper's scale), which ships the best there (fewest crashes, then the
# best return): round 8, no crash, -173.6; round 10, the best of the first stage (-158.1), loses
# control in 5 of the 800 (0.6 %, -166.7); round 6, 4 of 800 lost (0.5 %), -248.4. Then the ONNX step model
# and the native FMU, for linux64 and win64 (export.platforms).
# Why 100 cases a scenario: round 10 departs in 5 of 100 semi-wing-damage cases (6 of 100 on the
# matrix's seeds 0-99), none among the first 40, so a second stage of 40 a scenario shipped it.
# Rounds 1-7 are train_dt_jam.yaml's (the same folders: a run of either resumes the other's), and a
# run from scratch takes about 125 min on the 2-core machine (collection 5 min; first training
# 6.5 min at 0.7-0.8 s a step; 5-8 min a DAgger round; about 1 min per student in the first
# validation stage, 7 min in the second, 21 min for its three). Each
# stage resumes after an interruption.
# Why the jams: the DT of train_dt_nojam.yaml (the recipe shipped before, same mixture without
# jams) never saw a jammed surface and lost its heading on the matrix's jammed rudder (heading RMS
# 96.7 deg, the FCS 44.3). Along its own flights the anchored teacher's aileron label differed from
# its command by 0.59 there, and a DT trained with jams in 20 % of the flights still by 0.32 on its
# own training round; three rounds that fly half of the flights jammed bring it to 0.17.
# train_dt_jam_windows.yaml (three more rounds that also draw a quarter of the windows among the
# jammed ones) validated worse (-200 to -220) and is kept as an arm; train_dt_nojam.yaml,
# train_dt_jam.yaml and train_dt_paper_airframes.yaml are the ablation's other arms
# (training_ablation.yaml). train_dt_margin.yaml is this recipe under the command margin, and
# train_dt_fe.yaml continues that one.
# Deviations from the paper: batch 16 at lr 3e-4 for 500 steps instead of 256 at 1e-4. Each window
# is 239 steps (179 burn-in + 60 scored, so training is exactly the FMU's step model); batch 256
# would take about 15 s per step on this CPU. On a GPU raise batch_size and steps (device: auto).
# The airframe mixture, the jams and the DAgger rounds are ours: the paper draws every row at once
# and distils teacher data only.
workflow: train_dt_plain
kind: pipeline
description: Teacher dataset on a mixture of design, sparse and all-rows airframes with rudder jams in a fifth of the randomized flights, DT student with command tokens and the Lyapunov loss, ten DAgger rounds (the last three jam the rudder in half of their randomized flights), validation on 80 cases and of the best three on 800, ONNX step model, FMU for linux64 and win64 (the DT shipped until train_dt_fe.yaml's centred-jam-label recipe; exports under runs/plain/).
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
  out: runs/train/dt_jam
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
  out: runs/data/dagger_jam
  rounds: 10
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  validation_episodes: 10
  validation_final_episodes: 100
  validation_final_top: 3
export:
  controller_id: dt
  onnx: runs/plain/dt_controller.onnx
  fmu: runs/plain/dt_controller.fmu
  lyapunov_onnx: runs/plain/lyapunov.onnx
  attention_onnx: runs/plain/dt_attention.onnx
  platforms: [linux64, win64]
manifest: runs/plain/MANIFEST.json
