"""Controllers a co-simulation episode can fly: the baseline FCS and any controller FMU.

All share one shape: ``reset(trim)`` before the episode, ``step(inputs, plant_info) -> action``
once per 0.1 s, ``close()``. ``inputs`` are the 19 controller inputs (set-points and noisy
measurements); ``plant_info`` is the env's info dict (true state, physical parameters): only the
privileged teacher may read it. FMU calls go through ``FmuController._call``, the one checked path: a failing
call raises ``FmuCallError`` naming the function and status, and the episode records it.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from plant.episode import Controller
from plant.signals import ACTION_NAMES, CONTROL_PERIOD_S, CONTROLLER_INPUT_NAMES
from plant.trim import TrimResult
from workflows.errors import FmuCallError, UsageError
from workflows.schema import BUILTIN_CONTROLLERS

EXTRACT_ROOT = "ftdt-fmu"
"""Folder in the temp directory that holds every FMU extraction, one subfolder ``<pid>-<random>``
per controller: a process killed with SIGKILL cannot remove its own, so the next process that
extracts an FMU removes those of processes that no longer run."""
_swept = False


def extraction_root() -> Path:
    root = Path(tempfile.gettempdir()) / EXTRACT_ROOT
    root.mkdir(exist_ok=True)
    return root


def _process_alive(pid: int) -> bool:
    """Whether ``pid`` still runs. A zombie does not: a killed campaign's workers stay zombies until
    their new parent reaps them, which a container's init may never do."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:  # no procfs: trust the signal
        return True
    return stat.rsplit(")", 1)[-1].split()[0] != "Z"


def sweep_stale_extractions(root: Path | None = None) -> list[Path]:
    """Remove the extraction folders of processes that no longer run; returns what was removed."""
    root = root or extraction_root()
    removed = []
    for d in sorted(root.iterdir()):
        pid = d.name.split("-", 1)[0]
        if d.is_dir() and pid.isdigit() and int(pid) != os.getpid() and not _process_alive(int(pid)):
            shutil.rmtree(d, ignore_errors=True)
            removed.append(d)
    return removed


class FcsController:
    """The cascaded-PID baseline (plant.fcs), engaged at the episode's trim."""

    name = "fcs"

    def __init__(self) -> None:
        from plant.fcs import CascadedPidFcs

        self._fcs = CascadedPidFcs()

    def reset(self, trim: TrimResult) -> None:
        self._fcs.reset(trim.controls.as_array(), trim.state.theta_rad)

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray:
        return self._fcs.update(CONTROL_PERIOD_S, inputs)

    def close(self) -> None:
        pass


