"""Session-scoped FMUs for the fmu_controller tests: each is generated and compiled once."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fmu_controller import build_fmu
from tests.fmu_controller import models


@pytest.fixture(scope="session")
def build_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fmu_controller")


@pytest.fixture(scope="session")
def rnn_onnx(build_dir) -> Path:
    return models.save(models.recurrent_model(), build_dir / "rnn.onnx")


@pytest.fixture(scope="session")
def mlp_onnx(build_dir) -> Path:
    return models.save(models.mlp_model(), build_dir / "mlp.onnx")


@pytest.fixture(scope="session")
def rnn_fmu(build_dir, rnn_onnx) -> Path:
    return build_fmu(rnn_onnx, build_dir / "rnn_controller.fmu").fmu_path


@pytest.fixture(scope="session")
def mlp_fmu(build_dir, mlp_onnx) -> Path:
    return build_fmu(mlp_onnx, build_dir / "mlp_controller.fmu").fmu_path


@pytest.fixture(scope="session")
def rnn_init_onnx(build_dir) -> Path:
    initial = np.linspace(-0.5, 0.5, 16).astype(np.float32)
    return models.save(models.recurrent_model(initial_state=initial), build_dir / "rnn_init.onnx")


@pytest.fixture(scope="session")
def rnn_init_fmu(build_dir, rnn_init_onnx) -> Path:
    return build_fmu(rnn_init_onnx, build_dir / "rnn_init.fmu").fmu_path
