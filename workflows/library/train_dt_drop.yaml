# An arm of train_dt.yaml (not shipped): the same rounds, gate and polishes, and one more
# polish of the gate's best that learns with past commands dropped from the context
# (dagger.polish[].history_dropout 0.2: each command token of a window, an a-token, is dropped with
# probability 0.2, its embedding then the a-token's type embedding alone; training.configs.
# TrainDTConfig.history_dropout). Why: the network leans on its last commands, so along its own
# flights its one-step error is carried on (workflows label-gap --label-history; README, "How much of
# the gap the DT's own command history carries"), and neither noise on the command history nor a
# history carrying its own errors closed that: a history that does not match the flight reads as a
# fault. A dropped token is no wrong command, only a missing one, and the step must then come from
# the states and the commands kept. The step model and the FMU see every command. The polish fits
# every command (the full polish's keys, 900 steps): the shipped polish keeps the aileron, rudder
# and throttle as the average commanded them, so their gap is the average's. It shares
# train_dt.yaml's folders (runs/train/dt_ail0, runs/data/dagger_ail0), so after that pipeline only
# the polish, its validation and the 550-case stage run; it exports under runs/drop/ with its own
# manifest. Run 2026-12-25 (19 min): -289.1 over the gate's 150 cases, 22 of 50 semi-wing lost (the
# plain 300-step full polish -244.8, 6 lost), so the gate keeps the shipped polish; its label gap
# falls before the faults (about 0.01) but not after them (README, "How much of the gap the DT's own
# command history carries").
workflow: train_dt_drop
kind: pipeline
description: An arm of train_dt.yaml with one more polish of the gate's best that fits every command with a fifth of the past command tokens dropped from the context (history_dropout 0.2), 900 steps; in train_dt.yaml's folders, exported under runs/drop/.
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
  airframe_jam_aileron_max_norm: 0.25
train:
  out: runs/train/dt_ail0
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
  out: runs/data/dagger_ail0
  rounds: 20
  episodes: 100
  teacher_fraction: 0.5
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  burn_in_weight: 1.0
  command_margin: 0.1
  airframe_jam: 0.5
  airframe_jam_from_round: 8
  jammed_label: center
  jammed_label_from_round: 11
  airframe_engine: 0.3
  airframe_engine_from_round: 12
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 15
  airframe_jam_aileron: 0.3
  airframe_jam_aileron_from_round: 16
  airframe_dihedral: 0.5
  airframe_dihedral_from_round: 16
  jammed_label_weights: {aileron: 0.0}
  jammed_label_weights_from_round: 16
  validation_episodes: 10
  validation_from_round: 15
  validation_final_episodes: 50
  validation_scenario_episodes: {damaged_wing: 50}
  validation_final_top: 3
  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]
  validation_envelope: true
  validation_averages:
    - {rounds: [15, 18], weights: [0.3, 0.7]}
  polish:
    - {steps: 300, lr: 0.00003, lyapunov_reference: label}
    - {steps: 300, lr: 0.00003, lyapunov_reference: label, kept_commands: [aileron, rudder, throttle],
       kept_weight: 4.0}
    - {steps: 900, lr: 0.00003, lyapunov_reference: label, kept_commands: [aileron, rudder, throttle],
       kept_weight: 4.0}
    - {steps: 900, lr: 0.00003, lyapunov_reference: label, history_dropout: 0.2}
export:
  controller_id: dt
  onnx: runs/drop/dt_controller.onnx
  fmu: runs/drop/dt_controller.fmu
  lyapunov_onnx: runs/drop/lyapunov.onnx
  attention_onnx: runs/drop/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/drop/MANIFEST.json
