"""Provenance carried by every result: package version, model, backend, seed, input hash."""

from __future__ import annotations

import hashlib
import json
import platform
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone


def input_hash(obj: object) -> str:
    """Short SHA-256 of a JSON-serialisable description of the inputs."""
    text = json.dumps(obj, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Provenance:
    """Where a result came from."""

    model: str
    inputs_hash: str = ""
    backend: str = "numpy"
    seed: int | None = None
    version: str = field(default_factory=lambda: _version())
    python: str = field(default_factory=platform.python_version)
    created_utc: str = field(
        default_factory=lambda: datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"))

    def as_dict(self) -> dict:
        return asdict(self)


def _version() -> str:
    from hislo import __version__

    return __version__
