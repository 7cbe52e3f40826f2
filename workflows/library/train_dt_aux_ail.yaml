# train_dt_aux.yaml (the auxiliary head) with three more DAgger rounds, 16-18, in which 30 % of the
# jams are on the aileron instead of the rudder (dagger.airframe_jam_aileron from round 16; 0.1-0.25
# of its travel, dataset.airframe_jam_aileron_max_norm, which leaves the expert data as it is, since
# the expert data draws no aileron jam): the DTs never saw an aileron jam, and fly the held-out
# jammed aileron with the aileron at its stop and hardly any rudder, where the anchored teacher holds
# +0.3 of rudder against the roll. Rounds 1-15 are train_dt_aux.yaml's (its folders, copied into
# these, resume; from scratch they are the same, shard for shard). For this arm jammed_aileron is a
# training fault, not a held-out one. Run once (2026-12-23; 3 rounds of about 8 min beside the test
# suite): rounds 16-18 lost 17, 13, 14 of their 100 flights (round 16 of train_dt_aux.yaml with
# rudder jams only: 6) and validated at -176.1, -181.2 (4 semi-wing-damage flights lost) and -156.9
# on the 80 cases, below round 15's -144.8, so the gate ships what train_dt_aux.yaml ships (the run
# was stopped before its 800-case stage). Round 18 (`workflows export-round train_dt_aux_ail.yaml
# --round 18`, with the shipped envelope), flown on integral_ablation.yaml's cases, keeps all 10 jammed-aileron flights (-506.2; the shipped
# DT loses 2, train_dt_aux.yaml's round 15 8) and flies the jammed rudder at -178.9 (the teacher
# -169.0), but the semi-wing damage at -192.7, below the FCS: it answers the damaged wing's roll
# moment with the rudder as it learned for a stuck aileron (matrix seed 0, 35 s into the turn: 0.46
# of rudder and 5 deg of sideslip where the teacher holds 0.17 and 1.3 deg, the aileron at -0.72
# against -0.37), banks the wrong way and stops its turn 18 deg short of the heading for 15 s: the
# damage reverses the dihedral effect (scale.Clb -1.0), so the rudder's sideslip rolls the other
# way there, which no training airframe does (scale.Clb in the paper's [0.5, 3.0]). docs/training_history.md
# gives the table.
workflow: train_dt_aux_ail
kind: pipeline
description: "train_dt_aux.yaml plus rounds 16-18 in which 30 % of the jams are on the aileron (0.1-0.25 of its travel); folders copied, rounds 1-15 resume; exports under runs/ail/ (a candidate)."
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
  out: runs/train/dt_ail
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
  out: runs/data/dagger_ail
  rounds: 18
  airframe_jam_aileron: 0.3
  airframe_jam_aileron_from_round: 16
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
  validation_from_round: 13
  validation_final_episodes: 100
  validation_final_top: 1
  command_margin: 0.1
  fine_errors: [20.0, 0.035, 4.0]
  fine_errors_from_round: 13
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 15
  validation_final_rounds: [14]
export:
  controller_id: dt_ail
  onnx: runs/ail/dt_aux_controller.onnx
  fmu: runs/ail/dt_aux_controller.fmu
  lyapunov_onnx: runs/ail/lyapunov.onnx
  attention_onnx: runs/ail/dt_aux_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/ail/MANIFEST.json
