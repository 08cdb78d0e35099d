"""Backends of the DEM engine behind one small interface.

A backend advances the declared engine arrays a :class:`~hislo.dem.system.DemSystem`
builds (``system.a``, an :class:`~hislo.dem.backends.arrays.EngineArrays`: shapes, dtypes
and units in :data:`~hislo.dem.backends.arrays.FIELDS`). It implements :class:`Backend`.
The physics API never sees which backend runs; a GPU backend (NVIDIA Warp) implements the
same methods on device copies of the same groups and copies back, at the end of
``run``, what the system reads (particles, trackers, status, mesh vertices), or only the
trackers and the status between the runs of a coupling loop (:meth:`Backend.resident`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

from hislo.errors import InputError, did_you_mean

if TYPE_CHECKING:
    from hislo.dem.backends.arrays import EngineArrays
    from hislo.dem.trackers import TrackerLog


class Backend(Protocol):
    """What the engine needs from a backend."""

    name: str

    def prepare(self, arrays: EngineArrays, settings) -> None:
        """Set up threads or a device and the backend's own work space for ``arrays``
        (after ``initialise``, after particles are added, after a checkpoint is loaded:
        a device backend uploads the arrays here); check them against the table."""

    def run(self, arrays: EngineArrays, poses, n_steps: int, setup: bool,
            log: TrackerLog) -> tuple[int, int]:
        """Advance ``n_steps`` steps, the meshes at ``poses[s]`` (n_steps, n_mesh, 21)
        at the end of step s, or only rebuild the lists and evaluate the forces when
        ``setup``; append the tracker samples to ``log``. Returns (status, steps done)
        with the ``STATUS_*`` codes of :mod:`hislo.dem.backends.layout` (``STATUS_ERROR``:
        a guard tripped, ``status.counters[IS_ERR_*]`` say which). Lists that are too
        short are the backend's business (enlarge, go on)."""

    def place_meshes(self, arrays: EngineArrays, pose_row) -> None:
        """Put the moving meshes at the pose rows ``pose_row`` (n_mesh, 21): vertices,
        poses and tracker torque points (a motion replaced between runs)."""

    def resident(self, arrays: EngineArrays):
        """Optional: a context manager inside which consecutive ``run`` calls may keep
        the state on the backend's device and copy back only the trackers and the
        status (the system's coupling loop reads nothing else between its intervals);
        on leaving it the engine arrays hold the state again. A backend whose runs work
        on the engine arrays themselves returns a context that does nothing; the system
        treats a backend without this method the same way."""


def _numba():
    from hislo.dem.backends.numba_cpu import NumbaBackend

    return NumbaBackend()


def _warp():
    from hislo.dem.backends.warp import WarpBackend

    return WarpBackend()


_REGISTRY = {"numba": _numba, "warp": _warp}


def register_backend(name: str, factory) -> None:
    """Register a backend factory under ``name``."""
    _REGISTRY[name] = factory


def available_backends() -> list[str]:
    """Names of the registered backends."""
    return sorted(_REGISTRY)


def get_backend(name: str) -> Backend:
    """A new backend instance by name."""
    if name not in _REGISTRY:
        raise InputError("DemSettings.backend", name, did_you_mean(name, _REGISTRY))
    return _REGISTRY[name]()
