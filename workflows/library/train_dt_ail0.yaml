# An arm of train_dt.yaml (not shipped): rounds 16-20 leave a stuck aileron's own command untaught
# (dagger.jammed_label_weights {aileron: 0}: that label's loss weight 0 on the steps its aileron is
# jammed; a stuck rudder's label stays centred, jammed_label: center). Why: after the semi-wing damage
# the DT's aileron stays near -0.5 where the label asks -0.8 to -1.0, and its rudder goes the wrong way
# (+0.3 to +0.6 against the label's -0.4 to -0.6), as after a stuck aileron: in the first seconds the
# two faults look alike (a sudden rolling moment the aileron does not hold), and the centred label
# pulls a stuck aileron's command, which moves nothing, to 0. Untaught, it costs the stuck aileron
# nothing and leaves the semi-wing's label alone on that command. A scratch fine-tune of the day's gate
# average on all the data (600 steps at 1e-4, cosine) lost 23 of 50 semi-wing flights with the weight
# 0 against 30 with the centred label, and the broken aileron's aileron gap fell from 0.072 to 0.044.
# The gate is train_dt_nodih.yaml's: 50 semi-wing cases in every stage, its three best to the 550.
# Rounds 1-15 are train_dt.yaml's: start from a copy of its training folder's rounds 1-15, first
# training and validation.json (runs/train/dt_dih into runs/train/dt_ail0) and of its rounds' data
# (runs/data/dagger_dih/round-1..15 into runs/data/dagger_ail0), which the pipeline then finds done.
workflow: train_dt_ail0
kind: pipeline
description: train_dt.yaml's recipe with rounds 16-20 leaving a stuck aileron's own command untaught (dagger.jammed_label_weights {aileron 0}; a stuck rudder's label stays centred), and train_dt_nodih.yaml's gate (50 semi-wing cases in every stage, its three best to the 550 cases); exports under runs/ail0/ (a candidate, not the shipped DT).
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
  polish: [{steps: 300, lr: 0.00003, lyapunov_reference: label}]
export:
  controller_id: dt
  onnx: runs/ail0/dt_controller.onnx
  fmu: runs/ail0/dt_controller.fmu
  lyapunov_onnx: runs/ail0/lyapunov.onnx
  attention_onnx: runs/ail0/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/ail0/MANIFEST.json
