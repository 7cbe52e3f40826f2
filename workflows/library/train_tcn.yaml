# The tcn baseline as shipped in artifacts/ (tcn_controller.fmu), under the DT's protocol: the DT's
# data, then DAgger rounds of its own, then the same closed-loop validation gate. First, behaviour
# cloning on the shipped DT's data: its expert dataset (train_dt.yaml, 600 episodes of the anchored
# teacher on the airframe mixture with rudder jams in a fifth of the randomized flights; the shared
# folder resumes instead of collecting again) and the 20 DAgger rounds of train_dt.yaml (flown by
# the DT's students, labelled by the same teacher) (train.include; run train_dt.yaml first), at
# 1,000 steps at batch 64, about 0.5 s a step (300 before). Then 2 DAgger rounds flown by the tcn
# itself (100 flights each, the teacher flying 25 % and 12 % of the steps; half of the randomized
# flights jam the rudder and 30 % of the others lose thrust, as in the DT's last rounds, and 30 % of
# the jams are on the aileron and half the flights with neither a jam nor an engine fault have a
# dihedral fault, as in its rounds 16-20; the anchored teacher labels; 300 fine-tuning steps a round
# on everything so far; two rounds, not the MLP's three, because a round of the sequence models
# costs more), then the first training and the two rounds fly the DT's gate: 110 validation cases (10
# per scenario of the matrix and of the jammed aileron, thrust loss and engine out, seeds from
# 100,000), each candidate exported with the envelope, and the best ships: the matrix's fewest
# losses, then the best mean return over all 110.
# Before, the baselines learnt from the DT's data only: the DT's rounds correct the DT's own drift,
# not the baseline's, so a baseline met states in flight that no label covered.
# As the DT's rounds: a jammed surface's own label is trained to its centre (jammed_label: center,
# in the first training and every round, as the DT's rounds 11-20 train it on all their data), and
# every round flies with the DT's integral action (the same recipe: leaky integrals of the tracking
# errors and the sideslip, jointly gated, half the anchored teacher's integral gains), so that a
# round's checkpoint is two candidates, its own export and its export with the term (the next
# round's change), and the first training's too; the validation gate picks among them.
# Run 2026-12-23/24 (28.7 min by its stages' times); its gate re-flown 2026-12-24 with the DT's:
# over the 110 cases -298.5 (the first training, none lost: ships; the matrix -273.6), -301.2 (with
# the term), -324.9 (round 1) and -294.8 (round 2), which lose 9 and 10 semi-wing-damage cases; the
# same pick as the matrix-only gate; on train_dt_fe.yaml's data the same protocol shipped -175.2.
workflow: train_tcn
kind: pipeline
description: The paper's tcn baseline under the DT's protocol (its data, 2 DAgger rounds of its own, the validation gate), exported as an FMU.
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
  out: runs/train/tcn
  model: tcn
  steps: 1000
  batch_size: 64
  lr: 0.0003
  jammed_label: center
  include: [runs/data/dagger_dih/round-1, runs/data/dagger_dih/round-2, runs/data/dagger_dih/round-3, runs/data/dagger_dih/round-4, runs/data/dagger_dih/round-5, runs/data/dagger_dih/round-6, runs/data/dagger_dih/round-7, runs/data/dagger_dih/round-8, runs/data/dagger_dih/round-9, runs/data/dagger_dih/round-10, runs/data/dagger_dih/round-11, runs/data/dagger_dih/round-12, runs/data/dagger_dih/round-13, runs/data/dagger_dih/round-14, runs/data/dagger_dih/round-15, runs/data/dagger_dih/round-16, runs/data/dagger_dih/round-17, runs/data/dagger_dih/round-18, runs/data/dagger_dih/round-19, runs/data/dagger_dih/round-20]
dagger:
  out: runs/data/dagger_tcn
  rounds: 2
  episodes: 100
  teacher_fraction: 0.25
  teacher_fraction_decay: 0.5
  steps: 300
  nominal_fraction: 0.25
  airframe_jam: 0.5
  airframe_engine: 0.3
  airframe_jam_aileron: 0.3
  airframe_dihedral: 0.5
  jammed_label: center
  integral_action: {tau_s: 60.0, limits: [50.0, 0.05, 5.0, 0.05], gain_scale: 0.5, max_int_beta: 0.3,
                    gate: all, release_tau_s: 5.0}
  integral_action_from_round: 1
  validation_episodes: 10
  validation_from_round: 0
  validation_extra_scenarios: [jammed_aileron, thrust_loss, engine_out]  # as the DT's gate
  validation_envelope: true
  polish: [{steps: 300, lr: 0.00003}]  # as the DT's gate: its best, a tenth of the rounds' rate
  seed: 500000
export:
  controller_id: tcn
  onnx: runs/train/tcn/tcn_controller.onnx  # also inside the FMU (resources/); not kept in artifacts/
  fmu: artifacts/tcn_controller.fmu
  platforms: [linux64, win64]
  envelope: {alpha_max_deg: 12.0, alpha_gain: 3.0, speed_min_fps: 200.0, speed_gain: 0.01}  # as the DT's
