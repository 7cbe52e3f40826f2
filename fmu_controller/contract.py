"""The ONNX step-model contract (DESIGN.md, "The ONNX step-model contract"), in one place.

One ONNX file is one controller step, a pure function with static shapes, float32:

    (obs[1, N_OBS], state[1, N_STATE]) -> (action[1, 4], state_out[1, N_STATE])

Its `metadata_props` describe the interface; the FMU's modelDescription.xml is generated from them.
Exporters (training/) write the metadata with `write_metadata`; the FMU builder reads and checks it
with `read_contract`. This module knows nothing about the plant: the exporter passes the signals.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import onnx

from fmu_controller.errors import ContractError

CONTRACT_VERSION = "1"

# metadata_props keys; structured values are JSON-encoded strings.
KEY_CONTRACT_VERSION = "ftdt.contract_version"
KEY_OBS = "ftdt.obs"  # JSON list of {"name", "unit", "description"}, one per obs column
KEY_ACTION = "ftdt.action"  # same, one per action column (exactly N_ACTION)
KEY_SAMPLE_PERIOD_S = "ftdt.sample_period_s"  # decimal seconds, e.g. "0.1"
KEY_STATE_SIZE = "ftdt.state_size"  # decimal integer N_STATE
KEY_INITIAL_STATE = "ftdt.initial_state"  # optional: "zeros" (default) or JSON list of N_STATE numbers
KEY_CONTROLLER_ID = "ftdt.controller_id"  # e.g. "dt", "lstm"
KEY_PROVENANCE = "ftdt.provenance"  # JSON object: training run, dataset sha256, commit, ...

REQUIRED_KEYS = (
    KEY_CONTRACT_VERSION,
    KEY_OBS,
    KEY_ACTION,
    KEY_SAMPLE_PERIOD_S,
    KEY_STATE_SIZE,
    KEY_CONTROLLER_ID,
    KEY_PROVENANCE,
)

INPUT_OBS = "obs"
INPUT_STATE = "state"
OUTPUT_ACTION = "action"
OUTPUT_STATE = "state_out"
N_ACTION = 4
"""Every controller commands aileron, elevator, rudder and throttle."""

_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_CONTROLLER_ID_RE = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class SignalSpec:
    """One scalar FMU input or output, as described in the ONNX metadata."""

    name: str
    """Variable name in the FMU: a C identifier, unique among inputs and outputs."""
    unit: str
    """Unit symbol, e.g. "ft", "rad/s"; "1" for dimensionless."""
    description: str
    """One line for the modelDescription.xml."""


@dataclass(frozen=True, eq=False)
class Contract:
    """Everything the FMU builder needs from one ONNX step model, checked."""

    obs: tuple[SignalSpec, ...]
    """Columns of `obs`, in order: the FMU inputs."""
    action: tuple[SignalSpec, ...]
    """Columns of `action`, in order: the FMU outputs."""
    sample_period_s: float
    """Period of one model step, in seconds; the FMU's default communication step."""
    state_size: int
    """N_STATE, the number of float32 values carried between steps."""
    initial_state: np.ndarray | None
    """float32 [N_STATE], or None for all zeros."""
    controller_id: str
    """Short id of the controller family, e.g. "dt"."""
    provenance: dict[str, Any] = field(default_factory=dict)
    """Free-form record of where the model came from (training run, dataset sha256, commit)."""
    sample_period_text: str = ""
    """The sample period exactly as written in the metadata, for the modelDescription."""

    @property
    def n_obs(self) -> int:
        return len(self.obs)

    @property
    def n_action(self) -> int:
        return len(self.action)


