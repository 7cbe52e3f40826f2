# An arm of train_dt.yaml (not shipped): rounds 16-20 weigh the auxiliary head's loss on the parameters
# that tell a stuck aileron from a semi-wing's damage (dagger.aux_parameter_weights: the aileron's jam
# flag 20, scale.Clda and scale.Clb 10; the other 67 parameters 1). Why: without the aileron-jam rounds
# (train_dt_noail.yaml) the semi-wing departures go and the stuck aileron is lost, so the student must
# tell the two faults apart, and with 70 parameters alike the jam flag is 1/70 of the head's loss.
# The gate is train_dt_nodih.yaml's: 50 semi-wing cases in every stage, its three best to the 550.
# Rounds 1-15 are train_dt.yaml's: start from a copy of its training folder's rounds 1-15, first
# training and validation.json (runs/train/dt_dih into runs/train/dt_auxid) and of its rounds' data
# (runs/data/dagger_dih/round-1..15 into runs/data/dagger_auxid), which the pipeline then finds done.
# Measured 2026-12-24 (61.9 min of stages on top of the copied rounds): rounds 16-20 lose 6, 2, 0, 34
# and 31 of 50 semi-wing flights (without the weights 3, 11, 1, 2 and 29) and 1, 2, 0, 0 and 0 of 10
# jammed-aileron flights (without them 10, 5, 2, 8 and 1): the weights help the stuck aileron, not the
# semi-wing. Round 18 flies the 550 cases with none lost (-190.4; unweighted -190.0, 1 lost); the
# polish of round 18 loses 32 of 50 semi-wing flights. The gate ships the 0.3 / 0.7 average:
# -187.8 on the 550 cases, 1 of 50 jammed-aileron flights lost (the shipped DT -179.5, 1 lost). Not
# shipped (README, "What the remaining label gap is").
workflow: train_dt_auxid
kind: pipeline
description: train_dt.yaml's recipe with rounds 16-20 weighing the auxiliary head's loss 20 times on the aileron's jam flag and 10 times on scale.Clda and scale.Clb (dagger.aux_parameter_weights), and train_dt_nodih.yaml's gate (50 semi-wing cases in every stage, its three best to the 550 cases); exports under runs/auxid/ (a candidate, not the shipped DT).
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
  out: runs/train/dt_auxid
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
  out: runs/data/dagger_auxid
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
  aux_parameter_weights: {aileron.jam: 20.0, scale.Clda: 10.0, scale.Clb: 10.0}
  aux_parameter_weights_from_round: 16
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
  onnx: runs/auxid/dt_controller.onnx
  fmu: runs/auxid/dt_controller.fmu
  lyapunov_onnx: runs/auxid/lyapunov.onnx
  attention_onnx: runs/auxid/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/auxid/MANIFEST.json
