"""DT training pipeline at tiny size: RTG and Koopman targets by hand, Lyapunov properties,
checkpoint/resume, export into the ONNX step-model contract."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from training.collect import CollectConfig, collect  # noqa: E402
from training.dt import DTConfig  # noqa: E402
from training.lyapunov import LyapunovConfig, LyapunovNet, koopman_targets, laplace_average  # noqa: E402
from training.train_dt import TrainDTConfig, burn_in_steps, export, returns_to_go, train  # noqa: E402


def test_returns_to_go_is_the_mean_of_the_next_rewards():
    r = np.array([-1.0, -0.5, 0.0, -0.25, -0.75], dtype=np.float32)
    starts = np.array([0, 3, 5])
    rtg = returns_to_go(r, starts, horizon=2)
    np.testing.assert_allclose(rtg, [-0.75, -0.25, 0.0, -0.5, -0.75])


def test_laplace_average_by_hand():
    f = np.array([1.0, 2.0, 4.0])
    lam = np.log(2.0)  # weights 1, 1/2, 1/4
    out = laplace_average(f, lam, horizon=3)
    np.testing.assert_allclose(out[0], (1 + 1 + 1) / 1.75)
    np.testing.assert_allclose(out[1], (2 + 2) / 1.5)
    np.testing.assert_allclose(out[2], 4.0)
    s = np.zeros((4, 7), dtype=np.float32)
    assert np.all(koopman_targets(s, np.array([0, 4])) == 0.0)


def test_lyapunov_is_zero_at_origin_and_nonnegative():
    V = LyapunovNet()
    assert float(V(torch.zeros(1, 7))) == 0.0
    assert torch.all(V(torch.randn(256, 7) * 50) >= 0)


def test_burn_in_covers_the_receptive_field_of_the_cache():
    cfg = TrainDTConfig()
    assert burn_in_steps(cfg) == 179  # 3 layers x 179 tokens, 3 tokens per step


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("dtpipe")
    collect(CollectConfig(episodes=2, episode_steps=40, episodes_per_shard=2, seed=11), root / "ds", workers=1,
            progress=False)
    cfg = TrainDTConfig(steps=4, batch_size=4, warmup_steps=2, checkpoint_every=2, lyapunov_gamma=0.1,
                        model=DTConfig(d_model=32, n_layer=2, n_head=2, context_steps=5),
                        lyapunov=LyapunovConfig(steps=5, batch_size=32))
    return root, cfg


def test_tiny_pipeline_trains_resumes_and_exports(tiny):
    import onnxruntime as ort

    from fmu_controller import read_contract

    root, cfg = tiny
    res = train(root / "ds", root / "run", cfg, log=lambda *_: None)
    ck = torch.load(root / "run" / "checkpoint.pt", weights_only=False)
    assert ck["step"] == 4 and ck["dataset_sha256"] == res["dataset_sha256"]
    assert {"model", "optimizer", "model_args", "config", "obs_mean", "obs_std", "lyapunov"} <= set(ck)
    assert np.isfinite(res["loss_dt"]) and -1.0 <= res["target_rtg"] <= 0.0
    # resume with a larger budget continues from step 4
    res2 = train(root / "ds", root / "run", TrainDTConfig(**{**cfg.__dict__, "steps": 6}), log=lambda *_: None)
    assert torch.load(root / "run" / "checkpoint.pt", weights_only=False)["step"] == 6 and res2["step"] == 6
    # another configuration into the same folder is refused
    with pytest.raises(ValueError, match="another dataset or configuration"):
        train(root / "ds", root / "run", TrainDTConfig(**{**cfg.__dict__, "lr": 3e-4}), log=lambda *_: None)
    onnx_path = root / "dt.onnx"
    export(root / "run", onnx_path, root / "lyapunov.onnx")
    c = read_contract(onnx_path)
    assert len(c.obs) == 19 and len(c.action) == 4
    sess = ort.InferenceSession(str(onnx_path))
    state = np.zeros((1, c.state_size), dtype=np.float32)
    obs = np.array([[10000, 0.1, 300, 9990, 0.0, 298, 0.02, 0, 0, 0.02, 0, 0, 0, 299, 0, 6, 0, 0, 1]],
                   dtype=np.float32)
    for _ in range(3):
        action, state = sess.run(None, {"obs": obs, "state": state})
    assert np.all(np.isfinite(action)) and np.all(action[0, :3] >= -1) and 0 <= action[0, 3] <= 1
    v = ort.InferenceSession(str(root / "lyapunov.onnx")).run(None, {"s": np.zeros((1, 7), np.float32)})[0]
    assert abs(float(v.ravel()[0])) < 1e-6


def test_lyapunov_ablation_trains_without_the_term(tiny):
    """lyapunov_gamma 0 (train_dt_cpu1h_nolyap.yaml): no Lyapunov nets, the loss is the action loss
    alone, and the same seed gives other weights than with the term."""
    root, cfg = tiny
    with_term = train(root / "ds", root / "abl_with", cfg, log=lambda *_: None)
    without = train(root / "ds", root / "abl_without", TrainDTConfig(**{**cfg.__dict__, "lyapunov_gamma": 0.0}),
                    log=lambda *_: None)
    assert without["loss_lyapunov"] == 0.0 and with_term["loss_lyapunov"] > 0.0
    a = torch.load(root / "abl_with" / "checkpoint.pt", weights_only=False)
    b = torch.load(root / "abl_without" / "checkpoint.pt", weights_only=False)
    assert b["lyapunov"] is None and a["lyapunov"] is not None
    assert any(not torch.equal(a["model"][k], b["model"][k]) for k in a["model"])
    export(root / "abl_without", root / "dt_nolyap.onnx")  # exports without V
    assert (root / "dt_nolyap.onnx").stat().st_size > 0


def test_bf16_precision_trains_float32_weights_close_to_but_not_the_fp32_run(tiny):
    """precision bf16: the forward pass runs in bfloat16 under autocast (other weights than the fp32 run
    from the same seed, so it took effect), the weights, optimizer and exported step model stay float32
    and the losses finite and near the fp32 run's; resuming it with fp32 is another configuration; an
    unknown precision is refused by name."""
    import onnx

    root, cfg = tiny
    ref = train(root / "ds", root / "fp32", cfg, log=lambda *_: None)
    bf = train(root / "ds", root / "bf16", TrainDTConfig(**{**cfg.__dict__, "precision": "bf16"}), log=lambda *_: None)
    a = torch.load(root / "fp32" / "checkpoint.pt", weights_only=False)
    b = torch.load(root / "bf16" / "checkpoint.pt", weights_only=False)
    assert b["config"]["precision"] == "bf16" and all(v.dtype == torch.float32 for v in b["model"].values()
                                                     if v.is_floating_point())
    assert any(not torch.equal(a["model"][k], b["model"][k]) for k in a["model"])
    assert np.isfinite(bf["loss_dt"]) and abs(bf["loss_dt"] - ref["loss_dt"]) < 0.1 * ref["loss_dt"] + 1e-3
    export(root / "bf16", root / "dt_bf16.onnx")
    init = onnx.load(str(root / "dt_bf16.onnx")).graph.initializer
    assert not any(t.data_type in (onnx.TensorProto.BFLOAT16, onnx.TensorProto.FLOAT16) for t in init)
    assert all(t.data_type == onnx.TensorProto.FLOAT for t in init if np.prod(t.dims) >= 32 * 32)  # the weights
    with pytest.raises(ValueError, match="another dataset or configuration"):
        train(root / "ds", root / "bf16", TrainDTConfig(**{**cfg.__dict__, "steps": 6}), log=lambda *_: None)
    with pytest.raises(ValueError, match="precision: 'fp16' is not one of fp32, bf16"):
        TrainDTConfig(precision="fp16")


def test_self_history_trains_on_histories_that_carry_the_networks_own_errors(tiny, monkeypatch):
    """self_history: the chosen windows' command history becomes clip(recorded + the network's own one-step
    error) before the pass that learns (other weights than the recorded history's from the same seed); a
    share of 0 draws nothing and trains as before; out of [0, 1] is refused by name."""
    import training.train_dt as td

    root, cfg = tiny
    seen = []
    real = td.DecisionTransformer.forward

    def spy(self, rtg, obs, act, *a, **k):
        seen.append(act.detach().clone())
        return real(self, rtg, obs, act, *a, **k)

    monkeypatch.setattr(td.DecisionTransformer, "forward", spy)
    train(root / "ds", root / "own", TrainDTConfig(**{**cfg.__dict__, "self_history": 1.0, "steps": 1}),
          log=lambda *_: None)
    # per step: the no-gradient pass on the recorded history, then the learning pass on the modified one
    recorded, modified = seen[0], seen[1]
    assert recorded.shape == modified.shape and not torch.equal(recorded, modified)
    assert float((modified - recorded).abs().max()) < 2.0
    assert torch.all(modified[..., :3].abs() <= 1.0) and torch.all((modified[..., 3] >= 0) & (modified[..., 3] <= 1))
    monkeypatch.setattr(td.DecisionTransformer, "forward", real)
    base = train(root / "ds", root / "own0", TrainDTConfig(**{**cfg.__dict__, "self_history": 0.0}),
                 log=lambda *_: None)
    ref = train(root / "ds", root / "own_ref", cfg, log=lambda *_: None)
    assert base["loss_dt"] == ref["loss_dt"]
    a = torch.load(root / "own0" / "checkpoint.pt", weights_only=False)["model"]
    b = torch.load(root / "own_ref" / "checkpoint.pt", weights_only=False)["model"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    with pytest.raises(ValueError, match=r"self_history: 1.5 is not in \[0, 1\]"):
        TrainDTConfig(self_history=1.5)


def test_history_dropout_drops_command_tokens_in_training_only(tiny, monkeypatch):
    """history_dropout: the learning pass gets a (B, T) mask that drops about that share of the command
    tokens, whose embedding is then the a-token's type embedding alone (the command does not matter
    there); the step model is untouched; 0 draws nothing and trains as before; out of [0, 1) is refused."""
    import training.train_dt as td
    from training.dt import DecisionTransformer, DTConfig

    root, cfg = tiny
    masks = []
    real = td.DecisionTransformer.forward

    def spy(self, rtg, obs, act, *a, **k):
        masks.append(k.get("action_keep"))
        return real(self, rtg, obs, act, *a, **k)

    monkeypatch.setattr(td.DecisionTransformer, "forward", spy)
    train(root / "ds", root / "drop", TrainDTConfig(**{**cfg.__dict__, "history_dropout": 0.5, "steps": 2}),
          log=lambda *_: None)
    keep = [m for m in masks if m is not None]
    assert keep and keep[0].dtype == torch.bool and keep[0].dim() == 2
    assert 0.35 < float(torch.cat([m.reshape(-1) for m in keep]).float().mean()) < 0.65
    monkeypatch.setattr(td.DecisionTransformer, "forward", real)
    # a dropped token's command does not reach the prediction; a kept one does
    torch.manual_seed(0)
    net = DecisionTransformer(DTConfig(d_model=32, n_layer=1, n_head=2, context_steps=4)).eval()
    rtg, obs = torch.zeros(1, 4, 1), torch.randn(1, 4, 17)
    act = torch.rand(1, 4, 4) * 0.5
    other = act.clone()
    other[:, 1] += 0.3
    drop = torch.tensor([[True, False, True, True]])
    with torch.no_grad():
        assert torch.allclose(net(rtg, obs, act, action_keep=drop), net(rtg, obs, other, action_keep=drop))
        assert not torch.allclose(net(rtg, obs, act), net(rtg, obs, other))
        assert torch.equal(net(rtg, obs, act, action_keep=torch.ones(1, 4, dtype=torch.bool)), net(rtg, obs, act))
    base = train(root / "ds", root / "drop0", TrainDTConfig(**{**cfg.__dict__, "history_dropout": 0.0}),
                 log=lambda *_: None)
    ref = train(root / "ds", root / "drop_ref", cfg, log=lambda *_: None)
    assert base["loss_dt"] == ref["loss_dt"]
    for bad in (1.0, -0.1):
        with pytest.raises(ValueError, match=r"history_dropout: .* is not in \[0, 1\)"):
            TrainDTConfig(history_dropout=bad)


def test_decrease_hinge_with_the_label_reference_pulls_nothing_at_the_label():
    """lyapunov_reference: none is the paper's hinge, which stays active where no command decreases V
    (its gradient pulls the command off the label); label asks no more than the label reaches: zero, with
    zero gradient, at the label there, and the paper's hinge where the label decreases V by the margin."""
    from training.train_dt import decrease_hinge

    def V(s):  # a quadratic V and a one-step model in which the first command shrinks the state
        return (s * s).sum(-1)

    def g(s, a):
        return s * (1.0 - a[..., :1])

    torch.manual_seed(0)
    s0 = torch.randn(64, 7)
    label = torch.rand(64, 4) * 0.2 - 0.1
    label[::2, 0] = 0.5  # every other row the label halves the state: it decreases V by far more than the margin
    margin = 1e-3
    action = label.clone().requires_grad_(True)
    paper = decrease_hinge(V, g, s0, action, label, margin)
    np.testing.assert_allclose(paper.detach().numpy(), torch.relu(V(g(s0, label)) - V(s0) + margin).detach().numpy())
    ours = decrease_hinge(V, g, s0, action, label, margin, "label")
    cannot = (V(g(s0, label)) > V(s0) - margin).detach()  # rows where the label itself does not decrease V
    assert cannot.any() and (~cannot).any()
    assert torch.all(ours[cannot] == 0.0) and torch.all(paper[cannot] > 0.0)
    off = label.clone()
    off[:, 0] = 0.0  # a command that leaves the state where it is: V does not decrease
    paper_off, ours_off = (decrease_hinge(V, g, s0, off, label, margin, r) for r in ("none", "label"))
    assert torch.all(paper_off[~cannot] > 0.0)  # where the label decreases V, both ask for the decrease
    torch.testing.assert_close(ours_off[~cannot], paper_off[~cannot])
    ours.sum().backward()
    assert torch.all(action.grad[cannot] == 0.0)


def test_an_unknown_lyapunov_reference_is_refused_by_name(tiny):
    from training.dataset import load_dataset
    from training.train_dt import prepare

    root, cfg = tiny
    with pytest.raises(ValueError, match="lyapunov_reference 'target' is not one of none, label"):
        prepare(load_dataset(root / "ds"), TrainDTConfig(**{**cfg.__dict__, "lyapunov_reference": "target"}))
