# train_dt_aux_ail.yaml (the auxiliary head, with 30 % of the jams on the aileron from round 16) plus
# dihedral faults in rounds 16-20 (dagger.airframe_dihedral 0.5: half the randomized flights with
# neither a jam nor an engine fault weaken or reverse the dihedral effect from a random time 5-60 s
# on, scale.Clb and scale.Clr each uniform in [-1.5, 0.5], below the paper's 0.5-3). Why: with the
# aileron jams alone, round 18 answers the semi-wing damage's roll with the rudder as for a stuck
# aileron, and the damage reverses the dihedral effect (scale.Clb -1.0), so that rudder rolls the
# wrong way; no training airframe reversed it. For this arm both the jammed aileron and the
# matrix's damaged_wing lie inside its training family. Rounds 1-15 are train_dt_aux.yaml's (its
# folders, copied into these, resume). Run once (2026-12-23, on the 2-core machine): rounds 16-20
# lost 16, 12, 10, 18, 18 of their 100 flights (train_dt_aux_ail.yaml's 16-18: 17, 13, 14) and
# validated at -174.5, -158.2, -150.3, -153.1 and -236.0 on the 80 cases (round 20 loses all 10
# semi-wing-damage cases), all below round 15's -144.8, so the gate ships what train_dt_aux.yaml
# ships (the run was stopped before its 800-case stage). Round 18 (`workflows export-round
# train_dt_aux_dih.yaml --round 18`, the shipped envelope) on integral_ablation.yaml's 20 cases, 10
# seeds: semi-wing damage -159.4 (train_dt_aux_ail.yaml's round 18 -192.7, the FCS -168.7, the
# shipped DT -150.6), yaw-moment bias -258.8 (the best DT measured; -283.6, -297.0, -287.9), jammed
# rudder -190.6 (-178.9), but the jammed aileron 5 of 10 lost (0 of 10) and the matrix's small faults 2-11
# worse than the shipped DT. So the dihedral rounds buy back part of the semi-wing damage and give
# back part of the aileron jam: the student does not yet tell the two apart. docs/training_history.md gives the table.
workflow: train_dt_aux_dih
kind: pipeline
description: "train_dt_aux_ail.yaml plus dihedral faults (scale.Clb, scale.Clr in [-1.5, 0.5] from a random time) in half the unjammed flights with the engine intact, rounds 16-20; folders copied, rounds 1-15 resume; exports under runs/dih/ (a candidate)."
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
  out: runs/train/dt_dih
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
  out: runs/data/dagger_dih
  rounds: 20
  airframe_jam_aileron: 0.3
  airframe_jam_aileron_from_round: 16
  airframe_dihedral: 0.5
  airframe_dihedral_from_round: 16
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
  controller_id: dt_dih
  onnx: runs/dih/dt_aux_controller.onnx
  fmu: runs/dih/dt_aux_controller.fmu
  lyapunov_onnx: runs/dih/lyapunov.onnx
  attention_onnx: runs/dih/dt_aux_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/dih/MANIFEST.json
