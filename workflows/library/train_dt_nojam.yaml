# The recipe of the DT shipped until 2026-12-16 (train_dt_fe.yaml now adds rudder jams and three more
# DAgger rounds), kept as the ablation's no-jam arm (the baselines learned from its data until
# 2026-12-16). It made, on the 2-core CPU machine: 600 episodes of the anchored teacher (582k steps, not the paper's 2M) on a mixture of
# airframes within the paper's randomization ranges (15 % the design airframe, 65 % sparse draws of
# 1-3 rows of the paper's table, 20 % the paper's all-rows draws; redrawn every 20 s; the same mix in
# every DAgger round), the paper-size Decision Transformer whose a-tokens carry the flown command,
# with the neural Lyapunov loss (500 steps), seven DAgger rounds (the student flies, the anchored
# teacher labels; 100 flights and 300 fine-tuning steps each), closed-loop validation of the first
# training and every round on 80 cases (10 per scenario) that ships the best (fewest crashes, then
# the best return), ONNX step-model export and the native FMU. Run from scratch on the 2-core
# machine: 58 min in all (collection 5 min, 47 teacher crashes; first training 6.5 min at 0.7-0.8 s
# a step; 5-6 min a DAgger round; 5 min of validation). Each stage resumes after an interruption.
# train_dt_paper_airframes.yaml is the recipe shipped before (the paper's all-rows draws, a-tokens
# without command); train_dt_allrows40.yaml and train_dt_no_command_tokens.yaml are the ablation's
# arms; the baselines train_{lstm,tcn,mlp}.yaml share this file's expert dataset and DAgger folders.
# Deviations from the paper: batch 16 at lr 3e-4 for 500 steps instead of 256 at 1e-4. Each window
# is 239 steps (179 burn-in + 60 scored, so training is exactly the FMU's step model); batch 256
# would take about 15 s per step on this CPU. On a GPU raise batch_size and steps (device: auto).
# The airframe mixture and the DAgger rounds are ours: the paper draws every row at once and
# distils teacher data only; its all-rows draws almost never come near the design airframe.
workflow: train_dt_nojam
kind: pipeline
description: Teacher dataset on a mixture of design, sparse and all-rows airframes, DT student with command tokens and the Lyapunov loss, seven DAgger rounds, validation on 80 cases, ONNX step model, FMU (the DT shipped until 2026-12-16; exports under runs/nojam/).
dataset:
  out: runs/data/expert_mix
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
  airframe_design: 0.15
  airframe_sparse: 0.65
  airframe_sparse_rows: 3
train:
  out: runs/train/dt_mix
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
  out: runs/data/dagger_mix
  rounds: 7
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  validation_episodes: 10
export:
  controller_id: dt
  onnx: runs/nojam/dt_controller.onnx
  fmu: runs/nojam/dt_controller.fmu
  lyapunov_onnx: runs/nojam/lyapunov.onnx
  attention_onnx: runs/nojam/dt_attention.onnx
manifest: runs/nojam/MANIFEST.json
