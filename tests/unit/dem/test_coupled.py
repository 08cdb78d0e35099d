"""Coupled motions (issue 17.1): SpringMountedBody, mesh offsets, checkpoints, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial
from hislo.dem.backends.layout import POSE_VC
from hislo.dem.coupled import CoupledMotion, SpringMountedBody
from hislo.dem.motion import Translation
from hislo.errors import InputError

PLATE = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float),
         np.array([[0, 1, 2], [0, 2, 3]]))
R = 0.05


def _system(body, n=3, backend="numba", record_every=1, z0=R + 0.002):
    sim = DemSystem(DemSettings(dt_s=2e-5, verbose=False, n_threads=1, backend=backend,
                                record_every=record_every))
    sim.add_material(LinearMaterial("rock", 2700.0, 1e6, 5e5, 0.5, damping_ratio=0.3))
    sim.add_mesh("plate", *PLATE, material="rock", motion=body)
    x = np.linspace(-0.3, 0.3, n)
    sim.add_particles(np.c_[x, 0.1 * x, z0 + 0.01 * np.arange(n)], R, "rock",
                      velocities_m_s=[0.2, 0.0, -1.0])
    return sim


def test_body_is_pushed_down_and_recorded():
    body = SpringMountedBody(30.0, 2e5, 50.0, record=True)
    sim = _system(body)
    sim.initialise()
    sim.advance(steps=600)
    rec = sim.tracker("plate")
    off = sim.mesh_offset_m("plate")
    assert off[2] < 0.0 and off[0] == 0.0 and off[1] == 0.0  # along the axis only
    assert off[2] == pytest.approx(body.displacement_m, abs=1e-15)
    assert rec.offset_m.shape == (rec.time_s.size, 3)
    assert rec.offset_m[-1, 2] == pytest.approx(off[2], abs=1e-15)
    h = body.history()
    assert h["time_s"].size == 601  # the initial load and every step
    assert h["force_N"].min() < 0.0  # the spheres push the plate down (force ON the plate)
    # the vertices moved with the body
    assert sim.mesh_vertices_m("plate")[:, 2] == pytest.approx(np.full(4, off[2]), abs=1e-15)


def test_offset_on_prescribed_motion_and_fixed_mesh():
    sim = _system(Translation(velocity_m_s=(0.0, 0.0, -0.5)))
    sim.initialise()
    sim.advance(steps=100, callback_every=30)
    rec = sim.tracker("plate")
    assert sim.mesh_offset_m("plate") == pytest.approx([0, 0, -0.5 * 100 * 2e-5], abs=1e-12)
    assert rec.offset_m[:, 2] == pytest.approx(-0.5 * rec.time_s, abs=1e-12)
    fixed = _system(None)
    fixed.initialise()
    fixed.advance(steps=10)
    assert np.all(fixed.mesh_offset_m("plate") == 0.0)
    assert np.all(fixed.tracker("plate").offset_m == 0.0)


def test_checkpoint_resumes_bit_for_bit(tmp_path):
    ref = _system(SpringMountedBody(30.0, 2e5, 50.0))
    ref.initialise()
    ref.advance(steps=900)
    a = _system(SpringMountedBody(30.0, 2e5, 50.0))
    a.initialise()
    a.advance(steps=400)
    a.save_checkpoint(tmp_path / "c.npz")
    b = DemSystem.load_checkpoint(tmp_path / "c.npz")
    b.advance(steps=500)
    assert np.array_equal(b.positions_m, ref.positions_m)
    assert np.array_equal(b.velocities_m_s, ref.velocities_m_s)
    assert np.array_equal(b.mesh_offset_m("plate"), ref.mesh_offset_m("plate"))
    body_b = b._meshes[0].motion
    assert np.array_equal(body_b.state(), ref._meshes[0].motion.state())
    rb, rr = b.tracker("plate"), ref.tracker("plate")
    assert np.array_equal(rb.force_N, rr.force_N)
    assert np.array_equal(rb.offset_m, rr.offset_m)


def test_coupling_interval_of_several_steps_resumes(tmp_path):
    """A body updated every 7 steps, the runs cut at steps that are not multiples of 7."""
    ref = _system(SpringMountedBody(30.0, 2e5, 50.0, coupling_steps=7))
    ref.initialise()
    ref.advance(steps=500, callback_every=123)
    a = _system(SpringMountedBody(30.0, 2e5, 50.0, coupling_steps=7))
    a.initialise()
    a.advance(steps=250)
    a.save_checkpoint(tmp_path / "c.npz")
    b = DemSystem.load_checkpoint(tmp_path / "c.npz")
    b.advance(steps=250)
    assert np.array_equal(b.positions_m, ref.positions_m)
    assert np.array_equal(b.mesh_offset_m("plate"), ref.mesh_offset_m("plate"))


def test_free_oscillation_of_the_mount():
    """No particle touches the plate: the body given a velocity oscillates at √(K/M)
    (velocity Verlet's frequency error (ω dt)²/24 ≈ 1e-7 here)."""
    body = SpringMountedBody(10.0, 1e4, 0.0, record=True)
    sim = _system(body, n=1, z0=5.0)  # far above the plate for the whole run
    sim.initialise()
    body.set_velocity(0.1)
    omega = math.sqrt(1e4 / 10.0)
    sim.advance(duration_s=0.25 * 2 * math.pi / omega)
    h = body.history()
    assert np.abs(h["displacement_m"]).max() == pytest.approx(0.1 / omega, rel=1e-4)


def test_refusals():
    with pytest.raises(InputError, match="mass_kg"):
        SpringMountedBody(0.0, 1.0, 0.0)
    with pytest.raises(InputError, match="axis"):
        SpringMountedBody(1.0, 1.0, 0.0, axis=(0, 0, 0))
    with pytest.raises(InputError, match="coupling_steps"):
        SpringMountedBody(1.0, 1.0, 0.0, coupling_steps=0)
    stiff = _system(SpringMountedBody(1e-3, 1e9, 0.0))
    with pytest.raises(InputError, match="stiffness_N_m"):
        stiff.initialise()
    body = SpringMountedBody(30.0, 2e5, 0.0)
    sim = _system(body)
    with pytest.raises(InputError, match="already"):
        sim.add_mesh("plate2", *PLATE, material="rock", motion=body)
    sim.initialise()
    with pytest.raises(InputError, match="coupled"):
        sim.set_motion("plate", Translation(velocity_m_s=(0, 0, 1.0)))


def test_a_coupled_plane_is_refused_with_the_mesh_way_named():
    sim = DemSystem(DemSettings(dt_s=2e-5, verbose=False))
    sim.add_material(LinearMaterial("rock", 2700.0, 1e6, 5e5, 0.5, damping_ratio=0.3))
    with pytest.raises(InputError, match="add_mesh"):
        sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock",
                      motion=SpringMountedBody(1.0, 1.0, 0.0))


