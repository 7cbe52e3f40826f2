"""DT attention probe (training/attention.py): the probabilities the step model and forward compute."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import onnxruntime as ort  # noqa: E402

from training.attention import export_dt_attention_onnx, key_layout, probe_steps, window_inputs  # noqa: E402
from training.dt import QUERY_CHUNK_TOKENS, DecisionTransformer, DTConfig  # noqa: E402
from training.dt_graph import DTGraphInputs  # noqa: E402
from training.onnx_graph import controller_features, normalize  # noqa: E402
from training.train_dt import TrainDTConfig, burn_in_steps, export  # noqa: E402

ATOL = 1e-5
TARGET_RTG = -0.2
MEAN = np.r_[0, 0, 0, 3000, np.zeros(13)].astype(np.float32)
STD = np.r_[140, 1.5, 1.4, 100, np.ones(13)].astype(np.float32)
TINY = DTConfig(d_model=32, n_layer=2, n_head=2, context_steps=4)
torch.set_num_threads(1)


def _raw_inputs(n_steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    raw = rng.standard_normal((n_steps, 19)).astype(np.float32)
    raw[:, [0, 3]] = 3000 + 100 * raw[:, [0, 3]]
    raw[:, [1, 4]] = np.pi * np.tanh(raw[:, [1, 4]])  # heading errors cross the +-pi seam
    return raw


def _model(cfg: DTConfig, seed: int = 0) -> DecisionTransformer:
    torch.manual_seed(seed)
    model = DecisionTransformer(cfg).eval()
    with torch.no_grad():  # sharper attention than at initialization, so the maps are not uniform
        for name, p in model.named_parameters():
            if p.requires_grad:
                p.add_((0.3 if "qkv" in name else 0.05) * torch.randn_like(p))
    return model


class _SoftmaxTap:
    """Records every torch.softmax output: in DecisionTransformer only the attention calls it."""

    def __init__(self, monkeypatch):
        self.calls: list[torch.Tensor] = []
        real = torch.softmax

        def tap(*args, **kwargs):
            out = real(*args, **kwargs)
            self.calls.append(out.detach().clone())
            return out

        monkeypatch.setattr(torch, "softmax", tap)


def _probe(model, tmp_path) -> ort.InferenceSession:
    inputs = DTGraphInputs.from_module(model, MEAN, STD, TARGET_RTG, {"test": 1})
    path = export_dt_attention_onnx(model, tmp_path / "dt_attention.onnx", inputs)
    return ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])


def _run(session, feeds) -> tuple[np.ndarray, np.ndarray]:
    obs, act, valid = feeds
    att, action = session.run(None, {"obs": obs, "actions": act, "valid_steps": valid})
    return att, action[0]


def test_probe_window_is_the_training_window():
    for cfg in (TINY, DTConfig(), DTConfig(n_layer=1, context_steps=7)):
        k = cfg.context_steps
        assert probe_steps(cfg.n_layer, k) == burn_in_steps(TrainDTConfig(model=cfg)) + k
    assert probe_steps(3, 60) == 179 + 60


def test_key_layout_by_hand():
    types, back = key_layout(2)  # keys of s_t: a_{t-2}, R_{t-1}, s_{t-1}, a_{t-1}, R_t, s_t
    assert types.tolist() == [2, 0, 1, 2, 0, 1] and back.tolist() == [2, 1, 1, 1, 0, 0]


@pytest.mark.parametrize("action_tokens", [True, False], ids=["action_tokens", "no_action_tokens"])
def test_probe_is_the_step_models_attention(tmp_path, monkeypatch, action_tokens):
    """Flown with the KV-cache step (what the FMU computes), every step from the first one on: the
    probe over the trajectory gives the s_t token's attention of that step, in every layer and head."""
    model = _model(DTConfig(**{**TINY.__dict__, "action_tokens": action_tokens}), seed=1)
    session = _probe(model, tmp_path)
    cfg, n = model.config, probe_steps(TINY.n_layer, TINY.context_steps)
    raw = _raw_inputs(40, seed=2)
    obs = torch.from_numpy(normalize(controller_features(raw), MEAN, STD))
    tap = _SoftmaxTap(monkeypatch)
    state, actions, maps = model.initial_state(), [], []
    with torch.no_grad():
        for t in range(len(raw)):
            a, state = model.step(obs[t : t + 1], state, TARGET_RTG)
            step_probs = tap.calls[-cfg.n_layer:]  # (1, H, 3 new tokens, C + 3) per layer
            maps.append(torch.stack([p[0, :, 2, 2:] for p in step_probs]).numpy())  # s_t over its W keys
            actions.append(a[0].numpy())
    actions = np.array(actions)
    for t in (0, 1, 5, n - 2, n - 1, n, 25, 39):  # opening windows (valid_steps < T) and full ones
        att, action = _run(session, window_inputs(raw, actions, t, n))
        assert att.shape == (cfg.n_layer, cfg.n_head, cfg.window_tokens)
        np.testing.assert_allclose(att, maps[t], atol=ATOL, err_msg=f"step {t}")
        np.testing.assert_allclose(action, actions[t], atol=ATOL)
        np.testing.assert_allclose(att.sum(axis=-1), 1.0, atol=1e-5)
    att0, _ = _run(session, window_inputs(raw, actions, 0, n))
    assert np.all(att0[..., :-2] == 0.0)  # the first step's s_0 sees only R_0 and itself
    assert np.all(att0[..., -2:].sum(axis=-1) > 0.999)


