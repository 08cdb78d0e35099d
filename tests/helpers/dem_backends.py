"""The DEM backends a validation test runs on (issue 18: every test under tests/validation
runs on both backends).

``from dem_backends import BACKENDS``: the parameter list for ``@pytest.mark.parametrize("backend", BACKENDS)``:
``"numba"``, and ``"warp"`` (Warp's CPU device) skipped where ``warp-lang`` is not
installed. ``warp_slow`` is the same list with the warp case also marked ``slow``, for
tests whose warp run is too long for the default suite (Warp's CPU device runs a kernel on
one thread, about 2.5x numba's CPU time; docs/dem.md "Warp backend").
"""

from __future__ import annotations

import os
from importlib.util import find_spec

import pytest

HAS_WARP = find_spec("warp") is not None
_SKIP = pytest.mark.skipif(not HAS_WARP,
                           reason="warp-lang is not installed (pip install 'hislo[gpu]')")

BACKENDS = ["numba", pytest.param("warp", marks=_SKIP, id="warp")]
warp_slow = ["numba", pytest.param("warp", marks=[_SKIP, pytest.mark.slow], id="warp")]


#: the Warp device of the warp cases: "cpu" (Warp's CPU device), or
#: ``HISLO_TEST_WARP_DEVICE=cuda`` on a machine with an NVIDIA GPU (benchmarks/gpu_check.sh)
WARP_DEVICE = os.environ.get("HISLO_TEST_WARP_DEVICE", "cpu")


def settings_kwargs(backend: str) -> dict:
    """``DemSettings`` keywords that select ``backend`` (warp on :data:`WARP_DEVICE`)."""
    if backend == "warp":
        return {"backend": backend, "device": WARP_DEVICE}
    return {"backend": backend}