def read_contract(source: str | os.PathLike | onnx.ModelProto) -> Contract:
    """Load an ONNX step model (path or ModelProto), check it against the contract, return its Contract.

    Raises ContractError with a message that says what to fix.
    """
    model = load_model(source)
    where = _describe(source)
    try:
        onnx.checker.check_model(model)
    except Exception as exc:  # onnx raises several checker error types
        raise ContractError(f"{where}: the ONNX checker rejects the model ({exc}); export it again") from exc

    meta = {p.key: p.value for p in model.metadata_props}
    missing = [k for k in REQUIRED_KEYS if k not in meta]
    if missing:
        raise ContractError(
            f"{where}: missing ONNX metadata key(s) {', '.join(missing)}; the exporter must set them with "
            "fmu_controller.contract.write_metadata(model, ...)"
        )
    version = meta[KEY_CONTRACT_VERSION]
    if version != CONTRACT_VERSION:
        raise ContractError(
            f"{where}: {KEY_CONTRACT_VERSION} is {version!r}, this builder reads contract version "
            f"{CONTRACT_VERSION!r}; re-export the model with this version of the project"
        )
    obs = _parse_signals(where, KEY_OBS, meta[KEY_OBS])
    action = _parse_signals(where, KEY_ACTION, meta[KEY_ACTION])
    if len(action) != N_ACTION:
        raise ContractError(f"{where}: {KEY_ACTION} lists {len(action)} signals, the contract needs {N_ACTION}")
    _check_unique_names(where, obs, action)
    period_text = meta[KEY_SAMPLE_PERIOD_S].strip()
    period = _parse_period(where, period_text)
    state_size = _parse_state_size(where, meta[KEY_STATE_SIZE])
    initial = _parse_initial_state(where, meta.get(KEY_INITIAL_STATE, "zeros"), state_size)
    controller_id = _parse_controller_id(where, meta[KEY_CONTROLLER_ID])
    provenance = _parse_provenance(where, meta[KEY_PROVENANCE])

    _check_graph_io(where, model, n_obs=len(obs), state_size=state_size)
    return Contract(
        obs=obs,
        action=action,
        sample_period_s=period,
        state_size=state_size,
        initial_state=initial,
        controller_id=controller_id,
        provenance=provenance,
        sample_period_text=period_text,
    )


def write_metadata(
    model: onnx.ModelProto,
    *,
    obs: Sequence[Any],
    action: Sequence[Any],
    sample_period_s: float,
    state_size: int,
    controller_id: str,
    provenance: Mapping[str, Any],
    initial_state: Sequence[float] | np.ndarray | None = None,
) -> onnx.ModelProto:
    """Write the contract's metadata_props into `model` (in place; also returned).

    `obs` and `action` are sequences of signals: objects with `name`, `unit` and `description`
    attributes (plant.signals.Signal) or mappings with those keys. `initial_state` None means zeros.
    Existing ftdt.* keys are replaced. Raises ContractError for values the builder would refuse.
    """
    where = "write_metadata"
    obs_specs = tuple(_to_spec(where, KEY_OBS, s) for s in obs)
    action_specs = tuple(_to_spec(where, KEY_ACTION, s) for s in action)
    if not obs_specs:
        raise ContractError(f"{where}: obs is empty; pass the controller's input signals")
    if len(action_specs) != N_ACTION:
        raise ContractError(f"{where}: action has {len(action_specs)} signals, the contract needs {N_ACTION}")
    _check_unique_names(where, obs_specs, action_specs)
    period_text = repr(float(sample_period_s))
    _parse_period(where, period_text)
    _parse_state_size(where, str(state_size))
    _parse_controller_id(where, controller_id)
    try:
        provenance_text = json.dumps(dict(provenance), sort_keys=True)
    except (TypeError, ValueError) as exc:
        raise ContractError(f"{where}: provenance must be JSON-serializable ({exc})") from exc
    if initial_state is None:
        initial_text = "zeros"
    else:
        values = np.asarray(initial_state, dtype=np.float32).reshape(-1)
        initial_text = json.dumps([float(v) for v in values])
        _parse_initial_state(where, initial_text, int(state_size))

    values = {
        KEY_CONTRACT_VERSION: CONTRACT_VERSION,
        KEY_OBS: json.dumps([_spec_dict(s) for s in obs_specs]),
        KEY_ACTION: json.dumps([_spec_dict(s) for s in action_specs]),
        KEY_SAMPLE_PERIOD_S: period_text,
        KEY_STATE_SIZE: str(int(state_size)),
        KEY_INITIAL_STATE: initial_text,
        KEY_CONTROLLER_ID: controller_id,
        KEY_PROVENANCE: provenance_text,
    }
    kept = [p for p in model.metadata_props if p.key not in values]
    del model.metadata_props[:]
    model.metadata_props.extend(kept)
    for key, value in values.items():
        model.metadata_props.add(key=key, value=value)
    return model


