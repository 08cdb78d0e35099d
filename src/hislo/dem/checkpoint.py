"""Checkpoint and restart of a DEM run, with contact histories (bit-for-bit resume).

The checkpoint is one ``.npz`` file: every working array (particle state, pair list with
tangential histories, wall-contact slots, mesh poses, interval maxima, counters), the
tracker records, and the configuration (settings, materials, walls, motions) pickled when
it can be (motions given as lambdas cannot: then restore into a system configured the same
way with :func:`restore_checkpoint`).
"""

from __future__ import annotations

import io
import pickle
from pathlib import Path

import numpy as np

from hislo.errors import DataFileError, InputError
from hislo.io import write_bytes_atomic

FORMAT = "hislo.dem.checkpoint/1"


def save_checkpoint(system, path) -> Path:
    """Write the complete state of an initialised ``system`` to ``path`` atomically."""
    if not system._initialised:
        raise InputError("save_checkpoint", "before initialise", "an initialised system")
    data = {f"a/{k}": v for k, v in system.a.items()}
    steps, f, mab, mmg = system.log.arrays()
    data.update({"log/steps": steps, "log/f": f, "log/maxabs": mab, "log/maxmag": mmg,
                 "meta/step": np.array(system.step), "meta/format": np.array(FORMAT)})
    try:
        cfg = pickle.dumps((system.settings, system.materials, system._pair_overrides,
                            system._planes, system._meshes))
    except Exception:  # lambdas, closures: restore into a configured system instead
        cfg = b""
    data["meta/config"] = np.frombuffer(cfg, dtype=np.uint8)
    buf = io.BytesIO()
    np.savez(buf, **data)
    return write_bytes_atomic(path, buf.getvalue())


def _read(path) -> dict:
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise DataFileError(f"cannot read DEM checkpoint {path}: {exc}") from exc
    if str(data.get("meta/format", "")) != FORMAT:
        raise DataFileError(f"{path} is not a {FORMAT} file")
    return data


def _install(system, data: dict) -> None:
    from hislo.dem.backends import get_backend
    from hislo.dem.system import _ParticleBatch

    a_saved = {k[2:]: v for k, v in data.items() if k.startswith("a/")}
    # a stand-in particle batch so that the wall/tracker set-up can run, then the arrays
    inv = np.empty_like(a_saved["pid"])
    inv[a_saved["pid"]] = np.arange(inv.size)
    first = next(iter(system.materials))
    system._batches = [_ParticleBatch(a_saved["x"][inv], a_saved["rad"][inv], first,
                                      a_saved["v"][inv], a_saved["w"][inv])]
    system._build()
    for k, v in a_saved.items():
        if k in ("ip", "fp"):
            continue  # numerical settings come from the (possibly new) settings object
        system.a[k] = np.ascontiguousarray(v).copy()
    system.log.append_raw(data["log/steps"], data["log/f"], data["log/maxabs"],
                          data["log/maxmag"], int(data["log/steps"].size))
    system.step = int(data["meta/step"])
    system.time_s = float(system.a["t0"][0] + system.step * system.settings.dt_s)
    system._check_time_step()
    system.backend = get_backend(system.settings.backend)
    system.backend.prepare(system)
    system._initialised = True


def load_checkpoint(path, settings=None):
    """A :class:`~hislo.dem.system.DemSystem` resumed from ``path``."""
    from hislo.dem.system import DemSystem

    data = _read(path)
    cfg = data["meta/config"].tobytes()
    if not cfg:
        raise InputError("load_checkpoint", str(path),
                         "a checkpoint with a picklable configuration",
                         hint="its motions were lambdas: configure the system as before "
                              "(materials, planes, meshes, no particles) and call "
                              "hislo.dem.checkpoint.restore_checkpoint(system, path)")
    saved_settings, materials, overrides, planes, meshes = pickle.loads(cfg)  # noqa: S301
    system = DemSystem(settings or saved_settings)
    system.materials = materials
    system._pair_overrides = overrides
    system._planes = planes
    system._meshes = meshes
    _install(system, data)
    return system


def restore_checkpoint(system, path) -> None:
    """Load the state of ``path`` into a configured (not initialised) system."""
    system._require_configuring("restore_checkpoint")
    _install(system, _read(path))
