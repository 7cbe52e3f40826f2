"""Provenance helpers shared by every writer of a manifest or a result: file hashes, the code's
git state, the machine and atomic file writes.

No torch, no plant: training, workflows and the artifacts' manifests all hash, record code and
write files the same way, from here.
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[1]


MACHINE_PACKAGES = ("numpy", "pyarrow", "onnx", "onnxruntime", "torch", "jsbsim", "casadi", "scipy")
"""the packages whose versions can change what a pipeline computes or writes"""


CPU_FEATURES = ("sse4_2", "avx", "avx2", "fma", "f16c", "avx512f", "avx512bw", "avx512vl", "avx512_vnni",
                "avx512_bf16", "avx512_fp16", "amx_bf16", "amx_tile", "asimd", "sve")
"""instruction-set extensions by which math kernels choose their code paths (and so their rounding)"""


def _cpuinfo(*names: str) -> str | None:
    """The value of the first /proc/cpuinfo line whose key starts with one of ``names``; None where
    there is none or the file cannot be read (not Linux)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith(names):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def cpu_features() -> list[str]:
    """Which of CPU_FEATURES the CPU has (its flags in /proc/cpuinfo); [] where they cannot be read."""
    have = set((_cpuinfo("flags", "features") or "").split())
    return [f for f in CPU_FEATURES if f in have]


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo on Linux), else what the platform reports."""
    return _cpuinfo("model name") or platform.processor() or platform.machine()


def machine() -> dict:
    """What a result may depend on beyond the code and its inputs: the CPU (floating-point kernels,
    torch's and onnxruntime's among them, pick their instructions by it), the operating system, the
    Python and the versions of MACHINE_PACKAGES (None: not installed). Where torch is loaded, also the
    instruction set its CPU kernels use and its thread count. Imports nothing new."""
    versions = {}
    for name in MACHINE_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    record = {"cpu": cpu_model(), "cpu_features": cpu_features(), "logical_cpus": os.cpu_count(),
              "platform": platform.platform(), "python": platform.python_version(), "packages": versions}
    torch = sys.modules.get("torch")
    if torch is not None:
        record["torch_cpu_capability"] = torch.backends.cpu.get_cpu_capability()
        record["torch_threads"] = torch.get_num_threads()
    return record


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, so a reader sees the
    old file or the new one, never a part; the temporary file is removed on any error. Mode 0644."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results are for reviewers to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def git(*args: str, root: Path = PROJECT_ROOT) -> str | None:
    """Output of a git command on the project, or None where git or the repository is missing."""
    try:
        return subprocess.run(["git", "-C", str(root), *args],
                              capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None


def git_commit(root: Path = PROJECT_ROOT) -> str | None:
    return git("rev-parse", "HEAD", root=root)


def code_state(root: Path = PROJECT_ROOT) -> dict:
    """The code commit and whether tracked files differ from it (a dirty tree is not that commit).
    ``artifacts/`` is left out: it holds what pipelines write, and a pipeline has just written there."""
    status = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)artifacts", root=root)
    return {"commit": git_commit(root), "dirty": None if status is None else bool(status)}
