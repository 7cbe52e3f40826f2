"""The expert dataset: format, schema, manifest, and a loader that refuses corrupt data.

Layout of a dataset folder:
  manifest.json         format version, schema, collection config, seed, command, code commit, the
                        machine, and per shard: file name, rows, episodes, sha256 (of the file) and
                        content_sha256 (of its columns' values, whichever parquet writer stored them)
  shard-00000.parquet   one row per control step (0.1 s), episodes never split across shards

Columns (units in plant/signals.py):
  episode (int32), step (int32)      step 0 is the trimmed start
  in.<name> (float32, 19)            controller inputs: set-points + noisy measurements, what the
                                     student sees and what a controller FMU receives
  label.<action> (float32, 4)        the teacher's clean action (the imitation target)
  exec.<action> (float32, 4)         the action actually flown (label + injected noise)
  reward (float32)                   reward of the step taken from this row
  terminated, truncated (bool)       the episode ended after this row
  lyap.<name> (float32, 7)           true (noise-free) e_h, e_psi, e_VT, phi, p, q, r for the
                                     Lyapunov state, analysis and Koopman targets
  priv.<parameter> (float32)         physical parameters (privileged, for analysis only)
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from plant.parameters import DEFAULTS, PARAMETER_NAMES
from plant.signals import ACTION_NAMES, CONTROLLER_INPUT_NAMES, LYAPUNOV_STATE_NAMES
from training.provenance import sha256_file

FORMAT_VERSION = "ftdt-expert-dataset/1"

INPUT_COLS = tuple(f"in.{n}" for n in CONTROLLER_INPUT_NAMES)
LABEL_COLS = tuple(f"label.{n}" for n in ACTION_NAMES)
EXEC_COLS = tuple(f"exec.{n}" for n in ACTION_NAMES)
LYAP_COLS = tuple(f"lyap.{n}" for n in LYAPUNOV_STATE_NAMES)
PRIV_COLS = tuple(f"priv.{n}" for n in PARAMETER_NAMES)
JAM_COLS = tuple(c for c in PRIV_COLS if c.endswith(".jam"))
CHANNEL_JAM_COLS = tuple(f"priv.{a.split('_')[0]}.jam" for a in ACTION_NAMES)
"""per command, the jam flag of the surface it moves (throttle's does not exist: never jammed)"""


class DatasetError(ValueError):
    """A dataset folder, manifest or shard that is missing, corrupt or of another format."""


def arrow_schema() -> pa.Schema:
    f32 = pa.float32()
    fields = [pa.field("episode", pa.int32()), pa.field("step", pa.int32())]
    fields += [pa.field(c, f32) for c in INPUT_COLS + LABEL_COLS + EXEC_COLS]
    fields += [pa.field("reward", f32), pa.field("terminated", pa.bool_()), pa.field("truncated", pa.bool_())]
    fields += [pa.field(c, f32) for c in LYAP_COLS + PRIV_COLS]
    return pa.schema(fields)


def _check_schema(path: Path, schema: pa.Schema) -> None:
    """A shard of this format: every column of today's schema with its type, except privileged
    parameters added to the plant after the shard was written (they are for analysis only; the
    jam flags the loader reads have been there from the start). Refuses any other difference."""
    want = arrow_schema()
    for f in want:
        if f.name not in schema.names:
            if f.name.startswith("priv.") and f.name not in JAM_COLS:
                continue
            raise DatasetError(f"{path}: schema differs from {FORMAT_VERSION}: no column {f.name!r}")
        if schema.field(f.name).type != f.type:
            raise DatasetError(f"{path}: schema differs from {FORMAT_VERSION}: column {f.name!r} is "
                               f"{schema.field(f.name).type}, not {f.type}")
    extra = [n for n in schema.names if n not in want.names]
    if extra:
        raise DatasetError(f"{path}: schema differs from {FORMAT_VERSION}: unknown columns {extra[:5]}")


def write_shard(path: Path, columns: dict[str, np.ndarray]) -> dict:
    """Write one shard atomically; returns its manifest entry."""
    schema = arrow_schema()
    missing = [f.name for f in schema if f.name not in columns]
    if missing:
        raise DatasetError(f"shard {path.name}: missing columns {missing[:5]}")
    table = pa.table({f.name: pa.array(columns[f.name], type=f.type) for f in schema}, schema=schema)
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp, compression="zstd")
    tmp.replace(path)
    return {"file": path.name, "rows": table.num_rows,
            "episodes": int(len(np.unique(columns["episode"]))), "sha256": sha256_file(path),
            "content_sha256": table_content_sha256(table)}


