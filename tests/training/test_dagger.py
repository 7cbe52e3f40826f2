"""DAgger rounds and what they need: the student in the collection loop, aggregated datasets,
fine-tuning from a previous round, start windows of short (crashed) flights, and a DT whose
action tokens carry no command."""

from __future__ import annotations

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

torch = pytest.importorskip("torch")

from training.collect import CollectConfig, DaggerConfig, collect  # noqa: E402
from training.dataset import DatasetError, load_dataset, load_datasets  # noqa: E402
from training.dt import DecisionTransformer, DTConfig  # noqa: E402
from training.lyapunov import LyapunovConfig  # noqa: E402
from training.provenance import sha256_file  # noqa: E402
from training.train_dt import Prepared, TrainDTConfig, _batch, export, train  # noqa: E402

TINY_DT = DTConfig(d_model=32, n_layer=2, n_head=2, context_steps=5, action_tokens=False)


@pytest.fixture(scope="module")
def round0(tmp_path_factory):
    """Expert data, a tiny student trained on it and its ONNX step model."""
    root = tmp_path_factory.mktemp("dagger")
    collect(CollectConfig(episodes=2, episode_steps=40, episodes_per_shard=2, seed=5), root / "expert", workers=1,
            progress=False)
    cfg = TrainDTConfig(steps=2, batch_size=4, warmup_steps=1, lyapunov_gamma=0.1, model=TINY_DT,
                        lyapunov=LyapunovConfig(steps=3, batch_size=32))
    train(root / "expert", root / "run0", cfg, log=lambda *_: None)
    export(root / "run0", root / "student.onnx")
    return root, cfg


def _dagger(root, **kw) -> DaggerConfig:
    onnx = root / "student.onnx"
    base = dict(episodes=2, episode_steps=30, episodes_per_shard=2, seed=1000, student_onnx=str(onnx),
                student_sha256=sha256_file(onnx))
    return DaggerConfig(**{**base, **kw})


def test_student_flies_and_teacher_labels(round0, tmp_path):
    root, _ = round0
    collect(_dagger(root, teacher_fraction=0.0), tmp_path / "d0", workers=1, progress=False)
    ds = load_dataset(tmp_path / "d0")
    # every step flown by the (barely trained) student: flown and labelled actions differ
    assert np.mean(np.abs(ds.executed - ds.labels).max(axis=1) > 1e-4) > 0.9
    m = json.loads((tmp_path / "d0" / "manifest.json").read_text())
    assert m["config"]["student_sha256"] == sha256_file(root / "student.onnx")
    collect(_dagger(root, teacher_fraction=1.0), tmp_path / "d1", workers=1, progress=False)
    ds1 = load_dataset(tmp_path / "d1")
    np.testing.assert_array_equal(ds1.executed, ds1.labels)  # beta = 1: the teacher alone, no noise


def test_a_student_other_than_the_pinned_one_is_refused(round0, tmp_path):
    root, _ = round0
    with pytest.raises(DatasetError, match="sha256 differs"):
        collect(_dagger(root, student_sha256="0" * 64), tmp_path / "bad", workers=1, progress=False)


def test_a_dataset_moved_with_its_student_resumes(round0, tmp_path):
    root, _ = round0
    collect(_dagger(root), tmp_path / "d", workers=1, progress=False)
    before = (tmp_path / "d" / "shard-00000.parquet").read_bytes()
    (tmp_path / "moved").mkdir()
    (tmp_path / "moved" / "student.onnx").write_bytes((root / "student.onnx").read_bytes())
    moved = _dagger(root, student_onnx=str(tmp_path / "moved" / "student.onnx"))
    m = collect(moved, tmp_path / "d", workers=1, progress=False)  # the same file elsewhere: resumes
    assert m["n_episodes"] == 2 and (tmp_path / "d" / "shard-00000.parquet").read_bytes() == before
    with pytest.raises(DatasetError, match="another configuration"):
        collect(_dagger(root, teacher_fraction=0.3), tmp_path / "d", workers=1, progress=False)
    (tmp_path / "moved" / "student.onnx").write_bytes(b"not the pinned student")
    with pytest.raises(DatasetError, match="sha256 differs"):
        collect(moved, tmp_path / "d", workers=1, progress=False)


