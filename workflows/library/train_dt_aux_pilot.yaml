# The auxiliary-head arm of the pilot pair (train_dt_pilot.yaml, its reference): one change, the
# DT's auxiliary head (training.configs.TrainDTConfig.aux_weight). Beside the command loss the DT
# predicts, from the same s-tokens, every privileged parameter of the airframe it flies (the
# dataset's priv.<parameter> columns, standardized by the expert data), with weight 0.1 on that
# mean squared error. The anchored teacher's label depends on the airframe, which the student must
# identify from its history; the head asks the representation to carry the identification. The
# step model and the FMU leave the head out (the same state, the same contract). Same expert data
# folder, seeds and validation cases as the reference arm, so the two compare case by case.
workflow: train_dt_aux_pilot
kind: pipeline
description: "train_dt_pilot.yaml with the auxiliary head: the DT also predicts the airframe's parameter vector from the history (train.aux_weight 0.1), in its first training and all four DAgger rounds; the same expert data and validation cases (exports under runs/pilot_aux/; not shipped)."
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
  out: runs/train/pilot_aux
  aux_weight: 0.1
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
  out: runs/data/pilot_aux_dagger
  rounds: 4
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
  validation_from_round: 0
  validation_final_episodes: 30
  validation_final_top: 1
  command_margin: 0.1
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 15
  validation_final_rounds: [4]
export:
  controller_id: dt_aux_pilot
  onnx: runs/pilot_aux/dt_aux_pilot.onnx
  fmu: runs/pilot_aux/dt_aux_pilot.fmu
  platforms: [linux64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/pilot_aux/MANIFEST.json
