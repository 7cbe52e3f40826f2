"""The DT's auxiliary head (TrainDTConfig.aux_weight): the privileged parameter vectors it learns
from, its loss, fine-tuning across students with and without it, and an ONNX step model that
leaves it out."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest

torch = pytest.importorskip("torch")

import onnxruntime as ort  # noqa: E402

from plant.parameters import DEFAULTS, PARAMETER_NAMES  # noqa: E402
from training.collect import CollectConfig, collect  # noqa: E402
from training.dataset import PRIV_COLS, load_dataset, load_datasets  # noqa: E402
from training.dt import DecisionTransformer, DTConfig  # noqa: E402
from training.lyapunov import LyapunovConfig  # noqa: E402
from training.train_dt import TrainDTConfig, _batch, export, prepare, train  # noqa: E402

TINY = DTConfig(d_model=32, n_layer=2, n_head=2, context_steps=5)


def _cfg(**kw) -> TrainDTConfig:
    base = dict(steps=3, batch_size=4, warmup_steps=1, lyapunov_gamma=0.0, model=TINY,
                lyapunov=LyapunovConfig(steps=3, batch_size=32), checkpoint_every=1000)
    return TrainDTConfig(**{**base, **kw})


@pytest.fixture(scope="module")
def expert(tmp_path_factory):
    """Two flights on randomized airframes (the paper's draws: every row of its table perturbed)."""
    root = tmp_path_factory.mktemp("aux")
    collect(CollectConfig(episodes=2, episode_steps=40, episodes_per_shard=2, seed=11), root / "expert", workers=1,
            progress=False)
    return root


def test_parameter_vectors_load_on_request_and_match_the_shards(expert):
    folder = expert / "expert"
    assert load_dataset(folder).privileged is None
    ds = load_dataset(folder, privileged=True)
    assert ds.privileged.shape == (ds.n_steps, len(PARAMETER_NAMES)) and ds.privileged.dtype == np.float32
    t = pq.read_table(folder / "shard-00000.parquet")
    order = np.lexsort((t.column("step").to_numpy(), t.column("episode").to_numpy()))
    j = PRIV_COLS.index("priv.scale.Clda")
    np.testing.assert_array_equal(ds.privileged[:, j], t.column("priv.scale.Clda").to_numpy()[order])
    assert np.ptp(ds.privileged[:, j]) > 0  # the randomization moved it: something to predict
    both = load_datasets([folder, folder], privileged=True)
    assert both.privileged.shape == (2 * ds.n_steps, len(PARAMETER_NAMES))


def test_a_parameter_a_shard_predates_reads_as_its_default(expert, tmp_path):
    t = pq.read_table(expert / "expert" / "shard-00000.parquet")
    old = tmp_path / "old"
    old.mkdir()
    (old / "manifest.json").write_bytes((expert / "expert" / "manifest.json").read_bytes())
    pq.write_table(t.drop(["priv.engine.thrust_scale"]), old / "shard-00000.parquet")
    ds = load_dataset(old, verify=False, privileged=True)
    j = PRIV_COLS.index("priv.engine.thrust_scale")
    assert np.all(ds.privileged[:, j] == np.float32(DEFAULTS["engine.thrust_scale"]))


def test_targets_are_standardized_and_a_fine_tuning_run_keeps_its_initial_normalization(expert):
    ds = load_dataset(expert / "expert", privileged=True)
    p = prepare(ds, _cfg(aux_weight=0.1))
    varying = np.ptp(ds.privileged, axis=0) > 0
    np.testing.assert_allclose(p.aux_targets[:, varying].mean(axis=0), 0.0, atol=1e-4)
    np.testing.assert_allclose(p.aux_targets[:, varying].std(axis=0), 1.0, atol=1e-3)
    assert np.all(p.aux_std[~varying] == 1.0)  # a constant parameter: its spread floored, its target 0
    kept = prepare(ds, _cfg(aux_weight=0.1), aux_normalization=(p.aux_mean + 1.0, p.aux_std))
    np.testing.assert_allclose(kept.aux_targets, p.aux_targets - 1.0 / p.aux_std, atol=1e-5)
    *_, aux = _batch(p, ds, np.random.default_rng(0), 4, 5, "cpu", start_fraction=0.5, with_aux=True)
    assert aux.shape[0] == 4 and aux.shape[-1] == len(PARAMETER_NAMES)
    assert prepare(ds, _cfg()).aux_targets is None
    with pytest.raises(ValueError, match="without its parameter vectors"):
        prepare(load_dataset(expert / "expert"), _cfg(aux_weight=0.1))
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="aux_weight"):
            TrainDTConfig(aux_weight=bad)


