"""LSTM / TCN / MLP students: step form == full-sequence forward, ONNX == torch step, the TCN's
receptive field, tiny train / checkpoint / resume / export per kind, and one student FMU in flight."""

from __future__ import annotations

import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import onnxruntime as ort  # noqa: E402

from fmu_controller import build_fmu, read_contract  # noqa: E402
from plant.signals import ACTION_NAMES, CONTROLLER_INPUT_NAMES  # noqa: E402
from training.collect import CollectConfig, collect  # noqa: E402
from training.dt import DecisionTransformer, DTConfig  # noqa: E402
from training.export_students import export_student_step_model, raw_inputs_for  # noqa: E402
from training.lstm import LSTMConfig, LSTMStudent  # noqa: E402
from training.mlp import MLPConfig, MLPStudent, squash_commands  # noqa: E402
from training.onnx_graph import controller_features, normalize  # noqa: E402
from training.tcn import TCNConfig, TCNStudent  # noqa: E402
from training.train_student import (  # noqa: E402
    TrainStudentConfig,
    burn_in_steps,
    export,
    previous_actions,
    train,
)

ATOL = 1e-5
torch.set_num_threads(1)

MEAN = np.r_[0, 0, 0, 3000, np.zeros(13)].astype(np.float32)
STD = np.r_[140, 1.5, 1.4, 100, np.ones(13)].astype(np.float32)
PAPER = {"lstm": (LSTMStudent, LSTMConfig()), "tcn": (TCNStudent, TCNConfig()), "mlp": (MLPStudent, MLPConfig())}
TINY = {"lstm": LSTMConfig(hidden=16, n_layer=2), "tcn": TCNConfig(channels=16, n_layer=3, kernel_size=2),
        "mlp": MLPConfig(hidden=32, n_layer=2)}
KINDS = sorted(PAPER)


def _model(kind: str, seed: int = 0):
    cls, cfg = PAPER[kind]
    torch.manual_seed(seed)
    model = cls(cfg).eval()
    with torch.no_grad():  # non-trivial biases, so no term is accidentally zero
        for p in model.parameters():
            p.add_(0.05 * torch.randn_like(p))
    return model