class FmuController:
    """A controller FMU (FMI 2.0 co-simulation) driven through fmpy.

    The FMU's variables are checked against the plant's signal names at start: every controller
    input must exist as an input variable and every action as an output, else UsageError.
    """

    def __init__(self, path: str | Path, name: str | None = None):
        from fmpy import extract, read_model_description, supported_platforms
        from fmpy import platform as fmpy_platform

        self.path = Path(path)
        if not self.path.is_file():
            raise UsageError(f"controller FMU {str(self.path)!r} does not exist")
        try:
            self.md = read_model_description(str(self.path), validate=True)
        except Exception as e:  # fmpy raises plain exceptions for corrupt archives / XML
            raise UsageError(f"controller FMU {str(self.path)!r} is not a valid FMU: {e}") from e
        if self.md.coSimulation is None:
            raise UsageError(f"controller FMU {str(self.path)!r} has no co-simulation interface")
        platforms = supported_platforms(str(self.path))
        if fmpy_platform not in platforms:
            raise UsageError(f"controller FMU {str(self.path)!r} has no binary for this platform ({fmpy_platform}; "
                             f"it has: {', '.join(platforms) or 'none'}): rebuild it with `workflows build-fmu`")
        vars_by_name = {v.name: v for v in self.md.modelVariables}
        missing_in = [n for n in CONTROLLER_INPUT_NAMES
                      if n not in vars_by_name or vars_by_name[n].causality != "input"]
        missing_out = [n for n in ACTION_NAMES if n not in vars_by_name or vars_by_name[n].causality != "output"]
        if missing_in or missing_out:
            raise UsageError(
                f"controller FMU {str(self.path)!r} does not match the plant's signals: "
                f"missing inputs {missing_in}, missing outputs {missing_out}"
            )
        self._vr_in = [vars_by_name[n].valueReference for n in CONTROLLER_INPUT_NAMES]
        self._vr_out = [vars_by_name[n].valueReference for n in ACTION_NAMES]
        self.name = name or self.path.stem
        global _swept
        if not _swept:  # once per process: what killed runs left behind
            sweep_stale_extractions()
            _swept = True
        self._tmp = tempfile.mkdtemp(prefix=f"{os.getpid()}-", dir=extraction_root())
        try:
            self._unzip = extract(str(self.path), unzipdir=self._tmp)
        except Exception as e:
            shutil.rmtree(self._tmp, ignore_errors=True)
            raise UsageError(f"controller FMU {str(self.path)!r} cannot be extracted: {e}") from e
        self._fmu = None
        self._t = 0.0

    def _call(self, fname: str, *args):
        try:
            return getattr(self._fmu, fname)(*args)
        except Exception as e:  # fmpy raises FMICallException (or OSError for a broken binary)
            raise FmuCallError(f"{self.name}: {fname} failed: {e}") from e

    def _load(self):
        from fmpy.fmi2 import FMU2Slave

        fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._unzip,
                        modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.name)
        try:
            fmu.instantiate()
        except BaseException:
            fmu.freeLibrary()
            raise
        return fmu

    def check_binary(self) -> None:
        """Load the binary and instantiate once (UsageError if either fails): what a run checks at start."""
        try:
            fmu = self._load()
        except Exception as e:  # OSError for a broken library, AttributeError for a missing symbol, ...
            raise UsageError(f"controller FMU {str(self.path)!r}: the binary does not load or instantiate: {e}") from e
        try:
            fmu.freeInstance()
        except Exception as e:
            raise UsageError(f"controller FMU {str(self.path)!r}: fmi2FreeInstance failed: {e}") from e

    def reset(self, trim: TrimResult) -> None:
        if self._fmu is None:
            try:
                self._fmu = self._load()
            except Exception as e:
                raise FmuCallError(f"{self.name}: loading or instantiating the binary failed: {e}") from e
        else:
            self._call("reset")
        self._call("setupExperiment", None, 0.0)
        self._call("enterInitializationMode")
        self._call("exitInitializationMode")
        self._t = 0.0

    def step(self, inputs: np.ndarray, plant_info: dict) -> np.ndarray:
        self._call("setReal", self._vr_in, [float(v) for v in inputs])
        self._call("doStep", self._t, CONTROL_PERIOD_S)
        self._t += CONTROL_PERIOD_S
        out = np.array(self._call("getReal", self._vr_out), dtype=float)
        if not np.all(np.isfinite(out)):
            raise FmuCallError(f"{self.name}: fmi2GetReal returned non-finite outputs {out.tolist()}")
        return out

    def close(self) -> None:
        if self._fmu is not None:
            try:
                self._fmu.terminate()
                self._fmu.freeInstance()
            except Exception:  # closing must never mask the episode's own error
                pass
            self._fmu = None
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> FmuController:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def make_builtin(kind: str) -> Controller:
    """A built-in controller: ``fcs`` (baseline), ``teacher`` (privileged LQR, training.teacher) or
    ``teacher_anchored`` (the same LQR without memory of its own flight: the DAgger labeller)."""
    if kind == "fcs":
        return FcsController()
    if kind in ("teacher", "teacher_anchored"):
        from training.teacher import TeacherController, teacher_preset

        return TeacherController(teacher_preset("anchored" if kind == "teacher_anchored" else "ramp"), kind)
    raise UsageError(f"unknown built-in controller {kind!r}: use one of {', '.join(BUILTIN_CONTROLLERS)}")


def make_controller(spec: str) -> Controller:
    """``fcs``, ``teacher``, ``teacher_anchored`` or a path to a controller FMU."""
    if spec in BUILTIN_CONTROLLERS:
        return make_builtin(spec)
    if spec.endswith(".fmu") or Path(spec).suffix == ".fmu":
        return FmuController(spec)
    raise UsageError(f"unknown controller {spec!r}: use one of {', '.join(BUILTIN_CONTROLLERS)} or a path to an .fmu")