def test_the_auxiliary_loss_trains_and_the_step_model_leaves_the_head_out(expert, tmp_path):
    res = train(expert / "expert", tmp_path / "aux", _cfg(aux_weight=0.5), log=lambda *_: None)
    assert res["loss_aux"] > 0
    ck = torch.load(tmp_path / "aux" / "checkpoint.pt", weights_only=False)
    assert ck["model_args"]["aux_outputs"] == len(PARAMETER_NAMES) and ck["aux_mean"].shape == (len(PARAMETER_NAMES),)
    assert "aux_head.weight" in ck["model"]
    export(tmp_path / "aux", tmp_path / "aux.onnx")
    model = DecisionTransformer(DTConfig(**ck["model_args"]))
    model.load_state_dict(ck["model"])
    model.eval()
    session = ort.InferenceSession(str(tmp_path / "aux.onnx"), providers=["CPUExecutionProvider"])
    ds = load_dataset(expert / "expert")
    from training.onnx_graph import controller_features, normalize

    raw = ds.inputs[:12]
    obs = torch.from_numpy(normalize(controller_features(raw), ck["obs_mean"], ck["obs_std"]))
    state_t, state_o = model.initial_state(), np.zeros((1, model.state_size), np.float32)
    for t in range(len(raw)):
        with torch.no_grad():
            a_t, state_t = model.step(obs[t : t + 1], state_t, ck["target_rtg"])
        a_o, state_o = session.run(None, {"obs": raw[t : t + 1], "state": state_o})
        assert np.max(np.abs(a_o - a_t.numpy())) <= 1e-5
    assert state_o.shape[1] == DecisionTransformer(TINY).state_size  # the head adds nothing to the FMU state


def test_fine_tuning_adds_or_drops_the_head(expert, tmp_path):
    train(expert / "expert", tmp_path / "plain", _cfg(), log=lambda *_: None)
    plain = torch.load(tmp_path / "plain" / "checkpoint.pt", weights_only=False)
    assert "aux_head.weight" not in plain["model"] and plain["aux_mean"] is None
    # a plain student fine-tuned with the head: its weights carry over, the head starts fresh
    train(expert / "expert", tmp_path / "with", _cfg(aux_weight=0.2, steps=1), log=lambda *_: None,
          init_checkpoint=tmp_path / "plain" / "checkpoint.pt")
    with_head = torch.load(tmp_path / "with" / "checkpoint.pt", weights_only=False)
    assert "aux_head.weight" in with_head["model"]
    # and back: a student with the head fine-tuned without it keeps the rest and drops the head
    train(expert / "expert", tmp_path / "without", _cfg(steps=1), log=lambda *_: None,
          init_checkpoint=tmp_path / "with" / "checkpoint.pt")
    without = torch.load(tmp_path / "without" / "checkpoint.pt", weights_only=False)
    assert "aux_head.weight" not in without["model"] and "aux_outputs" in without["model_args"]
    assert without["model_args"]["aux_outputs"] == 0
    with pytest.raises(ValueError, match="no auxiliary head"):
        DecisionTransformer(TINY)(torch.zeros(1, 2, 1), torch.zeros(1, 2, 17), torch.zeros(1, 2, 4), aux=True)


def test_per_parameter_weights_reach_the_auxiliary_loss(expert, tmp_path):
    ds = load_dataset(expert / "expert", privileged=True)
    p = prepare(ds, _cfg(aux_weight=0.1, aux_parameter_weights={"aileron.jam": 20.0, "scale.Clda": 0.0}))
    assert p.aux_weights.shape == (len(PARAMETER_NAMES),)
    assert p.aux_weights[PARAMETER_NAMES.index("aileron.jam")] == 20.0
    assert p.aux_weights[PARAMETER_NAMES.index("scale.Clda")] == 0.0
    assert np.sum(p.aux_weights == 1.0) == len(PARAMETER_NAMES) - 2
    assert prepare(ds, _cfg(aux_weight=0.1)).aux_weights is None
    # every weight 0: nothing of the head's error is left in its loss; the same run unweighted has some
    zero = {n: 0.0 for n in PARAMETER_NAMES}
    res = train(expert / "expert", tmp_path / "zero", _cfg(aux_weight=0.5, steps=1, aux_parameter_weights=zero),
                log=lambda *_: None)
    assert res["loss_aux"] == 0.0
    plain = train(expert / "expert", tmp_path / "plain", _cfg(aux_weight=0.5, steps=1), log=lambda *_: None)
    assert plain["loss_aux"] > 0


@pytest.mark.parametrize("weights, match", [({"aileron.jammed": 2.0}, "'aileron.jammed' is not a parameter"),
                                            ({"aileron.jam": -1.0}, "aileron.jam: -1.0 must be >= 0"),
                                            ({"aileron.jam": float("nan")}, "must be >= 0 and finite")])
def test_per_parameter_weights_refuse_an_unknown_name_or_a_bad_weight(weights, match):
    with pytest.raises(ValueError, match=match):
        TrainDTConfig(aux_weight=0.1, aux_parameter_weights=weights)
    with pytest.raises(ValueError, match="need aux_weight > 0"):
        TrainDTConfig(aux_parameter_weights={"aileron.jam": 2.0})