def load_model(source: str | os.PathLike | onnx.ModelProto) -> onnx.ModelProto:
    """Return a ModelProto for a path or a ModelProto; a ContractError if the file is no ONNX model."""
    if isinstance(source, onnx.ModelProto):
        return source
    path = os.fspath(source)
    if not os.path.isfile(path):
        raise ContractError(f"{path}: no such file; pass the path of an exported ONNX step model")
    try:
        return onnx.load(path)
    except Exception as exc:  # protobuf DecodeError and friends
        raise ContractError(f"{path}: not a readable ONNX file ({type(exc).__name__}: {exc}); export it again") from exc


# --- parsing helpers --------------------------------------------------------------------------


def _describe(source: Any) -> str:
    return "ONNX model" if isinstance(source, onnx.ModelProto) else os.fspath(source)


def _to_spec(where: str, key: str, signal: Any) -> SignalSpec:
    if isinstance(signal, Mapping):
        get = signal.get
    else:

        def get(name: str, default: Any = None) -> Any:
            return getattr(signal, name, default)

    name, unit, description = get("name"), get("unit"), get("description", "")
    for label, value in (("name", name), ("unit", unit), ("description", description)):
        if not isinstance(value, str):
            raise ContractError(f"{where}: {key} entry {signal!r} has no string {label!r}")
    if not _NAME_RE.match(name):
        raise ContractError(
            f"{where}: {key} signal name {name!r} is not a C identifier (letters, digits, '_'); rename it"
        )
    if not unit.strip() or any(c in unit for c in "<>&\"'"):
        raise ContractError(f"{where}: {key} signal {name!r} has unit {unit!r}; give a unit symbol, '1' if none")
    return SignalSpec(name=name, unit=unit, description=description)


def _spec_dict(spec: SignalSpec) -> dict[str, str]:
    return {"name": spec.name, "unit": spec.unit, "description": spec.description}


def _parse_signals(where: str, key: str, text: str) -> tuple[SignalSpec, ...]:
    try:
        items = json.loads(text)
    except ValueError as exc:
        raise ContractError(f"{where}: {key} is not valid JSON ({exc})") from exc
    if not isinstance(items, list) or not items:
        raise ContractError(f"{where}: {key} must be a non-empty JSON list of {{name, unit, description}}")
    return tuple(_to_spec(where, key, item) for item in items)


def _check_unique_names(where: str, obs: Iterable[SignalSpec], action: Iterable[SignalSpec]) -> None:
    seen: set[str] = set()
    for spec in (*obs, *action):
        if spec.name in seen:
            raise ContractError(f"{where}: signal name {spec.name!r} appears twice; FMU variable names must be unique")
        seen.add(spec.name)


def _parse_period(where: str, text: str) -> float:
    try:
        period = float(text)
    except ValueError:
        period = math.nan
    if not (math.isfinite(period) and period > 0.0):
        raise ContractError(f"{where}: {KEY_SAMPLE_PERIOD_S} is {text!r}; give a positive number of seconds")
    return period


def _parse_state_size(where: str, text: str) -> int:
    try:
        size = int(text)
    except ValueError:
        size = 0
    if size < 1:
        raise ContractError(
            f"{where}: {KEY_STATE_SIZE} is {text!r}; give a positive integer (a stateless controller "
            "carries a state of size 1 that it passes through)"
        )
    return size


