# train_dt_aux_dih.yaml's run (the same folders: rounds 1-20 resume) with two more candidates for its
# gate (dagger.validation_averages): the weight averages of round 15, the auxiliary head's best round on
# the matrix, and round 18, after three rounds with aileron jams and dihedral faults, at 0.7 / 0.3 and
# 0.5 / 0.5. The gate validates them beside the rounds and ships whichever flies its cases best.
# Run once (2026-12-23, 2-core machine, rounds resumed): on the 80 cases the averages validated at
# -143.3 and -143.8, above every round (round 15 -144.8); on the 800 cases the 0.7 / 0.3 average kept
# every flight at -138.4 (round 14 -161.1, as round 15 flew it -155.4), so it ships to runs/avg/. On
# integral_ablation.yaml's 20 scenarios (seeds 0-9) it flies the jammed rudder at -187.6 (the shipped
# DT -234.0), the semi-wing damage at -136.6 (-150.6), nominal at -120.3 (-120.0), within 10 % of
# the anchored teacher in 6 of the 8 matrix scenarios (5), above the FCS in all six held-out faults,
# with 3 of 10 jammed-aileron flights lost (2); the hour -1,274.6 (-1,290.1). The README gives the table.
workflow: train_dt_aux_avg
kind: pipeline
description: "train_dt_aux_dih.yaml's run with two more candidates for its gate: weight averages of round 15 (the head's best matrix round) and round 18 (after three rounds with aileron jams and dihedral faults), 0.7 / 0.3 and 0.5 / 0.5; exports under runs/avg/ (a candidate)."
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
  validation_averages:
    - {rounds: [15, 18], weights: [0.7, 0.3]}
    - {rounds: [15, 18], weights: [0.5, 0.5]}
export:
  controller_id: dt_avg
  onnx: runs/avg/dt_aux_controller.onnx
  fmu: runs/avg/dt_aux_controller.fmu
  lyapunov_onnx: runs/avg/lyapunov.onnx
  attention_onnx: runs/avg/dt_aux_attention.onnx
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}
manifest: runs/avg/MANIFEST.json
