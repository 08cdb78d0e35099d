"""Coupled bodies (two-way co-simulation) on the Warp backend against numba (issue 18.1).

The co-simulation loop is the system's (:meth:`hislo.dem.DemSystem._run_coupled`): it
asks each coupled body for its path over the coupling interval, gives the backend those
poses for the interval's steps (``backend.run`` once per interval) and hands the mesh
load to the body afterwards. The Warp backend runs the same passes in the same order as
numba on the same neighbour lists, in float64, so a coupled run agrees with numba to
rounding. Asserted: 1e-6 relative, the issue's criterion for float64 (measured on the
2-vCPU AMD EPYC, 2026-12-17: bed in the mounted box, body displacement 2e-15 to 7e-15,
mesh load 4e-13 of its peak, spheres 2e-13 of a radius; rocks on the truck model, seat
acceleration 9e-15 of its peak, body offset 3e-16).
The six orders in between are for the rounding the two compilers may do differently
(FMA contraction and instruction choice, LLVM through numba against clang through Warp)
and for its growth in the few thousand steps of a bed landing in a box (a granular bed
is chaotic: a difference of one unit in the last place grows by orders of magnitude per
thousand steps of collisions, which is why these runs are short).

Oracle: the numba backend on the same system. Skipped where warp-lang is not installed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial
from hislo.dem.coupled import SpringMountedBody

from box_mesh import box_mesh
from dem_backends import HAS_WARP, settings_kwargs

pytestmark = pytest.mark.skipif(not HAS_WARP, reason="warp-lang is not installed "
                                "(pip install 'hislo[gpu]')")

R_M = 0.02
KN = 1e5
RTOL = 1e-6  # the float64 criterion (module docstring)


def bed_in_mounted_box(backend: str, coupling_steps: int = 1, n_side=5, layers=2):
    """A lattice of spheres dropped 5 mm into a box on a spring and dashpot (5 Hz,
    ζ = 0.2, box as heavy as the bed), friction 0.5, restitution 0.3."""
    m_p = 2700.0 * 4.0 / 3.0 * math.pi * R_M ** 3
    dt = math.pi * math.sqrt(m_p / KN) / 30
    sim = DemSystem(DemSettings(dt_s=dt, verbose=False, n_threads=1,
                                **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", 2700.0, KN, 0.5 * KN, 0.5, restitution=0.3))
    side = n_side * 2 * R_M * 1.05
    m_bed = m_p * n_side * n_side * layers
    k = (2 * math.pi * 5.0) ** 2 * 2 * m_bed
    body = SpringMountedBody(m_bed, k, 2 * 0.2 * math.sqrt(k * m_bed), record=True,
                             coupling_steps=coupling_steps)
    sim.add_mesh("box", *box_mesh(side, side, 0.2), material="rock", motion=body)
    g = (np.arange(n_side) - (n_side - 1) / 2) * 2 * R_M * 1.05
    X, Y, Z = np.meshgrid(g, g, R_M + 0.005 + np.arange(layers) * 2 * R_M * 1.05,
                          indexing="ij")
    jitter = 1e-4 * np.sin(np.arange(X.size))  # no symmetric lattice
    sim.add_particles(np.c_[X.ravel() + jitter, Y.ravel() - jitter, Z.ravel()], R_M, "rock",
                      velocities_m_s=[0.05, 0.0, -0.3])
    return sim, body


def _rel(a, b, scale) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / scale)


@pytest.mark.parametrize("coupling_steps", [1, 3])
def test_bed_landing_in_a_spring_mounted_box_matches_numba(coupling_steps):
    """Body displacement, its load record and the spheres after 1,500 steps of a 50-sphere
    bed landing in the mounted box (the body is a coupled mesh; with 3 steps an interval,
    ``backend.run`` gets the interval's three poses at once)."""
    out = {}
    for backend in ("numba", "warp"):
        sim, body = bed_in_mounted_box(backend, coupling_steps)
        sim.initialise()
        sim.advance(steps=1500, callback_every=250)
        rec = sim.tracker("box")
        out[backend] = (body.displacement_m, body.history()["force_N"], rec.force_N.copy(),
                        rec.offset_m[:, 2].copy(), sim.positions_m.copy(),
                        sim.neighbour_rebuilds)
    (u_a, fh_a, f_a, o_a, x_a, n_a), (u_b, fh_b, f_b, o_b, x_b, n_b) = out["numba"], out["warp"]
    weight = 50 * 2700.0 * 4.0 / 3.0 * math.pi * R_M ** 3 * 9.81
    assert np.abs(f_a[:, 2]).max() > 2 * weight  # the landing: more than the weight
    assert u_a < 0  # the box pushed down
    assert n_a == n_b  # the same displacements trigger the same rebuilds
    assert u_b == pytest.approx(u_a, rel=RTOL)
    peak = np.abs(f_a).max()
    assert _rel(f_b, f_a, peak) < RTOL  # the mesh load at every sample
    assert _rel(fh_b, fh_a, peak) < RTOL  # the load the body took at every interval
    assert _rel(o_b, o_a, np.abs(o_a).max()) < RTOL  # the recorded offsets
    assert _rel(x_b, x_a, R_M) < RTOL  # the spheres, against their radius


def _truck_drop(backend: str, steps: int):
    from hislo.vibration.coupled import TruckBody
    from hislo.vibration.models import load_model

    plate = (np.array([[-4, -3, 0], [4, -3, 0], [4, 3, 0], [-4, 3, 0]], float),
             np.array([[0, 1, 2], [0, 2, 3]]))
    sim = DemSystem(DemSettings(dt_s=1e-4, verbose=False, n_threads=1,
                                **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", 2700.0, 5e7, 3e7, 0.6, damping_ratio=0.2))
    body = TruckBody(load_model("cat-793d"), coupling_dt_s=2e-4)
    sim.add_mesh("body", *plate, material="rock", motion=body)
    sim.add_particles([[1.0, 0.5, 0.52], [-1.2, -0.4, 0.9]], 0.5, "rock",
                      velocities_m_s=[0.0, 0.0, -3.0])
    sim.initialise()
    sim.advance(steps=steps)
    return sim, body


def test_rocks_on_the_truck_model_match_numba():
    """Two rocks landing on a plate carried by the calibrated CAT 793D model (coupling
    interval 2 DEM steps): the seat's recorded acceleration and the body's offset."""
    out = {}
    for backend in ("numba", "warp"):
        sim, body = _truck_drop(backend, 1500)
        seat = body.response().accel_m_s2["seat"].copy()
        out[backend] = (seat, sim.mesh_offset_m("body").copy(),
                        sim.tracker("body").force_N.copy())
    (s_a, o_a, f_a), (s_b, o_b, f_b) = out["numba"], out["warp"]
    assert np.abs(s_a).max() > 0.1  # the landing reaches the seat [m/s²]
    assert _rel(s_b, s_a, np.abs(s_a).max()) < RTOL
    assert _rel(o_b, o_a, np.abs(o_a).max()) < RTOL
    assert _rel(f_b, f_a, np.abs(f_a).max()) < RTOL


def test_carry_with_mesh_on_warp_matches_numba():
    """``DemSystem.carry_with_mesh`` (the spheres at rest carried with the body after its
    state changed outside the DEM, as between two two-way passes) on warp: the spheres
    and the load on the body afterwards are numba's."""
    out = {}
    for backend in ("numba", "warp"):
        sim, body = bed_in_mounted_box(backend, n_side=3, layers=1)
        sim.initialise()
        sim.advance(steps=3000)
        old_row = body.poses(np.array([sim.time_s]))[0]
        st = body.state()
        st[1] -= 0.004  # the body 4 mm lower, moving up at 0.05 m/s
        st[2] = 0.05
        body.set_state(st)
        sim.carry_with_mesh("box", np.arange(sim.n_particles), old_row)
        f_now = sim.current_wall_forces_N()["box"].copy()
        sim.advance(steps=200)
        out[backend] = (f_now, sim.positions_m.copy(), body.displacement_m)
    (f_a, x_a, u_a), (f_b, x_b, u_b) = out["numba"], out["warp"]
    weight = 9 * 2700.0 * 4.0 / 3.0 * math.pi * R_M ** 3 * 9.81
    assert -f_a[2] > 0.5 * weight  # the spheres at rest press on the box (force ON it)
    assert _rel(f_b, f_a, np.abs(f_a).max()) < RTOL
    assert _rel(x_b, x_a, R_M) < RTOL
    assert u_b == pytest.approx(u_a, rel=RTOL)


def test_coupled_checkpoint_moves_between_backends(tmp_path):
    """A coupled run checkpointed on numba resumes on warp (and back) as numba goes on:
    the body's state travels with the checkpoint (``coupled/<mesh>``)."""
    ref, ref_body = bed_in_mounted_box("numba")
    ref.initialise()
    ref.advance(steps=900)
    for first, second in (("numba", "warp"), ("warp", "numba")):
        a, _ = bed_in_mounted_box(first)
        a.initialise()
        a.advance(steps=500)
        path = tmp_path / f"{first}.ckpt.npz"
        a.save_checkpoint(path)
        settings = a.settings.model_copy(update=settings_kwargs(second))
        b = DemSystem.load_checkpoint(path, settings)
        assert b.settings.backend == second
        b.advance(steps=400)
        body_b = b.mesh_motion("box")
        assert body_b.displacement_m == pytest.approx(ref_body.displacement_m, rel=RTOL)
        assert _rel(b.positions_m, ref.positions_m, R_M) < RTOL
        fb, fr = b.tracker("box").force_N, ref.tracker("box").force_N
        assert fb.shape == fr.shape
        assert _rel(fb, fr, np.abs(fr).max()) < RTOL


@pytest.mark.parametrize("device_rebuild", [False, True])
def test_coupled_run_keeps_the_state_on_the_device_between_intervals(monkeypatch,
                                                                     device_rebuild):
    """The copies a GPU makes (on Warp's CPU device: ``copies_on_cpu``, separate device
    arrays): inside the coupling loop (``Backend.resident``) a run copies in only the
    status and back only the trackers and the status; the whole state comes back once
    at the end of each ``advance`` call. The run is the one that copies every group at
    every interval (``resident`` off), and on the CPU device the one without copies,
    exactly: the same kernels on the same numbers."""
    from contextlib import nullcontext

    from hislo.dem.backends.warp.backend import STATE_GROUPS, WarpBackend

    monkeypatch.setattr(WarpBackend, "device_rebuild", device_rebuild)

    def make(copies: bool):
        monkeypatch.setattr(WarpBackend, "copies_on_cpu", copies)  # read by initialise
        sim, body = bed_in_mounted_box("warp", coupling_steps=1)
        sim.initialise()
        return sim, body

    def advance(sim, body):
        sim.advance(steps=600, callback_every=300)  # 2 calls of 300 one-step intervals
        return (sim.neighbour_rebuilds, body.displacement_m, sim.positions_m.copy(),
                sim.tracker("box").force_N.copy(), body.history()["force_N"].copy())

    copies = {"in": [], "out": []}
    to_host, to_device = WarpBackend._to_host, WarpBackend._to_device

    def spy_host(self, arrays, groups):
        copies["out"].append(tuple(groups))
        return to_host(self, arrays, groups)

    def spy_device(self, arrays, groups):
        copies["in"].append(tuple(groups))
        return to_device(self, arrays, groups)

    sim, body = make(copies=True)
    assert not sim.backend._alias
    monkeypatch.setattr(WarpBackend, "_to_host", spy_host)
    monkeypatch.setattr(WarpBackend, "_to_device", spy_device)
    held = advance(sim, body)
    monkeypatch.setattr(WarpBackend, "_to_host", to_host)
    monkeypatch.setattr(WarpBackend, "_to_device", to_device)
    whole_in = [g for g in copies["in"] if g == STATE_GROUPS]
    whole_out = [g for g in copies["out"] if g == STATE_GROUPS]
    assert len(whole_in) == 2  # the first interval of each call
    assert len(whole_out) == 2  # leaving the loop of each call
    assert copies["in"].count(("status",)) == 598
    assert copies["out"].count(("trackers", "status")) == 600
    assert not sim.backend._stale

    # the references: every group copied at every interval; no copies (CPU device only)
    monkeypatch.setattr(WarpBackend, "resident", lambda self, arrays: nullcontext())
    refs = [advance(*make(copies=True))]
    if sim.backend.device == "cpu":
        refs.append(advance(*make(copies=False)))
    for ref in refs:
        assert held[0] == ref[0] > 1  # the same neighbour rebuilds
        assert held[1] == ref[1]  # the body's displacement, to the last bit
        for a, b in zip(held[2:], ref[2:]):  # spheres, mesh load, the load the body took
            assert np.array_equal(a, b)