def _parse_initial_state(where: str, text: str, state_size: int) -> np.ndarray | None:
    if text.strip() == "zeros":
        return None
    try:
        values = np.asarray(json.loads(text), dtype=np.float64)
    except (ValueError, TypeError) as exc:
        raise ContractError(f'{where}: {KEY_INITIAL_STATE} must be "zeros" or a JSON list of numbers') from exc
    if values.ndim != 1 or values.shape[0] != state_size:
        raise ContractError(
            f"{where}: {KEY_INITIAL_STATE} has shape {values.shape}, {KEY_STATE_SIZE} is {state_size}; "
            "give one number per state entry"
        )
    if not np.all(np.isfinite(values)):
        raise ContractError(f"{where}: {KEY_INITIAL_STATE} holds non-finite values; the initial state must be finite")
    values32 = values.astype(np.float32)
    return None if not np.any(values32) else values32


def _parse_controller_id(where: str, text: str) -> str:
    if not _CONTROLLER_ID_RE.match(text):
        raise ContractError(
            f"{where}: {KEY_CONTROLLER_ID} is {text!r}; use lower-case letters, digits and '_' (e.g. 'dt')"
        )
    return text


def _parse_provenance(where: str, text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except ValueError as exc:
        raise ContractError(f"{where}: {KEY_PROVENANCE} is not valid JSON ({exc})") from exc
    if not isinstance(value, dict):
        raise ContractError(f"{where}: {KEY_PROVENANCE} must be a JSON object (training run, dataset sha256, commit)")
    return value


def _static_shape(where: str, kind: str, vi: onnx.ValueInfoProto) -> tuple[int, ...]:
    ttype = vi.type.tensor_type
    if not vi.type.HasField("tensor_type"):
        raise ContractError(f"{where}: {kind} {vi.name!r} is not a tensor; the contract needs float32 tensors")
    if ttype.elem_type != onnx.TensorProto.FLOAT:
        type_name = onnx.TensorProto.DataType.Name(ttype.elem_type)
        raise ContractError(f"{where}: {kind} {vi.name!r} is {type_name}; the contract needs float32 (FLOAT)")
    if not ttype.HasField("shape"):
        raise ContractError(f"{where}: {kind} {vi.name!r} has no shape; export with static shapes")
    dims = []
    for axis, dim in enumerate(ttype.shape.dim):
        if not dim.HasField("dim_value") or dim.dim_value <= 0:
            label = dim.dim_param or "unknown"
            raise ContractError(
                f"{where}: {kind} {vi.name!r} has a dynamic dimension {label!r} at axis {axis}; export with "
                "static shapes (batch 1, no dynamic axes)"
            )
        dims.append(int(dim.dim_value))
    return tuple(dims)


def _check_graph_io(where: str, model: onnx.ModelProto, *, n_obs: int, state_size: int) -> None:
    graph = model.graph
    initializer_names = {t.name for t in graph.initializer}
    inputs = [vi for vi in graph.input if vi.name not in initializer_names]
    expected_in = {INPUT_OBS: (1, n_obs), INPUT_STATE: (1, state_size)}
    expected_out = {OUTPUT_ACTION: (1, N_ACTION), OUTPUT_STATE: (1, state_size)}
    for kind, values, expected in (("input", inputs, expected_in), ("output", list(graph.output), expected_out)):
        names = [vi.name for vi in values]
        if sorted(names) != sorted(expected):
            want = ", ".join(f"{n!r} {list(s)}" for n, s in expected.items())
            raise ContractError(
                f"{where}: graph {kind}s are {names}; the contract needs exactly {want} (rename them at export)"
            )
        for vi in values:
            shape = _static_shape(where, kind, vi)
            if shape != expected[vi.name]:
                raise ContractError(
                    f"{where}: {kind} {vi.name!r} has shape {list(shape)}, expected {list(expected[vi.name])} "
                    f"from the metadata (obs lists {n_obs} signals, {KEY_STATE_SIZE} is {state_size})"
                )