def test_aggregated_datasets_keep_episodes_apart(round0, tmp_path):
    root, _ = round0
    collect(_dagger(root), tmp_path / "d", workers=1, progress=False)
    a, b = load_dataset(root / "expert"), load_dataset(tmp_path / "d")
    ab = load_datasets([root / "expert", tmp_path / "d"])
    assert ab.n_steps == a.n_steps + b.n_steps and ab.n_episodes == a.n_episodes + b.n_episodes
    np.testing.assert_array_equal(ab.starts, np.r_[a.starts[:-1], b.starts + a.n_steps])
    assert len(np.unique(ab.episode)) == ab.n_episodes  # episode ids no longer collide
    assert ab.sha256 not in (a.sha256, b.sha256)
    assert load_datasets([tmp_path / "d", root / "expert"]).sha256 != ab.sha256


def test_fine_tuning_keeps_the_first_rounds_normalization(round0, tmp_path):
    root, cfg = round0
    collect(_dagger(root), tmp_path / "d", workers=1, progress=False)
    init = torch.load(root / "run0" / "checkpoint.pt", weights_only=False)
    train([root / "expert", tmp_path / "d"], tmp_path / "run1", TrainDTConfig(**{**cfg.__dict__, "steps": 1}),
          log=lambda *_: None, init_checkpoint=root / "run0" / "checkpoint.pt")
    ck = torch.load(tmp_path / "run1" / "checkpoint.pt", weights_only=False)
    np.testing.assert_array_equal(ck["obs_mean"], init["obs_mean"])
    assert ck["target_rtg"] == init["target_rtg"]
    assert torch.equal(ck["lyapunov"]["V"]["mlp.0.weight"], init["lyapunov"]["V"]["mlp.0.weight"])
    moved = [k for k in init["model"] if not torch.equal(init["model"][k], ck["model"][k])]
    assert moved  # one step from the initial weights, not from scratch
    assert ck["step"] == 1
    # resumed (here at its budget, as a pipeline re-run does), it still keeps the first round's
    # normalization: recomputing it from the aggregated data would rewrite what the weights expect
    logs = []
    train([root / "expert", tmp_path / "d"], tmp_path / "run1", TrainDTConfig(**{**cfg.__dict__, "steps": 1}),
          log=logs.append, init_checkpoint=root / "run0" / "checkpoint.pt")
    again = torch.load(tmp_path / "run1" / "checkpoint.pt", weights_only=False)
    np.testing.assert_array_equal(again["obs_mean"], init["obs_mean"])
    np.testing.assert_array_equal(again["obs_std"], init["obs_std"])
    assert again["target_rtg"] == init["target_rtg"] and not any("restored" in m for m in logs)
    # a checkpoint that such a resume had rewritten is restored to the initial run's normalization
    again["obs_mean"] = again["obs_mean"] + 1.0
    torch.save(again, tmp_path / "run1" / "checkpoint.pt")
    train([root / "expert", tmp_path / "d"], tmp_path / "run1", TrainDTConfig(**{**cfg.__dict__, "steps": 1}),
          log=logs.append, init_checkpoint=root / "run0" / "checkpoint.pt")
    fixed = torch.load(tmp_path / "run1" / "checkpoint.pt", weights_only=False)
    np.testing.assert_array_equal(fixed["obs_mean"], init["obs_mean"])
    assert any("restored" in m for m in logs)