def table_content_sha256(table: pa.Table) -> str:
    """Identity of a shard's content: each column's name, type and values, in the table's order. The
    file's own sha256 also covers how it was stored (the parquet writer names its version in the footer,
    and compression or page layout may change with it), so two machines that collect the same steps
    can write files of different hashes; this hash is the same wherever the values are."""
    h = hashlib.sha256()
    for f in table.schema:
        col = table.column(f.name)
        if col.null_count:
            raise DatasetError(f"column {f.name!r} has {col.null_count} missing values")
        values = col.to_numpy()
        h.update(f"{f.name}:{f.type}:{len(values)}\n".encode())
        h.update(np.ascontiguousarray(values, dtype=values.dtype.newbyteorder("<")).tobytes())
    return h.hexdigest()


def shard_content_sha256(path: Path) -> str:
    """``table_content_sha256`` of a shard file (for shards written before the manifest recorded it)."""
    try:
        return table_content_sha256(pq.read_table(path))
    except (pa.ArrowInvalid, OSError) as e:
        raise DatasetError(f"{path}: unreadable shard: {e}") from None


def _shards_hash(shards: list[dict], key: str) -> str:
    h = hashlib.sha256()
    for s in sorted(shards, key=lambda s: s["file"]):
        h.update(f"{s['file']}:{s[key]}\n".encode())
    return h.hexdigest()


def dataset_hash(manifest: dict) -> str:
    """Identity of a dataset: hash of its shards' hashes (order-independent of file times)."""
    return _shards_hash(manifest["shards"], "sha256")


def dataset_content_hash(manifest: dict) -> str | None:
    """Identity of a dataset's content, as ``dataset_hash`` but from its shards' ``content_sha256``;
    None where a shard has none (written before they were recorded)."""
    shards = manifest["shards"]
    if not shards or any("content_sha256" not in s for s in shards):
        return None
    return _shards_hash(shards, "content_sha256")


@dataclass
class Dataset:
    """All steps of a dataset in memory (float32), grouped by episode via ``starts``."""

    inputs: np.ndarray  # (N, 19)
    labels: np.ndarray  # (N, 4)
    executed: np.ndarray  # (N, 4)
    rewards: np.ndarray  # (N,)
    lyap: np.ndarray  # (N, 7)
    episode: np.ndarray  # (N,)
    starts: np.ndarray  # (E + 1,) row offsets of episodes, last = N
    manifest: dict
    sha256: str
    part_offsets: np.ndarray | None = None
    """row offsets of the aggregated parts, last = N (one part: [0, N])"""
    jammed_channels: np.ndarray | None = None
    """(N, 4) bool: the surface that command j moves is jammed at that step (priv.<surface>.jam), for
    weighting that command's label (training.train_dt.TrainDTConfig.jammed_label_weight)"""
    jammed: np.ndarray | None = None
    """(N,) bool: a control surface is jammed at that step, for drawing windows of the fault the
    students fit worst (training.train_dt.TrainDTConfig.jam_window_fraction)"""
    privileged: np.ndarray | None = None
    """(N, len(PRIV_COLS)) float32, the plant's parameter vector at each step, where loaded
    (``load_dataset(..., privileged=True)``, for the DT's auxiliary head); a parameter a shard
    predates reads as its default value"""

    def __post_init__(self) -> None:
        if self.part_offsets is None:
            self.part_offsets = np.array([0, len(self.inputs)])
        if self.jammed_channels is None:
            self.jammed_channels = np.zeros((len(self.inputs), len(ACTION_NAMES)), dtype=bool)
        if self.jammed is None:
            self.jammed = self.jammed_channels.any(axis=1)

    @property
    def n_steps(self) -> int:
        return int(self.inputs.shape[0])

    @property
    def n_episodes(self) -> int:
        return int(len(self.starts) - 1)


def training_labels(ds: Dataset, jammed_label: str) -> np.ndarray:
    """The labels a student fits (training.configs.JAMMED_LABELS): the teacher's, or with ``center`` a
    jammed surface's own command label at 0, the centre of its range, in place of the jam's position."""
    if jammed_label == "center":
        return np.where(ds.jammed_channels, np.float32(0.0), ds.labels).astype(ds.labels.dtype)
    return ds.labels


def _privileged(t: pa.Table) -> np.ndarray:
    """(rows, len(PRIV_COLS)) float32 parameter vectors of a table; a column the shard predates is the
    parameter's default (plant.parameters.DEFAULTS: a parameter added later was at it before)."""
    names = set(t.column_names)
    return np.stack([t.column(c).to_numpy().astype(np.float32) if c in names
                     else np.full(t.num_rows, DEFAULTS[c.removeprefix("priv.")], dtype=np.float32)
                     for c in PRIV_COLS], axis=1)


