# The default training pipeline, which made the shipped artifacts/dt_controller.fmu on the 2-core
# CPU machine: 600 episodes of the anchored teacher under domain randomization (557k steps, not the
# paper's 2M), the paper-size Decision Transformer with the neural Lyapunov loss (500 steps), seven
# DAgger rounds (the student flies, the anchored teacher labels; 100 flights and 300 fine-tuning
# steps each), closed-loop validation of the first training and every round (3 cases per scenario)
# that ships the best, ONNX step-model export and the native FMU. Stage times on the 2-core machine
# with the current code, measured from scratch (a copy of this file writing under runs/scratch/):
# collection 10 min (600 episodes, 557k steps, 104 teacher crashes: the same counts as the shipped
# dataset), first training 6 min (0.65 s per step), about 6.5 min a DAgger round (collection 2 min,
# fine-tuning 4.5 min), about 1 min a validation: about 1.2 h in all. The shipped run was made in
# resumed pieces with older, slower code for the first stages (collection 31 min, first training
# 16 min, rounds 1-3 16 min each). It shares its folders with train_dt_cpu1h.yaml (the same
# recipe with three rounds, the Lyapunov arm of the ablation): whichever runs second resumes the
# other's work.
# Deviations from the paper: batch 16 at lr 3e-4 for 500 steps instead of 256 at 1e-4. Each window
# is 239 steps (179 burn-in + 60 scored, so training is exactly the FMU's step model); batch 256
# would take about 15 s per step on this CPU. On a GPU raise batch_size and steps (device: auto).
# The a-tokens carry no command (action_tokens: false): with them the student copied its own last
# command and drifted in closed loop. DAgger rounds are ours: the paper distils teacher data only,
# and its student crashed here in every validation case without them.
workflow: train_dt
kind: pipeline
description: Teacher dataset, DT student with Lyapunov loss, seven DAgger rounds, ONNX step model, FMU (the shipped DT).
dataset:
  out: runs/data/expert_600_anchored
  episodes: 600
  steps: 1000
  seed: 0
  teacher: anchored
train:
  out: runs/train/dt_cpu1h_anchored
  steps: 500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.1
  lyapunov_steps: 1000
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
  action_tokens: false
  start_windows: long
dagger:
  out: runs/data/dagger_cpu1h_anchored
  rounds: 7
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.5
  burn_in_weight: 1.0
  validation_episodes: 3
export:
  controller_id: dt
  onnx: artifacts/dt_controller.onnx
  fmu: artifacts/dt_controller.fmu
  lyapunov_onnx: artifacts/lyapunov.onnx
  attention_onnx: artifacts/dt_attention.onnx