def test_kept_commands_stay_as_the_initial_network_commanded_them(round0, tmp_path):
    """kept_commands: a fine-tune fits the other commands to the labels and trains the kept ones to the
    initial network's own commands, so they move far less than in the same fine-tune without it; it
    needs an initial network, and a name that is not a command is refused by name."""
    from training.train_dt import policy_weights, prepare

    root, cfg = round0
    init = root / "run0" / "checkpoint.pt"
    base = {**cfg.__dict__, "steps": 15, "lr": 3e-3, "warmup_steps": 1}
    keep = ("aileron", "rudder", "throttle")
    logs = []
    train(root / "expert", tmp_path / "free", TrainDTConfig(**base), log=lambda *_: None, init_checkpoint=init)
    train(root / "expert", tmp_path / "kept", TrainDTConfig(**{**base, "kept_commands": keep}), log=logs.append,
          init_checkpoint=init)
    assert any("kept commands (the initial network's): aileron, rudder, throttle" in m for m in logs)
    ds = load_dataset(root / "expert")
    ck0 = torch.load(init, weights_only=False)
    p = prepare(ds, cfg, (ck0["obs_mean"], ck0["obs_std"], ck0["target_rtg"]))
    rtg, obs, act, *_ = _batch(p, ds, np.random.default_rng(1), 16, cfg.model.context_steps, "cpu",
                               start_fraction=0.5)

    def commands(path):
        model = DecisionTransformer(cfg.model)
        model.load_state_dict(policy_weights(torch.load(path, weights_only=False)))
        with torch.no_grad():
            return model.eval()(rtg, obs, act, clip=False)

    start = commands(init)
    moved = {run: (commands(tmp_path / run / "checkpoint.pt") - start).abs().mean(dim=(0, 1))
             for run in ("free", "kept")}
    for k in (0, 2, 3):  # the kept commands
        assert moved["kept"][k] < 0.5 * moved["free"][k], (k, moved)
    assert moved["kept"][1] > 0.5 * moved["free"][1]  # the elevator still learns its label
    with pytest.raises(ValueError, match=r"kept_commands \['rudder'\] keep the initial network's commands"):
        train(root / "expert", tmp_path / "none", TrainDTConfig(**{**base, "kept_commands": ("rudder",)}),
              log=lambda *_: None)
    with pytest.raises(ValueError, match="kept_commands: 'flaps' is not one of aileron, elevator, rudder, throttle"):
        TrainDTConfig(kept_commands=("flaps",))
    with pytest.raises(ValueError, match="names a command twice"):
        TrainDTConfig(kept_commands=("rudder", "rudder"))
    with pytest.raises(ValueError, match="every command kept leaves nothing to learn"):
        TrainDTConfig(kept_commands=("aileron", "elevator", "rudder", "throttle"))
    with pytest.raises(ValueError, match="kept_command_weight: -1.0 must be > 0 and finite"):
        TrainDTConfig(kept_commands=("rudder",), kept_command_weight=-1.0)
    strong = []  # a stronger anchor multiplies the kept commands' loss weights alone
    train(root / "expert", tmp_path / "strong", TrainDTConfig(**{**base, "steps": 1, "kept_commands": keep,
                                                                  "kept_command_weight": 4.0}),
          log=strong.append, init_checkpoint=init)
    weights = [m for m in logs + strong if m.startswith("action loss weights")]
    plain, x4 = (np.array(json.loads(m.split("weights ")[1])) for m in weights)
    np.testing.assert_allclose(x4[[0, 2, 3]], 4 * plain[[0, 2, 3]], atol=0.01)  # logged to 3 decimals
    assert x4[1] == plain[1]


def test_start_windows_of_short_flights_are_scored_to_their_end():
    n_obs = 30
    feats = np.arange(n_obs, dtype=np.float32)[:, None].repeat(17, axis=1)
    p = Prepared(feats=feats, mean=np.zeros(17, np.float32), std=np.ones(17, np.float32),
                 rtg=np.zeros(n_obs, np.float32), target_rtg=0.0, window_starts=np.array([10]), burn_in=4,
                 episode_starts=np.array([0, 10]), episode_lengths=np.array([3, 20]),
                 action_weights=np.ones(4, np.float32))

    class DS:
        executed = labels = np.zeros((n_obs, 4), np.float32)
        lyap = np.zeros((n_obs, 7), np.float32)

    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(20):
        _, obs, *_, scored, _ = _batch(p, DS, rng, 4, 5, "cpu", start_fraction=0.5)
        for i in range(2):  # start windows
            first = int(obs[i, 0, 0])
            seen.add(first)
            length = 3 if first == 0 else 9
            assert scored[i].tolist() == [1.0] * length + [0.0] * (9 - length)
            assert float(obs[i, -1, 0]) == first + length - 1  # past the end: the last row again
        assert scored[2:, :4].sum() == 0 and scored[2:, 4:].min() == 1.0
    assert seen == {0, 10}


def test_without_action_tokens_the_commands_do_not_reach_the_model():
    torch.manual_seed(0)
    m = DecisionTransformer(TINY_DT)
    rtg, obs = torch.zeros(2, 7, 1), torch.randn(2, 7, 17)
    a = m(rtg, obs, torch.rand(2, 7, 4))
    b = m(rtg, obs, torch.zeros(2, 7, 4))
    torch.testing.assert_close(a, b)
    assert not m.embed_action.weight.requires_grad and torch.count_nonzero(m.embed_action.weight) == 0
    with_tokens = DecisionTransformer(DTConfig(d_model=32, n_layer=2, n_head=2, context_steps=5))
    assert not torch.allclose(with_tokens(rtg, obs, torch.rand(2, 7, 4)), with_tokens(rtg, obs, torch.zeros(2, 7, 4)))


