"""The float32 mode of the Warp backend (``DemSettings(precision="float32")``, issue 18).

Oracle: the same backend in float64 on the same system. Every float array on the device
is float32 (the engine arrays on the host stay float64), so the run follows another
trajectory of a chaotic bed: asserted is the physics the slump case reports, floor force
at step 1000 within 10 % and mean height at step 2000 within 1e-3 relative of float64
(measured on this 500-sphere subset: 3.3 % and 3.1e-5, on the CPU device; the force is
one sample of a slumping bed, so its tolerance is three times the measured drift, the
height's thirty times). The numba backend has no float32 mode: asking for it is an error
naming ``DemSettings.precision``.

Skipped where ``warp-lang`` is not installed. The float32 kernels are a Warp module of
their own: the first run compiles them (~40 s on 2 busy cores, then cached in
~/.cache/warp).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem

_spec = importlib.util.spec_from_file_location(
    "_warp_backend_cases_p", Path(__file__).with_name("test_dem_warp_backend.py"))
_cases = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_cases)


def test_numba_refuses_float32():
    with pytest.raises(ValueError, match=r"DemSettings.precision = 'float32'.*needs "
                                         r"backend='warp'"):
        DemSettings(dt_s=1e-5, precision="float32")
    assert DemSettings(dt_s=1e-5).precision == "float64"


def _in_precision(base, precision: str, pos, rad):
    """``base``'s configuration in ``precision``, with the spheres, initialised."""
    sim = DemSystem.from_configuration(
        base.configuration(), base.settings.model_copy(update={"precision": precision}))
    sim.add_particles(pos, rad, material="rock")
    sim.initialise()
    return sim


def _slump_run(precision: str, pos, rad) -> tuple[float, float, object]:
    sim = _in_precision(_cases._slump("warp", pos, rad), precision, pos, rad)
    sim.advance(steps=1000)
    force = float(sim.tracker("floor").force_N[-1, 2])
    sim.advance(steps=1000)
    return force, float(sim.positions_m[:, 2].mean()), sim


@_cases.needs_warp
def test_float32_slump_close_to_float64(monkeypatch):
    """With the rebuild on the device too, as on a GPU."""
    import warp as wp

    from hislo.dem.backends.warp.backend import WarpBackend

    monkeypatch.setattr(WarpBackend, "device_rebuild", True)
    pos, rad = _cases._small_bed(500)
    f64, z64, _ = _slump_run("float64", pos, rad)
    f32, z32, sim = _slump_run("float32", pos, rad)
    assert sim.backend._views["particles"]["pos"].dtype == wp.float32
    assert sim.a.particles.pos.dtype == np.float64  # the host arrays stay float64
    assert f64 < 0 and f32 < 0
    assert f32 == pytest.approx(f64, rel=0.1)
    assert z32 == pytest.approx(z64, rel=1e-3)
    assert f32 != f64  # float32 arithmetic did run


@_cases.needs_warp
def test_float32_moving_mesh_close_to_float64():
    """The mesh box with parts and a moving plate in float32 (moving vertices, candidates,
    de-duplicated mesh contacts): the plate's load within 2 % of float64 (measured at most
    0.6 %, on the last and smallest sample); the rebuilds, set off mostly by the plate,
    within one of float64's (measured the same)."""
    pos, rad = _cases._small_bed(300)
    out = {}
    for precision in ("float64", "float32"):
        sim = _in_precision(_cases._mesh_case("warp", pos, rad), precision, pos, rad)
        sim.advance(steps=400)
        out[precision] = (sim.tracker("pusher").force_N[:, 0].copy(), sim.neighbour_rebuilds)
    (f64, n64), (f32, n32) = out["float64"], out["float32"]
    assert np.all(f64 < 0)
    assert n64 > 2 and abs(n32 - n64) <= 1
    assert f32 == pytest.approx(f64, rel=0.02)
