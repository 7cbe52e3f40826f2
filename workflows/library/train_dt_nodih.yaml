# An arm of train_dt.yaml (not shipped): the dihedral-fault rounds left out. With 50 semi-wing cases a
# candidate (train_dt_wing_keep.yaml's gate, 2026-12-24) the shipped recipe's rounds 15-20 of that
# day's from-scratch run lose 0, 3, 11, 1, 2 and 29 of 50 semi-wing flights, and their departures
# build sideslip with the rudder against the teacher's label, the mechanism the dihedral faults (a
# weakened or reversed roll due to sideslip) train the student to expect. Here rounds 16-20 fly
# train_dt.yaml's aileron jams, rudder jams and engine faults but no dihedral fault (those flights
# fly the airframe mixture alone), and the gate flies 50 semi-wing cases in every stage and sends
# its three best to the 550 cases.
# Rounds 1-15 are train_dt.yaml's: start from a copy of its training folder's rounds 1-15 and first
# training (runs/train/dt_dih into runs/train/dt_nodih) and of its rounds' data
# (runs/data/dagger_dih/round-1..15 into runs/data/dagger_nodih), which the pipeline then finds done.
# Measured 2026-12-24 (45.9 min of stages on top of the copied rounds): rounds 16-20 lose 4, 0, 2, 0
# and 31 of 50 semi-wing flights (with the dihedral rounds 3, 11, 1, 2, 29), so the dihedral faults
# are not what costs the semi-wing flights; round 20 loses about 30 of 50 either way. The gate ships
# the polish of round 15: -184.7 on the 550 cases, 8 of 50 jammed-aileron flights lost, none of the
# matrix's (the 0.3 / 0.7 average -196.2, 2 lost). Not shipped (README, "What the remaining label gap is").
workflow: train_dt_nodih
kind: pipeline
description: train_dt.yaml's recipe with rounds 16-20 flying aileron jams but no dihedral fault (an ablation of the dihedral rounds), and a gate that flies 50 semi-wing cases in every stage (validation_scenario_episodes) and sends its three best to the 550 cases; exports under runs/nodih/ (a candidate, not the shipped DT).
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
  out: runs/train/dt_nodih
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
  out: runs/data/dagger_nodih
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
  onnx: runs/nodih/dt_controller.onnx
  fmu: runs/nodih/dt_controller.fmu
  lyapunov_onnx: runs/nodih/lyapunov.onnx
  attention_onnx: runs/nodih/dt_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/nodih/MANIFEST.json
