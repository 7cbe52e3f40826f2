"""The shared optimisation loop: learning-rate curves by hand, the weight average by hand, and a
DT run whose export flies the averaged weights and resumes them."""

from __future__ import annotations

import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from training.loop import WeightAverage, learning_rate, optimize  # noqa: E402


def test_constant_schedule_is_the_warm_up_then_the_rate():
    rates = [learning_rate(s, lr=1.0, warmup_steps=4, steps=10) for s in range(10)]
    np.testing.assert_allclose(rates, [0.25, 0.5, 0.75, 1, 1, 1, 1, 1, 1, 1])
    assert learning_rate(0, lr=2.0, warmup_steps=0, steps=5) == 2.0


def test_cosine_schedule_decays_to_the_floor_at_the_last_step():
    lr, steps, warm = 3e-4, 102, 2
    rates = [learning_rate(s, lr=lr, warmup_steps=warm, steps=steps, schedule="cosine", min_ratio=0.1)
             for s in range(steps)]
    assert rates[0] == pytest.approx(lr * 0.5 * 1.0)  # warm-up half way, decay not started
    assert rates[warm] == pytest.approx(lr)
    assert rates[-1] == pytest.approx(0.1 * lr)
    mid = warm + (steps - 1 - warm) // 2
    assert rates[mid] == pytest.approx(lr * (0.1 + 0.9 * 0.5 * (1 + math.cos(math.pi * 0.5))), rel=0.02)
    assert all(a >= b for a, b in zip(rates[warm:], rates[warm + 1:], strict=False))
    with pytest.raises(ValueError, match="lr_schedule 'linear'"):
        learning_rate(0, lr=lr, warmup_steps=0, steps=10, schedule="linear")


def test_weight_average_by_hand():
    model = torch.nn.Linear(1, 1, bias=False)
    with torch.no_grad():
        model.weight.fill_(0.0)
    avg = WeightAverage(model, decay=0.5)
    for value in (1.0, 1.0, 1.0):
        with torch.no_grad():
            model.weight.fill_(value)
        avg.update(model)
    # decays min(0.5, (1+n)/(10+n)): 0.1, 2/11, 3/12
    expect = 0.0
    for n in range(3):
        d = min(0.5, (1 + n) / (10 + n))
        expect = d * expect + (1 - d)
    assert float(avg.state["weight"]) == pytest.approx(expect)
    assert avg.updates == 3
    with pytest.raises(ValueError, match="ema_decay 1.0"):
        WeightAverage(model, decay=1.0)


def test_optimize_updates_the_average_once_per_step():
    model = torch.nn.Linear(2, 1)
    opt = torch.optim.SGD(model.parameters(), lr=0.1)
    avg = WeightAverage(model, decay=0.9)
    x, y = torch.randn(8, 2), torch.randn(8, 1)

    def loss_fn():
        return torch.mean((model(x) - y) ** 2), {}

    optimize(model, opt, lr=0.1, warmup_steps=0, start=0, steps=5, checkpoint_every=100, loss_fn=loss_fn,
             save=lambda step: None, log=lambda msg: None, schedule="cosine", average=avg)
    assert avg.updates == 5
    assert not torch.equal(avg.state["weight"], model.weight.detach())  # it lags the raw weights


def test_dt_run_with_an_average_exports_and_resumes_it(tmp_path):
    import onnx
    from onnx import numpy_helper

    from training.collect import CollectConfig, collect
    from training.dt import DTConfig
    from training.lyapunov import LyapunovConfig
    from training.train_dt import TrainDTConfig, export, policy_weights, train

    collect(CollectConfig(episodes=2, episode_steps=40, episodes_per_shard=2, seed=11), tmp_path / "ds", workers=1,
            progress=False)
    cfg = TrainDTConfig(steps=4, batch_size=4, warmup_steps=1, checkpoint_every=2, lyapunov_gamma=0.0,
                        model=DTConfig(d_model=32, n_layer=2, n_head=2, context_steps=5),
                        lyapunov=LyapunovConfig(steps=5, batch_size=32), lr=1e-2, lr_schedule="cosine",
                        ema_decay=0.9)
    train(tmp_path / "ds", tmp_path / "run", cfg, log=lambda *_: None)
    ck = torch.load(tmp_path / "run" / "checkpoint.pt", weights_only=False)
    assert ck["ema"]["updates"] == 4
    assert policy_weights(ck) is ck["ema"]["state"]
    assert any(not torch.equal(ck["ema"]["state"][k], ck["model"][k]) for k in ck["model"])
    # the exported graph carries the averaged head, not the raw one
    export(tmp_path / "run", tmp_path / "dt.onnx")
    inits = [numpy_helper.to_array(t) for t in onnx.load(str(tmp_path / "dt.onnx")).graph.initializer]
    head_ema, head_raw = ck["ema"]["state"]["head.bias"].numpy(), ck["model"]["head.bias"].numpy()
    assert any(a.shape == head_ema.shape and np.allclose(a, head_ema) for a in inits)
    assert not any(a.shape == head_raw.shape and np.allclose(a, head_raw) for a in inits)
    # a resumed run continues the same average
    train(tmp_path / "ds", tmp_path / "run", TrainDTConfig(**{**cfg.__dict__, "steps": 6}), log=lambda *_: None)
    assert torch.load(tmp_path / "run" / "checkpoint.pt", weights_only=False)["ema"]["updates"] == 6


def test_a_checkpoint_from_before_a_config_key_resumes_at_its_default(tmp_path):
    from training.checkpoint import load_for_resume, save_checkpoint

    path = tmp_path / "checkpoint.pt"
    save_checkpoint({"dataset_sha256": "abc", "config": {"lr": 1e-3}, "step": 3}, path)
    defaults = {"lr": 1e-4, "ema_decay": 0.0}
    assert load_for_resume(path, "cpu", "abc", {"lr": 1e-3, "ema_decay": 0.0}, defaults=defaults)["step"] == 3
    with pytest.raises(ValueError, match="another dataset or configuration"):
        load_for_resume(path, "cpu", "abc", {"lr": 1e-3, "ema_decay": 0.99}, defaults=defaults)
    with pytest.raises(ValueError, match="another dataset or configuration"):
        load_for_resume(path, "cpu", "abc", {"lr": 1e-3, "ema_decay": 0.0})  # no defaults given: strict