def test_protocol_is_abstract():
    with pytest.raises(NotImplementedError):
        CoupledMotion().coupling_steps(1e-5)


def test_carry_with_mesh_keeps_resting_spheres_in_place_on_the_body():
    """A body moved outside the DEM takes the spheres resting on it along: their places
    relative to the body, their velocities relative to its velocity field, and the load
    on the body are what they were (a rigid translation of the whole contact set)."""
    body = SpringMountedBody(30.0, 2e5, 50.0)
    sim = _system(body, z0=R - 1e-4)
    sim.initialise()
    sim.advance(steps=4000)  # the spheres come to rest on the plate
    old_row = body.poses(np.array([sim.time_s]))[0]
    # carried without a move first: the forces re-evaluated with the full-step velocities
    # (the engine's last forces saw the half-step ones: the damping terms differ)
    sim.carry_with_mesh("plate", np.arange(sim.n_particles), old_row)
    p0, v0 = sim.positions_m.copy(), sim.velocities_m_s.copy()
    f0 = sim.current_wall_forces_N()["plate"].copy()
    off0 = sim.mesh_offset_m("plate").copy()
    st = body.state()
    st[1] -= 0.004   # the body 4 mm lower and moving up at 0.05 m/s
    st[2] = 0.05
    body.set_state(st)
    sim.carry_with_mesh("plate", np.arange(sim.n_particles), old_row)
    moved = sim.mesh_offset_m("plate") - off0
    # the vertices and every sphere moved by the body's translation
    assert moved == pytest.approx([0.0, 0.0, -0.004], abs=1e-12)
    assert sim.positions_m - p0 == pytest.approx(np.tile(moved, (3, 1)), abs=1e-12)
    # velocities: the old relative part on the new field (0.05 m/s up, the old one
    # whatever the body's oscillation had then)
    dv = 0.05 - old_row[POSE_VC + 2]
    assert sim.velocities_m_s - v0 == pytest.approx(np.tile([0, 0, dv], (3, 1)), abs=1e-12)
    # the same overlaps and relative velocities: the same load on the body (round-off)
    f1 = sim.current_wall_forces_N()["plate"]
    assert f1 == pytest.approx(f0, rel=1e-9, abs=1e-9 * abs(f0[2]))
    with pytest.raises(InputError, match="moving or coupled"):
        fixed = _system(None)
        fixed.initialise()
        fixed.carry_with_mesh("plate", [0], old_row)
