"""Drive a controller FMU through fmpy, capturing its log: the importer side of the tests."""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

FMI_OK, FMI_WARNING, FMI_ERROR = 0, 1, 3


@dataclass
class LogRecord:
    status: int
    category: str
    message: str


class ExtractedFmu:
    """An FMU unzipped into a temporary folder; instances share it."""

    def __init__(self, fmu_path: str | Path):
        self.path = Path(fmu_path)
        self.dir = Path(tempfile.mkdtemp(prefix="ftdt_fmu_test_"))
        fmpy.extract(str(self.path), str(self.dir))
        self.md = fmpy.read_model_description(str(self.path))
        self.inputs = [v for v in self.md.modelVariables if v.causality == "input"]
        self.outputs = [v for v in self.md.modelVariables if v.causality == "output"]

    def close(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self) -> ExtractedFmu:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class ControllerInstance:
    """One instance of a controller FMU, initialized and ready for doStep."""

    def __init__(self, fmu: ExtractedFmu, name: str = "ctrl", logging_on: bool = False, initialize: bool = True):
        self.fmu = fmu
        self.log: list[LogRecord] = []
        self.slave = FMU2Slave(
            guid=fmu.md.guid,
            unzipDirectory=str(fmu.dir),
            modelIdentifier=fmu.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._on_log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        # No fmpy.logging.addLoggerProxy: it keeps one global target, so with several instances all
        # messages would reach the last one. The FMU passes fully formatted messages without '%'.
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=logging_on)
        self.in_vr = [v.valueReference for v in fmu.inputs]
        self.out_vr = [v.valueReference for v in fmu.outputs]
        self.period = float(fmu.md.defaultExperiment.stepSize)
        self.time = 0.0
        self.n = 0
        if initialize:
            self.initialize()

    def _on_log(self, env, instance_name, status, category, message) -> None:
        self.log.append(LogRecord(status, category.decode(), message.decode()))

    def initialize(self) -> None:
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def step(self, obs: np.ndarray, n_periods: int = 1) -> tuple[int, np.ndarray]:
        """Set the inputs, do one communication step of n_periods sample periods; return (status, outputs)."""
        self.slave.setReal(self.in_vr, [float(x) for x in obs])
        h = n_periods * self.period
        status = self.do_step(self.n * self.period, h)
        self.n += n_periods
        return status, np.array(self.slave.getReal(self.out_vr))

    def do_step(self, t: float, h: float) -> int:
        """fmi2DoStep returning its status (fmpy's doStep drops it); raises FMICallException above warning."""
        return self.slave.fmi2DoStep(self.slave.component, t, h, 1)

    def outputs(self) -> np.ndarray:
        return np.array(self.slave.getReal(self.out_vr))

    def close(self) -> None:
        if self.slave is not None:
            self.slave.freeInstance()  # fmpy also unloads the library here
            self.slave = None

    def __enter__(self) -> ControllerInstance:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class OrtStepper:
    """The same step model run by onnxruntime, state held in Python: the reference."""

    def __init__(self, onnx_path: str | Path, initial_state: np.ndarray | None = None):
        import onnxruntime as ort

        opts = ort.SessionOptions()
        opts.intra_op_num_threads = 1
        opts.inter_op_num_threads = 1
        self.session = ort.InferenceSession(str(onnx_path), opts, providers=["CPUExecutionProvider"])
        shape = {i.name: i.shape for i in self.session.get_inputs()}
        n_state = shape["state"][1]
        self.state = np.zeros((1, n_state), np.float32) if initial_state is None else initial_state.reshape(1, -1)
        self.state = self.state.astype(np.float32)

    def step(self, obs: np.ndarray) -> np.ndarray:
        action, self.state = self.session.run(
            ["action", "state_out"], {"obs": np.asarray(obs, np.float32).reshape(1, -1), "state": self.state}
        )
        return action[0]
