"""Checkpoint files shared by every trainer: atomic save, and a load that refuses to resume a
run made from another dataset or configuration."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import torch

BUDGET_KEYS = ("steps", "checkpoint_every", "device")
"""config keys that may change between a run and its resumption (the step budget, where it runs)"""


def resumable(config: dict, drop: set[str] | frozenset[str] = frozenset()) -> dict:
    """What must match to resume: the config without the budget keys (and ``drop``)."""
    return {k: v for k, v in config.items() if k not in set(BUDGET_KEYS) | set(drop)}


def save_checkpoint(ck: dict, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    torch.save(ck, tmp)
    tmp.replace(path)


def _with_defaults(saved: dict, config: dict, defaults: dict) -> dict:
    """``saved`` with the keys it lacks taken from ``config`` where ``config`` holds their default."""
    for k, v in config.items():
        if k not in saved:
            if k in defaults and v == defaults[k]:
                saved[k] = v
        elif isinstance(v, dict) and isinstance(saved[k], dict) and isinstance(defaults.get(k), dict):
            saved[k] = _with_defaults(dict(saved[k]), v, defaults[k])
    return saved


def load_for_resume(path: Path, device: str, dataset_sha256: str, config: dict,
                    key: Callable[[dict], dict] = resumable, defaults: dict | None = None) -> dict | None:
    """The checkpoint at ``path`` if there is one; ValueError if it belongs to another run.

    ``defaults``: the trainer's default config. A checkpoint written before a key existed lacks it;
    it resumes when ``config`` leaves that key at its default (the behaviour it was trained with),
    also within a nested config such as the model's."""
    if not path.exists():
        return None
    ck = torch.load(path, map_location=device, weights_only=False)
    saved = _with_defaults(dict(ck["config"]), config, defaults or {})
    if ck["dataset_sha256"] != dataset_sha256 or key(saved) != key(config):
        raise ValueError(f"{path} was made from another dataset or configuration; use another --out")
    return ck
