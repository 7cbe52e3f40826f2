# The engine-fault arm: train_dt_margin.yaml (its expert data, first training and ten DAgger rounds
# under the command margin, the same folders, so a run of either resumes the other's) plus three
# rounds (11-13) whose randomized flights lose engine thrust: in 60 % of the flights without a jam
# the thrust scale falls at a random time (5-60 s) to a random value in [0, 0.7] (0: the engine
# out) for the rest of the flight; 20 % jam the rudder, as in the expert data. Only rounds 11-13 may ship
# (dagger key validation_from_round), validated on the matrix's 80 cases (no 800-case stage: on this
# machine each 800-case validation takes about 15 min); exports under runs/engine/.
# Why: the margin_ablation campaign found that both DTs lose control in 6 of 10 engine-out glides
# (seeds 0-9), stalling at |alpha| = 30 deg while they hold altitude with the elevator, where the FCS
# and the anchored teacher lose none: no training flight had an engine fault, so the student never
# saw a throttle that does nothing and never learned to trade height for airspeed. With this arm the
# engine faults thrust_loss and engine_out are training faults, no longer held out; the other four
# engine and actuator faults and the six of unseen_faults.yaml stay unseen.
# About 35 min after train_dt_margin.yaml on the 2-core machine (about 10 min a round, whose
# collection re-trims the teacher after each thrust change; 1.5 min per student in the first
# validation stage). docs/training_history.md gives what it measured.
workflow: train_dt_engine
kind: pipeline
description: The engine-fault arm (not shipped). The command-margin arm's data, first training and ten DAgger rounds, then three rounds whose randomized flights lose engine thrust (60 % of those without a jam; 20 % jam the rudder), validation of those three on 80 cases, ONNX step model, FMU for linux64 and win64 (exports under runs/engine/).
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
  out: runs/train/dt_margin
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
  out: runs/data/dagger_margin
  rounds: 13
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  airframe_jam_to_round: 10
  airframe_engine: 0.6
  airframe_engine_from_round: 11
  validation_episodes: 10
  validation_from_round: 11
  command_margin: 0.1
export:
  controller_id: dt
  onnx: runs/engine/dt_controller.onnx
  fmu: runs/engine/dt_controller.fmu
  lyapunov_onnx: runs/engine/lyapunov.onnx
  attention_onnx: runs/engine/dt_attention.onnx
  platforms: [linux64, win64]
manifest: runs/engine/MANIFEST.json