def _raw_inputs(n_steps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.concatenate([raw_inputs_for(MEAN, STD, rng) for _ in range(n_steps)])


def _rollout_step(model, obs_norm: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Run `step` over obs_norm (T, 17) from the initial state; returns actions (T, 4) and the final state."""
    state = model.initial_state()
    actions = []
    with torch.no_grad():
        for t in range(obs_norm.shape[0]):
            a, state = model.step(obs_norm[t : t + 1], state)
            actions.append(a[0])
    return torch.stack(actions), state


def _prev(actions: torch.Tensor) -> torch.Tensor:
    return torch.cat([torch.zeros(1, 4), actions[:-1]])  # a_{t-1}, zeros at the start


@pytest.mark.parametrize("kind", KINDS)
def test_paper_sizes(kind):
    model = _model(kind)
    assert 550_000 < model.num_parameters() < 650_000  # the DT's 0.6M
    assert model.state_size >= 4 and model.initial_state().shape == (1, model.state_size)


def test_tcn_receptive_field_by_hand():
    cfg = TCNConfig()
    assert (cfg.kernel_size, cfg.dilations) == (3, (1, 2, 4, 8, 16))
    assert cfg.receptive_field_steps == 1 + 2 * (1 + 2 + 4 + 8 + 16) == 63
    assert cfg.state_size == 4 + 62 * cfg.channels
    assert burn_in_steps(TrainStudentConfig(kind="tcn")) == 62
    assert burn_in_steps(TrainStudentConfig(kind="lstm")) == 60 and burn_in_steps(TrainStudentConfig(kind="mlp")) == 0


@pytest.mark.parametrize("kind", KINDS)
def test_step_equals_full_sequence_forward(kind):
    """150 steps, past the TCN's 63-step receptive field: the step form is the full-sequence forward."""
    model = _model(kind, seed=1)
    obs = torch.from_numpy(normalize(controller_features(_raw_inputs(150, seed=2)), MEAN, STD))
    step_actions, state = _rollout_step(model, obs)
    with torch.no_grad():
        full = model(obs[None], _prev(step_actions)[None])[0]
    assert float((full - step_actions).abs().max()) <= ATOL
    assert torch.isfinite(state).all() and torch.equal(state[0, :4], step_actions[-1])


def test_tcn_sees_exactly_its_receptive_field():
    """a_t depends on x_{t-R+1} .. x_t and on nothing older: finite memory, which the buffers hold exactly."""
    torch.manual_seed(3)
    model = TCNStudent(TINY["tcn"]).eval()
    r, n = model.config.receptive_field_steps, 30
    obs, prev = torch.randn(1, n, 17), torch.rand(1, n, 4)
    with torch.no_grad():
        base = model(obs, prev)[0, -1]
        for t in range(n):
            changed = obs.clone()
            changed[0, t] += 5.0
            assert torch.equal(model(changed, prev)[0, -1], base) == (n - 1 - t >= r), t


def test_squash_is_the_dts():
    z = torch.tensor([[-50.0, 0.0, 50.0, -50.0], [1.0, 2.0, 3.0, 50.0]])
    with torch.no_grad():
        assert torch.equal(squash_commands(z), DecisionTransformer(DTConfig(d_model=32, n_layer=1)).squash(z))


def test_previous_actions_by_hand():
    executed = np.arange(1, 6, dtype=np.float32)[:, None].repeat(4, axis=1)  # rows 1..5
    prev = previous_actions(executed, np.array([0, 3, 5]))
    np.testing.assert_array_equal(prev[:, 0], [0, 1, 2, 0, 4])


@pytest.mark.parametrize("kind", KINDS)
def test_exported_onnx_equals_torch_step(kind, tmp_path):
    model = _model(kind, seed=4)
    path = export_student_step_model(model, tmp_path / f"{kind}.onnx", MEAN, STD,
                                     {"run": "test", "dataset_sha256": "0" * 64})
    contract = read_contract(path)
    assert contract.controller_id == kind and contract.state_size == model.state_size
    assert [s.name for s in contract.obs] == list(CONTROLLER_INPUT_NAMES)
    assert [s.name for s in contract.action] == list(ACTION_NAMES)
    raw = _raw_inputs(50, seed=5)
    step_actions, _ = _rollout_step(model, torch.from_numpy(normalize(controller_features(raw), MEAN, STD)))
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    state = np.zeros((1, contract.state_size), np.float32)
    for t in range(50):
        a, state = session.run(None, {"obs": raw[t : t + 1], "state": state})
        assert np.max(np.abs(a[0] - step_actions[t].numpy())) <= ATOL, t


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("students")
    collect(CollectConfig(episodes=2, episode_steps=40, episodes_per_shard=2, seed=11), root / "ds", workers=1,
            progress=False)
    return root


def _tiny_cfg(kind: str, steps: int) -> TrainStudentConfig:
    return TrainStudentConfig(kind=kind, steps=steps, batch_size=4, warmup_steps=2, checkpoint_every=2,
                              window_steps=1 if kind == "mlp" else 8, burn_in_steps=8 if kind == "lstm" else None,
                              **{kind: TINY[kind]})


@pytest.mark.parametrize("kind", KINDS)
def test_tiny_training_checkpoints_resumes_and_exports(kind, dataset):
    root, quiet = dataset, (lambda *_: None)
    run = root / f"run_{kind}"
    res = train(root / "ds", run, _tiny_cfg(kind, 3), log=quiet)
    ck = torch.load(run / "checkpoint.pt", weights_only=False)
    assert ck["step"] == 3 and ck["kind"] == kind and ck["dataset_sha256"] == res["dataset_sha256"]
    assert {"model", "optimizer", "model_args", "config", "obs_mean", "obs_std", "rng"} <= set(ck)
    assert np.isfinite(res["loss_bc"])
    if kind == "tcn":
        assert ck["burn_in_steps"] == TINY["tcn"].receptive_field_steps - 1
    res2 = train(root / "ds", run, _tiny_cfg(kind, 5), log=quiet)  # resumes from step 3
    assert res2["step"] == 5 and torch.load(run / "checkpoint.pt", weights_only=False)["step"] == 5
    with pytest.raises(ValueError, match="another dataset or configuration"):
        train(root / "ds", run, TrainStudentConfig(**{**_tiny_cfg(kind, 5).__dict__, "lr": 3e-4}), log=quiet)
    prov = export(run, root / f"{kind}.onnx")
    c = read_contract(root / f"{kind}.onnx")
    assert c.controller_id == kind and prov["training_step"] == 5 and c.provenance["kind"] == kind
    assert c.state_size == TINY[kind].state_size


def test_student_fmu_equals_onnx_and_flies_through_the_workflow_master(dataset, capsys):
    from tests.fmu_controller.fmu_runner import ControllerInstance, ExtractedFmu, OrtStepper
    from workflows.cli import main

    root = dataset
    if not (root / "mlp.onnx").is_file():  # the training test made it unless run alone
        train(root / "ds", root / "run_mlp", _tiny_cfg("mlp", 3), log=lambda *_: None)
        export(root / "run_mlp", root / "mlp.onnx")
    fmu = build_fmu(root / "mlp.onnx", root / "mlp.fmu").fmu_path
    ref, rng = OrtStepper(root / "mlp.onnx"), np.random.default_rng(6)
    ck = torch.load(root / "run_mlp" / "checkpoint.pt", weights_only=False)
    with ExtractedFmu(fmu) as extracted, ControllerInstance(extracted) as inst:
        for _ in range(20):
            raw = raw_inputs_for(ck["obs_mean"], ck["obs_std"], rng)[0]
            status, out = inst.step(raw)
            assert status == 0 and np.max(np.abs(out - ref.step(raw))) <= ATOL
    capsys.readouterr()
    assert main(["episode", "--controller", str(fmu), "--scenario", "nominal", "--steps", "20", "--json"]) == 0
    ep = json.loads(capsys.readouterr().out)
    assert ep["controller"] == "mlp" and ep["steps"] >= 1 and ep["scenario"] == "nominal"
    assert np.isfinite(ep["return"])
