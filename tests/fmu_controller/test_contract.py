"""The step-model contract: what read_contract and the builder accept, and what they refuse (and say)."""

from __future__ import annotations

import json

import numpy as np
import onnx
import pytest

from fmu_controller import ContractError, build_fmu, read_contract, write_metadata
from fmu_controller.cli import build_fmu_main
from fmu_controller.contract import KEY_INITIAL_STATE, KEY_OBS, KEY_PROVENANCE, KEY_SAMPLE_PERIOD_S
from tests.fmu_controller import models


def _set_meta(model: onnx.ModelProto, key: str, value: str | None) -> onnx.ModelProto:
    kept = [p for p in model.metadata_props if p.key != key]
    del model.metadata_props[:]
    model.metadata_props.extend(kept)
    if value is not None:
        model.metadata_props.add(key=key, value=value)
    return model


def test_read_contract_of_a_valid_model(tmp_path):
    path = models.save(models.recurrent_model(n_state=16), tmp_path / "m.onnx")
    contract = read_contract(path)
    assert contract.n_obs == 19 and contract.n_action == 4 and contract.state_size == 16
    assert contract.sample_period_s == pytest.approx(0.1)
    assert contract.obs[1].unit == "rad" and contract.action[3].name == "throttle_cmd_norm"
    assert contract.controller_id == "rnn" and contract.initial_state is None
    assert contract.provenance == {"test": "tests/fmu_controller/models.py"}


def test_write_metadata_accepts_objects_with_attributes():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Signal:
        name: str
        unit: str
        description: str

    model = models.recurrent_model()
    write_metadata(
        model,
        obs=[Signal(f"x{i}", "ft", "d") for i in range(19)],
        action=[Signal(f"u{i}", "1", "d") for i in range(4)],
        sample_period_s=0.05,
        state_size=16,
        controller_id="lstm",
        provenance={"run": "r1"},
        initial_state=np.ones(16),
    )
    contract = read_contract(model)
    assert contract.obs[0].name == "x0" and contract.sample_period_s == 0.05
    np.testing.assert_array_equal(contract.initial_state, np.ones(16, np.float32))
    assert sum(1 for p in model.metadata_props if p.key == KEY_OBS) == 1  # replaced, not duplicated


def _dynamic_batch(model: onnx.ModelProto) -> onnx.ModelProto:
    model.graph.input[0].type.tensor_type.shape.dim[0].dim_param = "batch"
    return model


def _rename_input(model: onnx.ModelProto) -> onnx.ModelProto:
    model.graph.input[0].name = "x"
    for node in model.graph.node:
        node.input[:] = ["x" if n == "obs" else n for n in node.input]
    return model


def _rename_output(model: onnx.ModelProto) -> onnx.ModelProto:
    model.graph.output[0].name = "u"
    for node in model.graph.node:
        node.output[:] = ["u" if n == "action" else n for n in node.output]
    return model


def _double_obs(model: onnx.ModelProto) -> onnx.ModelProto:
    model.graph.input[0].type.tensor_type.elem_type = onnx.TensorProto.DOUBLE
    return model


def _too_few_obs_signals(model: onnx.ModelProto) -> onnx.ModelProto:
    return _set_meta(model, KEY_OBS, json.dumps(models.obs_signals(18)))


BAD_MODELS = {
    "dynamic shape": (_dynamic_batch, "dynamic dimension 'batch'"),
    "missing metadata": (lambda m: _set_meta(m, KEY_OBS, None), "missing ONNX metadata key(s) ftdt.obs"),
    "wrong input name": (_rename_input, "graph inputs are ['x', 'state']"),
    "wrong output name": (_rename_output, "graph outputs are ['u', 'state_out']"),
    "double input": (_double_obs, "needs float32"),
    "obs count mismatch": (_too_few_obs_signals, "has shape [1, 19], expected [1, 18]"),
    "bad period": (lambda m: _set_meta(m, KEY_SAMPLE_PERIOD_S, "-0.1"), "give a positive number of seconds"),
    "bad initial state": (lambda m: _set_meta(m, KEY_INITIAL_STATE, "[1, 2]"), "one number per state entry"),
    "provenance not an object": (lambda m: _set_meta(m, KEY_PROVENANCE, "[]"), "must be a JSON object"),
    "duplicate names": (
        lambda m: _set_meta(m, KEY_OBS, json.dumps(models.obs_signals(18) + [models.ACTION_SIGNALS[0]])),
        "appears twice",
    ),
    "bad signal name": (
        lambda m: _set_meta(m, KEY_OBS, json.dumps([{"name": "h ft", "unit": "ft", "description": ""}] * 19)),
        "not a C identifier",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_MODELS))
def test_bad_models_are_refused_with_a_message_that_says_what_to_fix(case, tmp_path):
    mutate, expected = BAD_MODELS[case]
    path = tmp_path / "bad.onnx"
    onnx.save(mutate(models.recurrent_model()), path)
    with pytest.raises(ContractError) as info:
        read_contract(path)
    assert expected in str(info.value)
    assert str(path) in str(info.value)


def test_corrupt_file_is_refused(tmp_path):
    path = tmp_path / "corrupt.onnx"
    path.write_bytes(b"\x08\x07garbage" * 10)
    with pytest.raises(ContractError, match="not a readable ONNX file|ONNX checker rejects"):
        read_contract(path)
    with pytest.raises(ContractError, match="no such file"):
        read_contract(tmp_path / "missing.onnx")


def test_builder_refuses_bad_model_and_writes_nothing(tmp_path):
    path = tmp_path / "bad.onnx"
    onnx.save(_dynamic_batch(models.recurrent_model()), path)
    out = tmp_path / "bad.fmu"
    with pytest.raises(ContractError, match="static shapes"):
        build_fmu(path, out)
    assert not out.exists()


def test_cli_exits_2_with_the_message(tmp_path, capsys):
    path = tmp_path / "bad.onnx"
    onnx.save(_rename_input(models.recurrent_model()), path)
    assert build_fmu_main([str(path), "-o", str(tmp_path / "x.fmu")]) == 2
    err = capsys.readouterr().err
    assert "graph inputs are ['x', 'state']" in err and "rename them at export" in err
    assert not (tmp_path / "x.fmu").exists()


def test_write_metadata_refuses_a_wrong_action_count():
    with pytest.raises(ContractError, match="the contract needs 4"):
        write_metadata(
            models.recurrent_model(),
            obs=models.obs_signals(19),
            action=models.ACTION_SIGNALS[:3],
            sample_period_s=0.1,
            state_size=16,
            controller_id="rnn",
            provenance={},
        )
