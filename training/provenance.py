"""Provenance helpers shared by every writer of a manifest or a result: file hashes, the code's
git state and atomic file writes.

No torch, no plant: training, workflows and the artifacts' manifests all hash, record code and
write files the same way, from here.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[1]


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