def test_balanced_parts_draw_each_dataset_equally_often(round0, tmp_path):
    from training.train_dt import prepare

    root, cfg = round0
    collect(_dagger(root, episode_steps=60), tmp_path / "d", workers=1, progress=False)
    ds = load_datasets([root / "expert", tmp_path / "d"])
    p = prepare(ds, cfg)
    part = np.searchsorted(ds.part_offsets, p.window_starts, side="right") - 1
    np.testing.assert_allclose([p.window_p[part == i].sum() for i in (0, 1)], [0.5, 0.5])
    assert prepare(ds, TrainDTConfig(**{**cfg.__dict__, "balance_parts": False})).window_p is None
    assert prepare(load_dataset(root / "expert"), cfg).window_p is None  # one part: uniform


def test_late_parts_weigh_the_newest_rounds_windows(round0, tmp_path):
    """late_parts / late_part_weight: the last parts' share of the mid-flight windows is their weight's, balanced
    or not; a weight of 1 changes nothing; bad values and more late parts than the data has are refused."""
    from training.train_dt import prepare

    root, cfg = round0
    for name in ("d1", "d2"):
        collect(_dagger(root, episode_steps=60), tmp_path / name, workers=1, progress=False)
    ds = load_datasets([root / "expert", tmp_path / "d1", tmp_path / "d2"])
    part = lambda p: np.searchsorted(ds.part_offsets, p.window_starts, side="right") - 1  # noqa: E731
    with_cfg = lambda **kw: TrainDTConfig(**{**cfg.__dict__, **kw})  # noqa: E731
    p = prepare(ds, with_cfg(late_parts=1, late_part_weight=4.0))
    np.testing.assert_allclose([p.window_p[part(p) == i].sum() for i in range(3)], [1 / 6, 1 / 6, 4 / 6])
    p = prepare(ds, with_cfg(late_parts=2, late_part_weight=3.0, balance_parts=False))
    count = np.bincount(part(p), minlength=3).astype(float)
    np.testing.assert_allclose([p.window_p[part(p) == i].sum() for i in range(3)],
                               count * [1, 3, 3] / (count * [1, 3, 3]).sum())
    np.testing.assert_array_equal(prepare(ds, with_cfg(late_parts=2)).window_p, prepare(ds, cfg).window_p)
    for bad, match in (({"late_parts": 4, "late_part_weight": 2.0}, "3 parts"),
                       ({"late_parts": 1, "late_part_weight": 0.0}, "late_part_weight"),
                       ({"late_parts": -1}, "late_parts")):
        with pytest.raises(ValueError, match=match):
            prepare(ds, with_cfg(**bad))


def test_long_start_windows_skip_flights_shorter_than_a_window(round0):
    from training.train_dt import burn_in_steps, prepare

    root, cfg = round0
    ds = load_dataset(root / "expert")
    n = burn_in_steps(cfg) + cfg.model.context_steps
    long = prepare(ds, TrainDTConfig(**{**cfg.__dict__, "start_windows": "long"}))
    assert set(long.episode_starts) == {a for a, b in zip(ds.starts[:-1], ds.starts[1:], strict=True) if b - a >= n}
    with pytest.raises(ValueError, match="start_windows 'some'"):
        prepare(ds, TrainDTConfig(**{**cfg.__dict__, "start_windows": "some"}))


def test_dagger_flies_some_episodes_with_the_airframe_as_designed(round0, tmp_path):
    root, _ = round0
    collect(_dagger(root, episodes=6, episodes_per_shard=6, episode_steps=5, nominal_fraction=0.5), tmp_path / "d",
            workers=1, progress=False)
    t = pq.read_table(tmp_path / "d" / "shard-00000.parquet")
    first = t.column("step").to_numpy() == 0
    scales = np.stack([t.column(c).to_numpy()[first] for c in t.column_names if c.startswith("priv.scale.")], axis=1)
    designed = np.abs(scales - 1.0).max(axis=1) < 1e-6
    assert 0 < designed.sum() < first.sum()  # some flights nominal, the rest randomized


