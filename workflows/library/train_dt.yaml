# The default training pipeline to the DT artifact, sized for 3 hours on the 2-core CPU machine from
# the stage times measured with train_dt_cpu1h.yaml (its recipe, longer): 1,000 episodes of the
# anchored teacher under domain randomization (about 50 min; 1 M steps, half the paper's 2 M: the
# anchored teacher re-trims more often than the ramp teacher and collects at about 300 steps/s),
# the paper-size Decision Transformer with the neural Lyapunov loss (1,500 steps, about 45 min),
# four DAgger rounds (the student flies, the anchored teacher labels; 100 flights and 300
# fine-tuning steps each, about 16 min a round), closed-loop validation of every candidate, ONNX
# step-model export and the native FMU. This full budget has not been run end to end yet.
# Deviations from the paper: batch 16 at lr 3e-4 instead of 256 at 1e-4. Each window is 239 steps
# (179 burn-in + 60 scored, so training is exactly the FMU's step model) and costs ~1.7 s per 16 on
# this CPU; batch 256 would take ~27 s per step. On a GPU raise batch_size (device: auto). The
# a-tokens carry no command (action_tokens: false): with them the student copied its own last
# command and drifted in closed loop. DAgger rounds are ours: the paper distils teacher data only.
workflow: train_dt
kind: pipeline
description: Teacher dataset, DT student with Lyapunov loss, ONNX step model, FMU.
dataset:
  out: runs/data/expert_anchored
  episodes: 1000
  steps: 1000
  seed: 0
  teacher: anchored
train:
  out: runs/train/dt
  steps: 1500
  batch_size: 16
  lr: 0.0003
  lyapunov_gamma: 0.1
  context_steps: 60
  d_model: 128
  n_layer: 3
  n_head: 4
  action_tokens: false
dagger:
  out: runs/data/dagger_anchored
  rounds: 4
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