def test_probe_is_forwards_attention_over_the_same_window(tmp_path, monkeypatch):
    """Mid-flight window of T steps through DecisionTransformer.forward, probabilities tapped."""
    model = _model(TINY, seed=4)
    session = _probe(model, tmp_path)
    n, w = probe_steps(TINY.n_layer, TINY.context_steps), TINY.window_tokens
    raw = _raw_inputs(n, seed=5)
    actions = np.random.default_rng(6).uniform(-1, 1, (n, 4)).astype(np.float32)
    tap = _SoftmaxTap(monkeypatch)
    feats = torch.from_numpy(normalize(controller_features(raw), MEAN, STD))[None]
    with torch.no_grad():
        pred = model(torch.full((1, n, 1), TARGET_RTG), feats, torch.from_numpy(actions)[None])
    s_t = 3 * (n - 1) + 1
    # forward attends in chunks of q_len queries, each over q_len + w - 1 keys starting w - 1 tokens
    # before the chunk: s_t's keys s_t - w + 1 .. s_t sit at w consecutive entries from its place i
    q_len = min(3 * n, QUERY_CHUNK_TOKENS)
    chunk, i = divmod(s_t, q_len)
    ref = torch.stack([p[0, :, chunk, i, i : i + w] for p in tap.calls]).numpy()  # (L, H, W)
    att, action = _run(session, (raw, actions[:-1], np.array([n], np.int64)))
    np.testing.assert_allclose(att, ref, atol=ATOL)
    np.testing.assert_allclose(action, pred[0, -1].numpy(), atol=ATOL)


def test_rows_before_the_flight_are_ignored_even_if_nan(tmp_path):
    model = _model(TINY, seed=7)
    session = _probe(model, tmp_path)
    n = probe_steps(TINY.n_layer, TINY.context_steps)
    raw, actions = _raw_inputs(n, seed=8), np.zeros((n, 4), np.float32)
    obs, act, valid = window_inputs(raw, actions, 4, n)  # 5 steps flown
    att, action = _run(session, (obs, act, valid))
    obs[: n - 5], act[: n - 5] = np.nan, np.nan
    att_nan, action_nan = _run(session, (obs, act, valid))
    assert np.array_equal(att, att_nan) and np.array_equal(action, action_nan) and np.isfinite(att).all()


def test_train_dt_export_writes_the_probe(tmp_path):
    from dataclasses import asdict

    model = _model(TINY, seed=9)
    torch.save({"model": model.state_dict(), "model_args": asdict(TINY), "step": 3, "dataset_sha256": "ab" * 32,
                "config": {}, "target_rtg": TARGET_RTG, "obs_mean": MEAN, "obs_std": STD, "lyapunov": None},
               tmp_path / "checkpoint.pt")
    probe = tmp_path / "out" / "dt_attention.onnx"
    export(tmp_path, tmp_path / "out" / "dt.onnx", attention_onnx=probe)
    import onnx

    props = {p.key: p.value for p in onnx.load(str(probe)).metadata_props}
    assert props["kind"] == "ftdt.dt_attention" and props["window_steps"] == "12"
    assert '"training_step": 3' in props["provenance"]
