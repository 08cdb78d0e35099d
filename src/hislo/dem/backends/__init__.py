"""Backends of the DEM engine behind one small interface.

A backend takes the flat arrays a :class:`~hislo.dem.system.DemSystem` builds
(``system.a``) and advances them. It implements :class:`Backend`: ``prepare(system)``
once after the arrays are built, and ``run(system, poses, n_steps, setup)`` which returns
``(status, steps_done)`` with the status codes of :mod:`hislo.dem.backends.layout`.
The physics API never sees which backend runs; a GPU backend (NVIDIA Warp) implements
the same two methods on device copies of the arrays.
"""

from __future__ import annotations

from typing import Protocol

from hislo.errors import InputError, did_you_mean


class Backend(Protocol):
    """What the engine needs from a backend."""

    name: str

    def prepare(self, system) -> None:
        """Set up threads/devices for ``system`` (called by ``initialise``)."""

    def run(self, system, poses, n_steps: int, setup: bool) -> tuple[int, int]:
        """Advance ``n_steps`` (or evaluate forces only when ``setup``)."""


def _numba():
    from hislo.dem.backends.numba_backend import NumbaBackend

    return NumbaBackend()


_REGISTRY = {"numba": _numba}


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
