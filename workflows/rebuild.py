"""Rebuild shipped controller FMUs around the network they already carry, and record it.

When the FMI wrapper (fmu_controller/c/ftdt_fmi2.c) or the builder changes, the shipped FMUs must
carry the new binary, but their networks need no retraining. ``rebuild_fmus`` takes each FMU listed
in a manifest, checks that the ONNX model inside it (resources/model.onnx) is the one the manifest
names for that controller (same sha256 as its ``.onnx`` entry), builds the FMU again from exactly
that model, and records the rebuild in the FMU's manifest entry: the previous sha256, the command and
the code commit. The entry's training provenance (workflow, datasets, steps) stays as it was, since
the network is the same. Each FMU keeps the platforms it has (its binaries/ folders) unless
``platforms`` names others.
"""

from __future__ import annotations

import json
import tempfile
import zipfile
from pathlib import Path

from training.provenance import sha256_bytes
from workflows.errors import UsageError


def rebuild_fmus(manifest_path: Path, names: list[str] | None = None, base: Path | None = None,
                 platforms: tuple[str, ...] | None = None) -> list[dict]:
    """Rebuild the manifest's FMUs (all, or those in ``names``); returns one record per FMU rebuilt.

    ``platforms`` (e.g. ("linux64", "win64")) replaces each FMU's own platforms.
    """
    from fmu_controller import BuildOptions, FmuControllerError, build_fmu
    from fmu_controller.build import check_toolchains, fmu_platforms
    from training.provenance import code_state

    manifest_path = Path(manifest_path)
    if not manifest_path.is_file():
        raise UsageError(f"manifest {str(manifest_path)!r} does not exist")
    try:
        manifest = json.loads(manifest_path.read_text())
        entries = manifest["artifacts"]
    except (json.JSONDecodeError, KeyError, TypeError) as e:
        raise UsageError(f"{manifest_path}: not an artifacts manifest ({e})") from e
    base = base or Path.cwd()
    fmus = [n for n in sorted(entries) if n.endswith(".fmu")]
    unknown = sorted(set(names or ()) - set(fmus))
    if unknown:
        raise UsageError(f"{manifest_path}: no FMU entry named {', '.join(unknown)} (it lists {', '.join(fmus)})")
    code = code_state()
    options = {}  # checked for every FMU before any is rebuilt
    for name in names or fmus:
        fmu_path = base / entries[name]["path"]
        if not fmu_path.is_file():
            raise UsageError(f"{manifest_path}: {name}: {fmu_path} does not exist")
        try:
            options[name] = BuildOptions(platforms=platforms or fmu_platforms(fmu_path))
            check_toolchains(options[name])
        except FmuControllerError as e:
            raise UsageError(f"{fmu_path}: {e}") from e
    records = []
    for name in names or fmus:
        entry = entries[name]
        fmu_path = base / entry["path"]
        onnx_name = name.removesuffix(".fmu") + ".onnx"
        if onnx_name not in entries:
            raise UsageError(f"{manifest_path}: {name} has no entry {onnx_name} naming its network")
        with zipfile.ZipFile(fmu_path) as zf:
            try:
                network = zf.read("resources/model.onnx")
            except KeyError:
                raise UsageError(f"{fmu_path}: no resources/model.onnx inside: not a controller FMU") from None
        if sha256_bytes(network) != entries[onnx_name]["sha256"]:
            raise UsageError(f"{fmu_path}: its network (sha256 {sha256_bytes(network)[:16]}) is not {onnx_name} of the "
                             f"manifest (sha256 {entries[onnx_name]['sha256'][:16]}): rebuild from the pipeline")
        previous = sha256_bytes(fmu_path.read_bytes())
        with tempfile.TemporaryDirectory(prefix="ftdt_rebuild_") as tmp:
            onnx_path = Path(tmp) / onnx_name
            onnx_path.write_bytes(network)
            build_fmu(onnx_path, fmu_path, options=options[name])
        new = sha256_bytes(fmu_path.read_bytes())
        asked = f" --platforms {','.join(platforms)}" if platforms else ""
        record = {"previous_sha256": previous, "sha256": new, "network_sha256": sha256_bytes(network),
                  "command": f"workflows rebuild-fmus --manifest {manifest_path.name}{asked} {name}",
                  "platforms": list(options[name].platforms),
                  "code_commit": code["commit"], "code_dirty": code["dirty"]}
        entry["sha256"] = new
        entry.setdefault("fmu_rebuilds", []).append(record)
        records.append({"fmu": name, **record})
    partial = manifest_path.with_name(manifest_path.name + ".partial")
    partial.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    partial.replace(manifest_path)
    return records