def load_manifest(folder: Path) -> dict:
    mpath = Path(folder) / "manifest.json"
    if not mpath.is_file():
        raise DatasetError(f"{folder}: no manifest.json (not a dataset folder, or collection never finished a shard)")
    try:
        m = json.loads(mpath.read_text())
    except json.JSONDecodeError as e:
        raise DatasetError(f"{mpath}: corrupt manifest: {e}") from None
    if m.get("format") != FORMAT_VERSION:
        raise DatasetError(f"{mpath}: format {m.get('format')!r}, expected {FORMAT_VERSION!r}")
    return m


def load_datasets(folders, verify: bool = True, privileged: bool = False) -> Dataset:
    """One dataset or several aggregated (the expert data plus DAgger rounds), episodes kept apart.

    ``folders``: a folder or a list of folders. The identity of an aggregate is the sha256 of its
    parts' identities in the given order; ``manifest`` is ``{"parts": [manifest, ...]}``.
    ``privileged``: also load the parameter vector (``Dataset.privileged``).
    """
    if isinstance(folders, (str, Path)):
        return load_dataset(folders, verify, privileged)
    parts = [load_dataset(f, verify, privileged) for f in folders]
    if not parts:
        raise DatasetError("no dataset folder given")
    if len(parts) == 1:
        return parts[0]
    offsets = np.cumsum([0] + [p.n_steps for p in parts])
    ep_offsets = np.cumsum([0] + [int(p.episode.max()) + 1 for p in parts])
    h = hashlib.sha256("\n".join(p.sha256 for p in parts).encode()).hexdigest()
    cat = lambda name: np.concatenate([getattr(p, name) for p in parts])  # noqa: E731
    return Dataset(
        inputs=cat("inputs"), labels=cat("labels"), executed=cat("executed"), rewards=cat("rewards"),
        lyap=cat("lyap"), episode=np.concatenate([p.episode + o for p, o in zip(parts, ep_offsets, strict=False)]),
        starts=np.concatenate([p.starts[:-1] + o for p, o in zip(parts, offsets, strict=False)] + [offsets[-1:]]),
        manifest={"parts": [p.manifest for p in parts]}, sha256=h, part_offsets=offsets,
        jammed_channels=cat("jammed_channels"), privileged=cat("privileged") if privileged else None,
    )


def load_dataset(folder: str | Path, verify: bool = True, privileged: bool = False) -> Dataset:
    folder = Path(folder)
    m = load_manifest(folder)
    if not m.get("shards"):
        raise DatasetError(f"{folder}: the manifest lists no shards")
    tables = []
    for s in sorted(m["shards"], key=lambda s: s["file"]):
        p = folder / s["file"]
        if not p.is_file():
            raise DatasetError(f"{p}: shard listed in the manifest is missing")
        if verify and sha256_file(p) != s["sha256"]:
            raise DatasetError(f"{p}: sha256 does not match the manifest (corrupt or modified shard)")
        try:
            t = pq.read_table(p)
        except (pa.ArrowInvalid, OSError) as e:
            raise DatasetError(f"{p}: unreadable shard: {e}") from None
        _check_schema(p, t.schema)
        tables.append(t)
    t = pa.concat_tables(tables, promote_options="default")

    def block(cols):
        return np.stack([t.column(c).to_numpy() for c in cols], axis=1).astype(np.float32)

    episode = t.column("episode").to_numpy()
    order = np.lexsort((t.column("step").to_numpy(), episode))
    ep_sorted = episode[order]
    starts = np.flatnonzero(np.r_[True, ep_sorted[1:] != ep_sorted[:-1]])
    ds = Dataset(
        inputs=block(INPUT_COLS)[order], labels=block(LABEL_COLS)[order], executed=block(EXEC_COLS)[order],
        rewards=t.column("reward").to_numpy().astype(np.float32)[order], lyap=block(LYAP_COLS)[order],
        episode=ep_sorted, starts=np.r_[starts, len(order)], manifest=m, sha256=dataset_hash(m),
        jammed_channels=np.stack([t.column(c).to_numpy() > 0.5 if c in JAM_COLS else np.zeros(t.num_rows, dtype=bool)
                                  for c in CHANNEL_JAM_COLS], axis=1)[order],
        privileged=_privileged(t)[order] if privileged else None,
    )
    for name, arr in (("inputs", ds.inputs), ("labels", ds.labels), ("rewards", ds.rewards),
                      *((("privileged", ds.privileged),) if privileged else ())):
        if not np.all(np.isfinite(arr)):
            raise DatasetError(f"{folder}: non-finite values in {name}")
    return ds
