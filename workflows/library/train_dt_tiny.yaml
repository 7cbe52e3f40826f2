# The whole training pipeline at toy size (CI, smoke tests): minutes, not hours. Writes under runs/.
workflow: train_dt_tiny
kind: pipeline
description: Tiny end-to-end pipeline; the artifacts it makes are not meant to fly.
manifest: runs/tiny/MANIFEST.json
dataset:
  out: runs/tiny/data
  episodes: 2
  steps: 40
  episodes_per_shard: 2
  seed: 3
  teacher: anchored
  airframe_design: 0.3
  airframe_sparse: 0.5
  airframe_sparse_rows: 2
  airframe_jam: 0.5
train:
  out: runs/tiny/train
  steps: 4
  batch_size: 4
  lyapunov_steps: 5
  context_steps: 5
  d_model: 32
  n_layer: 2
  n_head: 2
  action_tokens: true
dagger:
  out: runs/tiny/dagger
  rounds: 1
  episodes: 2
  steps: 2
  validation_episodes: 1
  validation_final_episodes: 2
  validation_final_top: 2
  validation_steps: 20
  command_margin: 0.1
  command_margin_from_round: 1
export:
  controller_id: dt_tiny
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, bank_max_deg: 45.0, bank_gain: 4.0, roll_rate_gain: 0.5, speed_min_fps: 200.0, speed_gain: 0.01}
  onnx: runs/tiny/dt_tiny.onnx
  fmu: runs/tiny/dt_tiny.fmu
  lyapunov_onnx: runs/tiny/lyapunov_tiny.onnx
  attention_onnx: runs/tiny/dt_attention_tiny.onnx