def test_burn_in_weight_scores_the_cut_context_steps_of_mid_flight_windows():
    n_obs = 40
    p = Prepared(feats=np.zeros((n_obs, 17), np.float32), mean=np.zeros(17, np.float32),
                 std=np.ones(17, np.float32), rtg=np.zeros(n_obs, np.float32), target_rtg=0.0,
                 window_starts=np.array([5, 20]), burn_in=4, episode_starts=np.array([0]),
                 episode_lengths=np.array([40]), action_weights=np.ones(4, np.float32))

    class DS:
        executed = labels = np.zeros((n_obs, 4), np.float32)
        lyap = np.zeros((n_obs, 7), np.float32)

    *_, scored, _ = _batch(p, DS, np.random.default_rng(0), 4, 5, "cpu", start_fraction=0.25, burn_in_weight=0.5)
    assert scored[0].tolist() == [1.0] * 9  # the start window: exact throughout
    assert scored[1:].tolist() == [[0.5] * 4 + [1.0] * 5] * 3


def test_jam_windows_take_their_share_of_the_mid_flight_windows(round0):
    from training.train_dt import burn_in_steps, prepare

    root, cfg = round0
    ds = load_dataset(root / "expert")
    n = burn_in_steps(cfg) + cfg.model.context_steps
    with pytest.raises(ValueError, match="no window of the dataset ends with a jammed surface"):
        prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jam_window_fraction": 0.5}))
    ds.jammed = np.zeros(ds.n_steps, dtype=bool)
    ds.jammed[ds.starts[1] - 1] = True  # the first flight's last step: one window ends there
    p = prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jam_window_fraction": 0.5}))
    assert p.jam_window_starts.tolist() == [ds.starts[1] - n]
    _, obs, *_ = _batch(p, ds, np.random.default_rng(0), 8, cfg.model.context_steps, "cpu", start_fraction=0.0,
                        jam_fraction=0.5)
    jam_window = torch.from_numpy(p.feats[ds.starts[1] - n:ds.starts[1]])
    assert sum(torch.equal(obs[i], jam_window) for i in range(8)) >= 4  # the last half of the batch
    with pytest.raises(ValueError, match="jam_window_fraction 1.5"):
        prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jam_window_fraction": 1.5}))
    # without jams the batch draws as before: the same windows from the same seed
    plain = prepare(ds, cfg)
    a = _batch(plain, ds, np.random.default_rng(3), 8, cfg.model.context_steps, "cpu", start_fraction=0.25)[1]
    b = _batch(plain, ds, np.random.default_rng(3), 8, cfg.model.context_steps, "cpu", start_fraction=0.25,
               jam_fraction=0.5)[1]
    assert torch.equal(a, b)


def test_jammed_label_weight_drops_only_the_jammed_surfaces_label(round0):
    """jammed_label_weight scales the label of the jammed surface's own command, on the jammed steps
    only; the default leaves the batch without weights (the recipes before it, unchanged)."""
    from training.train_dt import prepare

    root, cfg = round0
    ds = load_dataset(root / "expert")
    assert ds.jammed_channels.shape == (ds.n_steps, 4) and not ds.jammed_channels.any()
    assert prepare(ds, cfg).label_weights is None
    assert _batch(prepare(ds, cfg), ds, np.random.default_rng(0), 4, 5, "cpu", start_fraction=0.5)[-1] is None
    ds.jammed_channels = np.zeros((ds.n_steps, 4), dtype=bool)
    ds.jammed_channels[5:20, 2] = True  # rudder jammed on 15 steps
    p = prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label_weight": 0.0}))
    expect = np.ones((ds.n_steps, 4), dtype=np.float32)
    expect[5:20, 2] = 0.0
    np.testing.assert_array_equal(p.label_weights, expect)
    *_, label_w = _batch(p, ds, np.random.default_rng(0), 4, 5, "cpu", start_fraction=1.0)
    assert label_w.shape[-1] == 4 and float(label_w[..., [0, 1, 3]].min()) == 1.0
    with pytest.raises(ValueError, match="jammed_label_weight -0.5"):
        prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label_weight": -0.5}))


