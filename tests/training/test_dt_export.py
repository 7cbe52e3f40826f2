"""DT step form and ONNX export: full-sequence forward == torch step == onnxruntime, past the window."""

from __future__ import annotations

import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import onnxruntime as ort  # noqa: E402

from fmu_controller import read_contract  # noqa: E402
from plant.signals import ACTION_NAMES, CONTROLLER_INPUT_NAMES  # noqa: E402
from training.dt import DecisionTransformer, DTConfig, banded_forward_reference  # noqa: E402
from training.dt_graph import DTGraphInputs, dt_window_onnx  # noqa: E402
from training.export import export_dt_step_model  # noqa: E402
from training.onnx_graph import controller_features, normalize  # noqa: E402

ATOL = 1e-5
TARGET_RTG = 0.7
torch.set_num_threads(1)


def _raw_inputs(n_steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    raw = rng.standard_normal((n_steps, 19)).astype(np.float32)
    raw[:, [0, 3]] = 3000 + 100 * raw[:, [0, 3]]  # altitudes
    raw[:, [1, 4]] = np.pi * np.tanh(raw[:, [1, 4]])  # headings, errors cross the +-pi seam
    return raw


MEAN = np.r_[0, 0, 0, 3000, np.zeros(13)].astype(np.float32)
STD = np.r_[140, 1.5, 1.4, 100, np.ones(13)].astype(np.float32)


def _model(cfg: DTConfig, seed: int = 0) -> DecisionTransformer:
    torch.manual_seed(seed)
    model = DecisionTransformer(cfg).eval()
    with torch.no_grad():  # non-trivial biases and norms, so no term is accidentally zero
        for p in model.parameters():
            p.add_(0.05 * torch.randn_like(p))
    return model


def _rollout_step(model, obs_norm: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Run `step` over obs_norm (T, 17); returns actions (T, 4) and the final state."""
    state = model.initial_state()
    actions = []
    with torch.no_grad():
        for t in range(obs_norm.shape[0]):
            a, state = model.step(obs_norm[t : t + 1], state, TARGET_RTG)
            actions.append(a[0])
    return torch.stack(actions), state


@pytest.fixture(scope="module")
def paper_model():
    return _model(DTConfig())


def test_paper_size(paper_model):
    cfg = paper_model.config
    assert (cfg.n_layer, cfg.n_head, cfg.d_model, cfg.context_steps, cfg.window_tokens) == (3, 4, 128, 60, 180)
    assert 550_000 < paper_model.num_parameters() < 650_000
    assert paper_model.state_size == 4 + 1 + 2 * 3 * 179 * 128


@pytest.mark.parametrize("cfg", [DTConfig(), DTConfig(d_model=32, n_layer=2, context_steps=4)], ids=["paper", "tiny"])
def test_step_equals_banded_full_sequence_forward(cfg):
    """200 steps, far past the window: the KV-cache step form is the banded full-sequence forward."""
    model = _model(cfg, seed=1)
    obs = torch.from_numpy(normalize(controller_features(_raw_inputs(200, seed=2)), MEAN, STD))
    step_actions, state = _rollout_step(model, obs)
    with torch.no_grad():
        full = banded_forward_reference(model, obs[None], step_actions[None], TARGET_RTG)[0]
    assert float((full - step_actions).abs().max()) <= ATOL
    assert float(state[0, 4]) == model.config.window_tokens - 1  # the count saturated
    assert torch.isfinite(state).all()


def test_band_limits_what_a_prediction_sees():
    """Each layer looks back at most W - 1 tokens, so a prediction depends on no input more than
    n_layer * (W - 1) tokens back: finite memory, which the per-layer key/value cache holds exactly."""
    model = _model(DTConfig(d_model=32, n_layer=2, context_steps=4), seed=3)
    cfg = model.config
    n = 40
    obs, acts = torch.randn(1, n, 17), torch.rand(1, n, 4)
    rtg = torch.full((1, n, 1), TARGET_RTG)
    s_last = 3 * (n - 1) + 1  # token position of s_{n-1}
    reach = cfg.n_layer * (cfg.window_tokens - 1)
    with torch.no_grad():
        base = model(rtg, obs, acts)[0, -1]
        for step in range(n):
            changed = obs.clone()
            changed[0, step] += 5.0
            same = torch.equal(model(rtg, changed, acts)[0, -1], base)
            assert same == (s_last - (3 * step + 1) > reach), step


def test_actions_are_normalized_commands(paper_model):
    with torch.no_grad():
        a = paper_model.squash(torch.tensor([[-50.0, 0.0, 50.0, -50.0], [1.0, 2.0, 3.0, 50.0]]))
    assert torch.all(a[:, :3].abs() <= 1) and torch.all((a[:, 3] >= 0) & (a[:, 3] <= 1))
    assert a[0, 3] == 0.0 and a[1, 3] == 1.0


def test_features_of_raw_inputs():
    raw = np.zeros((3, 19), np.float32)
    raw[:, 0], raw[:, 3] = 1000.0, 900.0  # e_h = 100
    raw[:, 2], raw[:, 5] = 150.0, 140.0  # e_vt = 10
    raw[0, 1], raw[0, 4] = 3.0, -3.0  # 6 rad -> 6 - 2 pi
    raw[1, 1], raw[1, 4] = -3.0, 3.0  # -6 rad -> 2 pi - 6
    raw[2, 1], raw[2, 4] = 0.0, -math.pi  # exactly pi -> -pi: the interval is [-pi, pi)
    raw[:, 6:19] = np.arange(13)
    f = controller_features(raw)
    assert f.shape == (3, 17)
    np.testing.assert_allclose(f[:, 0], 100.0)
    np.testing.assert_allclose(f[:, 2], 10.0)
    np.testing.assert_allclose(f[:, 3], 900.0)
    np.testing.assert_allclose(f[:, 1], [6 - 2 * math.pi, 2 * math.pi - 6, -math.pi], atol=1e-6)
    np.testing.assert_array_equal(f[:, 4:], np.tile(np.arange(13, dtype=np.float32), (3, 1)))


def test_exported_onnx_equals_torch_step_and_full_forward(paper_model, tmp_path):
    inputs = DTGraphInputs.from_module(paper_model, MEAN, STD, TARGET_RTG, {"run": "test", "dataset_sha256": "0" * 64})
    path = export_dt_step_model(paper_model, tmp_path / "dt.onnx", inputs)
    contract = read_contract(path)
    assert [s.name for s in contract.obs] == list(CONTROLLER_INPUT_NAMES)
    assert [s.name for s in contract.action] == list(ACTION_NAMES)
    assert contract.controller_id == "dt" and contract.sample_period_s == pytest.approx(0.1)
    assert contract.provenance["target_rtg"] == pytest.approx(TARGET_RTG)
    assert contract.state_size == paper_model.state_size

    raw = _raw_inputs(200, seed=4)
    obs = torch.from_numpy(normalize(controller_features(raw), MEAN, STD))
    step_actions, _ = _rollout_step(paper_model, obs)
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    state = np.zeros((1, contract.state_size), np.float32)
    onnx_actions = []
    for t in range(200):
        a, state = session.run(None, {"obs": raw[t : t + 1], "state": state})
        onnx_actions.append(a[0])
    onnx_actions = np.array(onnx_actions)
    assert np.max(np.abs(onnx_actions - step_actions.numpy())) <= ATOL
    with torch.no_grad():
        full = banded_forward_reference(paper_model, obs[None], torch.from_numpy(onnx_actions)[None], TARGET_RTG)[0]
    assert np.max(np.abs(onnx_actions - full.numpy())) <= ATOL


def test_window_form_equals_one_layer_step_form_once_the_cache_is_full(tmp_path):
    """The benchmark's re-run-the-window reference computes the same network: for one layer, exactly
    what the cached step form computes once its cache is full."""
    model = _model(DTConfig(d_model=32, n_layer=1, context_steps=5), seed=5)
    k = model.config.context_steps
    weights = {n: v.detach().numpy() for n, v in model.state_dict().items()}
    window = dt_window_onnx(weights, n_head=4, context_steps=k, target_rtg=TARGET_RTG)
    session = ort.InferenceSession(window.SerializeToString(), providers=["CPUExecutionProvider"])
    obs = torch.from_numpy(normalize(controller_features(_raw_inputs(40, seed=6)), MEAN, STD))
    actions, _ = _rollout_step(model, obs)
    prev = torch.cat([torch.zeros(1, 4), actions[:-1]])  # a_{t-1}
    for t in range(k, 40):
        (a,) = session.run(
            None, {"obs_norm": obs[t - k + 1 : t + 1].numpy(), "actions": prev[t - k + 1 : t + 1].numpy()}
        )
        np.testing.assert_allclose(a[0], actions[t].numpy(), atol=ATOL, rtol=0)


def _dense_banded_attention(attn, q, k, v, w: int, slopes: torch.Tensor) -> torch.Tensor:
    """The whole-sequence form of the banded attention: every query against every key, masked."""
    n = q.shape[2]
    pos = torch.arange(n)
    dist = pos[:, None] - pos[None, :]
    allowed = ((dist >= 0) & (dist < w))[None, None]
    return attn.attend(q, k, v, allowed, -slopes[:, None, None] * dist[None].float())


@pytest.mark.parametrize("n_tokens", [15, 60, 180, 181, 717])
def test_chunked_banded_attention_equals_the_dense_masked_form(paper_model, n_tokens):
    """The training forward's chunked attention is the dense masked attention, values and gradients,
    at lengths below one chunk, at chunk and window boundaries and at the training window (239 steps)."""
    attn, w = paper_model.blocks[0].attn, paper_model.config.window_tokens
    q_len = min(n_tokens, 60)
    bias = paper_model._chunk_bias(q_len, w, "cpu")
    g = torch.Generator().manual_seed(n_tokens)
    q, k, v = (torch.randn(2, 4, n_tokens, 32, generator=g, requires_grad=True) for _ in range(3))
    chunked = attn.attend_banded(q, k, v, w, q_len, bias)
    dense = _dense_banded_attention(attn, q, k, v, w, paper_model.slopes)
    np.testing.assert_allclose(chunked.detach().numpy(), dense.detach().numpy(), atol=ATOL)
    weights = torch.randn(chunked.shape, generator=g)
    grads_c = torch.autograd.grad((chunked * weights).sum(), (q, k, v))
    grads_d = torch.autograd.grad((dense * weights).sum(), (q, k, v))
    for a, b in zip(grads_c, grads_d, strict=True):
        np.testing.assert_allclose(a.numpy(), b.numpy(), atol=ATOL)


def test_command_margin_reaches_the_stops_and_flies_clipped(tmp_path):
    """With a command margin the squash passes the stops (a label at a stop is a finite
    pre-activation with a gradient that does not vanish), the flown command is clipped, and the ONNX
    step model (action and the a_{t-1} kept in its state) equals the torch step over a flight that
    saturates; the plain squash is the margin-0 case of the same function."""
    z = torch.tensor([[-3.0, 0.0, 3.0, 3.0], [0.5, -0.5, 1.0, -3.0]])
    plain = DecisionTransformer(DTConfig(d_model=32, n_layer=1, context_steps=3))
    stretched = DecisionTransformer(DTConfig(d_model=32, n_layer=1, context_steps=3, command_margin=0.1))
    free = stretched.squash(z, clip=False)
    assert float(free[0, 2]) > 1.0 and float(free[0, 3]) > 1.0 and float(free[1, 3]) < 0.0
    flown = stretched.squash(z)
    assert torch.equal(flown[0, 2:], torch.ones(2)) and float(flown[1, 3]) == 0.0
    torch.testing.assert_close(flown[1, :3], 1.1 * torch.tanh(z[1, :3]))
    torch.testing.assert_close(plain.squash(z), plain.squash(z, clip=False))
    # a label at full throttle: the stretched squash reaches it at z = atanh(1 / 1.1) = 1.52; at 0.94
    # (where the plain-squash DT stopped) its gradient towards the label is 1.76x the plain squash's
    target = torch.tensor(float(np.arctanh(1 / 1.1)))
    torch.testing.assert_close(stretched.squash(torch.stack([target] * 4)[None], clip=False)[0, 3], torch.tensor(1.0))
    grads = []
    for net, tanh_at in ((stretched, 0.88 / 1.1), (plain, 0.88)):
        zt = torch.full((1, 4), float(np.arctanh(tanh_at)), requires_grad=True)
        thr = net.squash(zt, clip=False)[0, 3]
        torch.testing.assert_close(thr.detach(), torch.tensor(0.94))
        (thr - 1.0).pow(2).backward()
        grads.append(float(zt.grad[0, 3]))
    assert grads[0] < grads[1] < 0 and grads[0] / grads[1] == pytest.approx(1.1 * 0.36 / (1 - 0.88**2), rel=1e-3)

    model = _model(DTConfig(d_model=32, n_layer=2, context_steps=4, command_margin=0.1), seed=7)
    with torch.no_grad():
        model.head.bias.copy_(torch.tensor([3.0, -3.0, 0.0, 3.0]))  # surfaces and throttle at their stops
    inputs = DTGraphInputs.from_module(model, MEAN, STD, TARGET_RTG, {"run": "test"})
    path = export_dt_step_model(model, tmp_path / "dt_margin.onnx", inputs)
    raw = _raw_inputs(40, seed=8)
    obs = torch.from_numpy(normalize(controller_features(raw), MEAN, STD))
    step_actions, t_state = _rollout_step(model, obs)
    assert float(step_actions[:, 0].max()) == 1.0 and float(step_actions[:, 3].max()) == 1.0
    assert float(step_actions[:, 1].min()) == -1.0 and float(step_actions.abs().max()) <= 1.0
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    state = np.zeros((1, model.state_size), np.float32)
    for t in range(40):
        a, state = session.run(None, {"obs": raw[t : t + 1], "state": state})
        assert np.max(np.abs(a[0] - step_actions[t].numpy())) <= ATOL
    np.testing.assert_allclose(state[0, :4], t_state[0, :4].numpy(), atol=ATOL)
    assert np.max(np.abs(state[0, :4])) <= 1.0


def test_fine_error_features_widen_exactly_and_export(tmp_path):
    """The fine error features (DTConfig.fine_errors) are tanh(e / c) of the raw tracking errors; a
    student widened to them from one without starts as the same function; the ONNX step model equals
    the torch step and the full forward with them; bad scales are refused by name."""
    scales = (20.0, 0.035, 4.0)
    plain = _model(DTConfig(d_model=32, n_layer=2, context_steps=4), seed=3)
    fine = DecisionTransformer(DTConfig(d_model=32, n_layer=2, context_steps=4, fine_errors=scales)).eval()
    fine.set_normalization(MEAN, STD)
    fine.load_state_dict(fine.widen(plain.state_dict()))
    raw = _raw_inputs(30, seed=9)
    feats = controller_features(raw)
    obs = torch.from_numpy(normalize(feats, MEAN, STD))
    x = fine.fine_scale * obs[:, :3] + fine.fine_offset
    np.testing.assert_allclose(torch.tanh(x).numpy(), np.tanh(feats[:, :3] / np.array(scales)), atol=1e-5)
    a_plain, _ = _rollout_step(plain, obs)
    a_fine, _ = _rollout_step(fine, obs)
    # the same function: equal up to the float rounding of a matrix product with three more (zero)
    # columns, whose blocking differs between CPUs (bit-equal with AVX-512, 3e-7 apart with AVX2)
    torch.testing.assert_close(a_fine, a_plain, atol=2e-6, rtol=0)
    with torch.no_grad():  # now let the new columns matter
        fine.embed_obs.weight[:, 17:].copy_(torch.randn(32, 3))
    a_fine, _ = _rollout_step(fine, obs)
    assert float((a_fine - a_plain).abs().max()) > 1e-3
    inputs = DTGraphInputs.from_module(fine, MEAN, STD, TARGET_RTG, {"run": "test"})
    path = export_dt_step_model(fine, tmp_path / "dt_fine.onnx", inputs)
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    state = np.zeros((1, fine.state_size), np.float32)
    onnx_actions = []
    for t in range(len(raw)):
        a, state = session.run(None, {"obs": raw[t : t + 1], "state": state})
        onnx_actions.append(a[0])
    onnx_actions = np.array(onnx_actions)
    assert np.max(np.abs(onnx_actions - a_fine.numpy())) <= ATOL
    with torch.no_grad():
        full = banded_forward_reference(fine, obs[None], torch.from_numpy(onnx_actions)[None], TARGET_RTG)[0]
    assert np.max(np.abs(onnx_actions - full.numpy())) <= ATOL
    from training.attention import export_dt_attention_onnx  # its own check: the probe's action == forward's

    assert export_dt_attention_onnx(fine, tmp_path / "dt_fine_attention.onnx", inputs).is_file()
    for bad in ((20.0, 0.035), (20.0, -1.0, 4.0), (20.0, float("nan"), 4.0)):
        with pytest.raises(ValueError, match="fine_errors"):
            DTConfig(fine_errors=bad)
