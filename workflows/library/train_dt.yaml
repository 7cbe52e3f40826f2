# The default training pipeline to the DT artifact, sized for 3 hours on the 2-core CPU machine:
# expert dataset with the privileged teacher under domain randomization (the paper's 2 million
# steps, about 30 min), the paper-size Decision Transformer with the neural Lyapunov loss (2,500
# steps, about 70 min), four DAgger rounds (the student flies, the teacher labels, 400 fine-tuning
# steps each: about 1 h), ONNX step-model export and the native FMU.
# Deviations from the paper: batch 16 at lr 3e-4 instead of 256 at 1e-4. Each window is 239 steps
# (179 burn-in + 60 scored, so training is exactly the FMU's step model) and costs ~1.7 s per 16 on
# this CPU; batch 256 would take ~27 s per step. On a GPU raise batch_size (device: auto). The
# a-tokens carry no command (action_tokens: false): with them the student copied its own last
# command and drifted in closed loop. DAgger rounds are ours: the paper distils teacher data only.
workflow: train_dt
kind: pipeline
description: Teacher dataset, DT student with Lyapunov loss, ONNX step model, FMU.
dataset:
  out: runs/data/expert
  episodes: 2000
  steps: 1000
  seed: 0
train:
  out: runs/train/dt
  steps: 2500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.1
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
  action_tokens: false
dagger:
  out: runs/data/dagger
  rounds: 4
  episodes: 200
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 400
  nominal_fraction: 0.5
  burn_in_weight: 1.0
  validation_episodes: 2
export:
  controller_id: dt
  onnx: artifacts/dt_controller.onnx
  fmu: artifacts/dt_controller.fmu
  lyapunov_onnx: artifacts/lyapunov.onnx
  attention_onnx: artifacts/dt_attention.onnx