def test_jammed_label_weights_weigh_each_surface_on_its_own(round0):
    """jammed_label_weights: a surface's own weight while it is jammed, in place of jammed_label_weight
    for that surface alone; another jammed surface keeps jammed_label_weight; a name that is not a
    surface, or a weight outside [0, 1], is refused by name."""
    from training.train_dt import prepare

    root, cfg = round0
    ds = load_dataset(root / "expert")
    ds.jammed_channels = np.zeros((ds.n_steps, 4), dtype=bool)
    ds.jammed_channels[5:20, 0] = True  # aileron jammed on 15 steps
    ds.jammed_channels[30:40, 2] = True  # rudder on 10 others
    p = prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label_weights": {"aileron": 0.0}}))
    expect = np.ones((ds.n_steps, 4), dtype=np.float32)
    expect[5:20, 0] = 0.0
    np.testing.assert_array_equal(p.label_weights, expect)
    p = prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label_weight": 0.5,
                                     "jammed_label_weights": {"aileron": 0.0}}))
    expect[30:40, 2] = 0.5
    np.testing.assert_array_equal(p.label_weights, expect)
    assert prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label_weights": {"rudder": 1.0}})).label_weights is None
    with pytest.raises(ValueError, match="jammed_label_weights: 'throttle' is not one of aileron, elevator, rudder"):
        prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label_weights": {"throttle": 0.0}}))
    with pytest.raises(ValueError, match="jammed_label_weights: aileron: 2.0 is not in"):
        prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label_weights": {"aileron": 2.0}}))


def test_centred_jam_label_replaces_only_the_jammed_surfaces_label(round0):
    """jammed_label: center trains a jammed surface's own command to 0 on its jammed steps; every
    other label, and the default's batch, are the teacher's."""
    from training.train_dt import prepare

    root, cfg = round0
    ds = load_dataset(root / "expert")
    assert prepare(ds, cfg).labels is None
    ds.jammed_channels = np.zeros((ds.n_steps, 4), dtype=bool)
    ds.jammed_channels[5:20, 2] = True  # rudder jammed on 15 steps
    ds.labels[5:20, 2] = 0.6  # where the teacher holds the jam
    p = prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label": "center"}))
    expect = ds.labels.copy()
    expect[5:20, 2] = 0.0
    np.testing.assert_array_equal(p.labels, expect)
    assert float(np.abs(ds.labels[5:20, 2] - 0.6).max()) == 0.0  # the dataset itself is untouched
    labels = _batch(p, ds, np.random.default_rng(0), 4, 5, "cpu", start_fraction=1.0)[3]
    teacher = _batch(prepare(ds, cfg), ds, np.random.default_rng(0), 4, 5, "cpu", start_fraction=1.0)[3]
    assert not torch.equal(labels, teacher) and torch.equal(labels[..., [0, 1, 3]], teacher[..., [0, 1, 3]])
    with pytest.raises(ValueError, match="jammed_label 'zero' is not one of teacher, center"):
        prepare(ds, TrainDTConfig(**{**cfg.__dict__, "jammed_label": "zero"}))


@pytest.mark.parametrize("surface, channel, keys", [("rudder", 2, {}),
                                                     ("aileron", 0, {"airframe_jam_aileron": 1.0})])
def test_the_loader_flags_the_jammed_surface_per_command(tmp_path, surface, channel, keys):
    """Collected jam flights: jammed_channels marks the jammed surface's command exactly where
    priv.<surface>.jam is set, never another command (rudder jams, and aileron jams when the mix
    puts every jam on the aileron)."""
    # a jam sets in 5-60 s into a flight (plant.randomization.JAM_ONSET_S): 61 s flights all see it
    collect(CollectConfig(episodes=2, episode_steps=610, episodes_per_shard=2, seed=3, airframe_design=0.0,
                          airframe_sparse=1.0, airframe_sparse_rows=1, airframe_jam=1.0, **keys), tmp_path / "jam",
            workers=1, progress=False)
    ds = load_dataset(tmp_path / "jam")
    t = pq.read_table(tmp_path / "jam" / "shard-00000.parquet")
    order = np.lexsort((t.column("step").to_numpy(), t.column("episode").to_numpy()))
    jammed = t.column(f"priv.{surface}.jam").to_numpy()[order] > 0.5
    assert 0 < jammed.sum() < ds.n_steps
    np.testing.assert_array_equal(ds.jammed_channels[:, channel], jammed)
    assert not ds.jammed_channels[:, [c for c in range(4) if c != channel]].any()
    np.testing.assert_array_equal(ds.jammed, jammed)
