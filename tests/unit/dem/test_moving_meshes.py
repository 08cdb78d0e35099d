"""Prescribed mesh motion: poses, wall velocity at the contact, torque about the hinge."""

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, Fixed, Rotation, Translation, rectangle_mesh
from hislo.dem.motion import rotation_matrices
from hislo.errors import InputError

from .conftest import rock

R, RHO = 0.1, 2739.0
M = RHO * 4 / 3 * math.pi * R ** 3


def _sim(**kw):
    s = dict(dt_s=2e-5, verbose=False, n_threads=1, record_every=1, steps_per_call=10 ** 6)
    s.update(kw)
    sim = DemSystem(DemSettings(**s))
    sim.add_material(rock(damping_ratio=0.5))
    return sim


def test_rotation_pose_and_rate_from_table_and_callable():
    rot_c = Rotation(axis=(0, 1, 0), point_m=(1, 0, 2), angle_rad=lambda t: 0.3 * t ** 2)
    rot_t = Rotation(axis=(0, 2, 0), point_m=(1, 0, 2), angle_table=([0, 1, 2], [0, 0.3, 1.2]))
    t = np.array([1.0, 1.5])
    pc, pt = rot_c.poses(t), rot_t.poses(t)
    Rm = rotation_matrices(np.array([0, 1.0, 0]), np.array([0.3, 0.675]))
    assert np.allclose(pc[:, :9].reshape(-1, 3, 3), Rm)
    assert np.allclose(pc[:, 12:15], [[0, 0.6, 0], [0, 0.9, 0]], atol=1e-6)  # d(theta)/dt
    assert np.allclose(pt[1, 12:15], [0, 0.9, 0])      # table slope on [1, 2]
    # the hinge point does not move
    p = np.array([1, 0, 2.0])
    assert np.allclose(pc[:, :9].reshape(-1, 3, 3) @ p + pc[:, 9:12], p)


def test_motion_argument_errors():
    with pytest.raises(InputError, match="exactly one"):
        Rotation(axis=(0, 1, 0))
    with pytest.raises(InputError, match="increasing"):
        Rotation(angle_table=([0, 0], [0, 1])).poses(np.array([0.5]))
    with pytest.raises(InputError, match="exactly one"):
        Translation()


def test_lifting_floor_carries_the_sphere_and_feels_its_weight():
    sim = _sim()
    v, f = rectangle_mesh((-0.5, -0.5, 0), (1, 0, 0), (0, 1, 0), 4, 4)
    sim.add_mesh("lift", v, f, material="rock", motion=Translation(velocity_m_s=(0, 0, 0.5)))
    sim.add_particles([[0.05, 0.02, R - 1e-5]], [R], "rock")
    sim.initialise()
    sim.advance(duration_s=0.3)
    assert sim.velocities_m_s[0, 2] == pytest.approx(0.5, abs=1e-3)
    assert sim.mesh_vertices_m("lift")[:, 2] == pytest.approx(np.full(25, 0.15))
    rec = sim.tracker("lift")
    assert -rec.force_N[-1, 2] == pytest.approx(M * 9.81, rel=1e-3)


def test_door_torque_about_hinge_then_opening_releases_the_sphere():
    # a 1 m door along +x hinged on the y axis at the origin; it opens (rotates +y) at 0.1 s
    v, f = rectangle_mesh((0, -0.5, 0), (1, 0, 0), (0, 1, 0), 6, 6)
    door = Rotation(axis=(0, 1, 0), point_m=(0, 0, 0), angle_rad=lambda t: 2.0 * t,
                    start_s=0.1)
    sim = _sim()
    sim.add_mesh("door", v, f, material="rock", motion=door)
    sim.add_particles([[0.5, 0.0, R - 1e-5]], [R], "rock")
    sim.initialise()
    sim.advance(duration_s=0.1)
    rec = sim.tracker("door")
    assert -rec.force_N[-1, 2] == pytest.approx(M * 9.81, rel=1e-3)
    # torque of the weight about the hinge: r x F = (0.5, 0, 0) x (0, 0, -m g)
    assert rec.torque_N_m[-1] == pytest.approx([0, 0.5 * M * 9.81, 0], rel=1e-3, abs=1e-3)
    sim.advance(duration_s=0.2)
    theta = 2.0 * 0.2
    assert sim.mesh_vertices_m("door")[:, 2].min() == pytest.approx(-math.sin(theta), rel=1e-9)
    assert np.all(np.abs(sim.tracker("door").force_N[-50:]) < 1e-9)  # sphere left the door


def test_rotating_paddle_pushes_sphere_at_wall_speed():
    """A vertical paddle turning about z at 2 rad/s hits a sphere 0.5 m from the axis."""
    omega = 2.0
    v, f = rectangle_mesh((0, 0, 0), (1, 0, 0), (0, 0, 0.4), 4, 2)
    sim = _sim(gravity_m_s2=(0, 0, 0))
    sim.add_mesh("paddle", v, f, material="rock",
                 motion=Rotation(axis=(0, 0, 1), point_m=(0, 0, 0), angle_rad=lambda t: omega * t))
    sim.add_particles([[0.5, 0.1 + 0.01, 0.2]], [R], "rock")
    sim.initialise()
    sim.advance(duration_s=0.2)
    vy = sim.velocities_m_s[0, 1]
    # hit at about omega * 0.5 m = 1 m/s: leaves faster than the wall, slower than 2x
    assert omega * 0.5 < vy < 2 * omega * 0.55
    assert sim.tracker("paddle").peak_force_magnitude_N() > 0


def test_parts_sum_to_whole_mesh():
    from hislo.dem import open_box_mesh

    v, f, parts = open_box_mesh((0, 0, 0), (0.6, 0.6, 0.6), n_per_side=2)
    sim = _sim(dt_s=5e-5)
    sim.add_mesh("box", v, f, material="rock", parts=parts, motion=Fixed())
    rng = np.random.default_rng(1)
    g = np.array([0.12, 0.3, 0.48])
    X, Y, Z = np.meshgrid(g, g, g + 0.02, indexing="ij")
    sim.add_particles(np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1), 0.09, "rock",
                      velocities_m_s=rng.normal(0, 0.5, (27, 3)))
    sim.initialise()
    sim.advance(duration_s=0.2)
    whole = sim.tracker("box").force_N
    total = sum(sim.tracker("box", part=p).force_N for p in parts)
    assert np.allclose(whole, total, rtol=1e-9, atol=1e-6)
    assert sorted(sim.tracker_names()) == sorted(["box"] + [f"box/{p}" for p in parts])


def test_trimesh_object_and_stl_file_accepted(tmp_path):
    import trimesh

    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))  # centred on the origin
    box.export(tmp_path / "box.stl")
    for mesh in (box, str(tmp_path / "box.stl")):
        sim = _sim()
        sim.add_mesh("box", mesh, material="rock")
        sim.add_particles([[0.1, 0.05, -0.5 + R - 1e-5]], [R], "rock")
        sim.initialise()
        sim.advance(duration_s=0.05)
        assert -sim.tracker("box").force_N[-1, 2] == pytest.approx(M * 9.81, rel=1e-3)
