"""Walls: a mesh floor of many triangles acts exactly as the analytic plane; one-step
tangential-force probe; energy conservation of frictionless elastic collisions.

Oracles: static equilibrium (force = m g); the incremental tangential spring
F_t = k_t v dt capped at mu F_n (Cundall & Strack 1979; the one-step probe of
reference/dem-engines-notes.md section 4: 3,000 N for k_t = 3e7 N/m, 2 m/s, dt = 5e-5 s);
velocity Verlet conserves energy of a conservative system.

Every test runs on both DEM backends (numba, and warp on Warp's CPU device: issue 18). The
warp case of the long runs (rolling across the mesh, 30,000 steps; energy, 10^5 steps;
rolling resistance, 85,000 steps a kind) is marked slow: Warp launches its kernels from
Python at every step, 0.3-0.6 ms of CPU a step for 1-20 spheres on the CPU device, so
these took 18, 59 and 24-26 s of CPU against 0.3, 1.6 and 1.0-1.2 s on numba (2-core AMD
EPYC, 2026-12-17).
"""

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial, rectangle_mesh

from dem_backends import BACKENDS, settings_kwargs, warp_slow

R, RHO = 0.1, 2739.0
M = RHO * 4 / 3 * math.pi * R ** 3


def _system(backend, dt=2e-5, gravity=(0, 0, -9.81), friction=0.5, zeta=0.3, **kw):
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=gravity, verbose=False, n_threads=1,
                                record_every=1, steps_per_call=10 ** 6,
                                **settings_kwargs(backend), **kw))
    sim.add_material(LinearMaterial("rock", RHO, 5e7, 3e7, friction, damping_ratio=zeta))
    return sim


def _floor(sim, kind):
    if kind == "plane":
        sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")
    else:  # 12 x 12 cells of alternating diagonals: 288 triangles, 1 m square
        v, f = rectangle_mesh((-0.5, -0.5, 0), (1, 0, 0), (0, 1, 0), 12, 12)
        sim.add_mesh("floor", v, f, material="rock")


@pytest.mark.parametrize("xy", [(0.013, 0.021),          # inside a face
                                (1 / 12 * 0.0, 0.03),    # on an edge
                                (0.0, 0.0),              # on a vertex shared by 8 triangles
                                (1 / 12, 1 / 12)])       # on a vertex shared by 4 triangles
@pytest.mark.parametrize("backend", BACKENDS)
def test_resting_sphere_mesh_equals_plane(backend, xy):
    res = {}
    for kind in ("plane", "mesh"):
        sim = _system(backend)
        sim.add_particles([[xy[0], xy[1], R - 1e-5]], [R], "rock")
        _floor(sim, kind)
        sim.initialise()
        sim.advance(duration_s=0.1)
        res[kind] = (sim.tracker("floor").force_N[-1], sim.positions_m[0])
    assert -res["mesh"][0][2] == pytest.approx(M * 9.81, rel=1e-6)
    assert np.allclose(res["mesh"][0], res["plane"][0], rtol=1e-9, atol=1e-6)
    assert np.allclose(res["mesh"][1], res["plane"][1], rtol=0, atol=1e-12)


@pytest.mark.parametrize("backend", warp_slow)
def test_rolling_across_triangles_feels_the_plane(backend):
    """A sphere launched across 288 triangles (with friction) rolls exactly as on a plane."""
    out = {}
    for kind in ("plane", "mesh"):
        sim = _system(backend, friction=0.6)
        sim.add_particles([[-0.4, -0.31, R - 2e-5]], [R], "rock", velocities_m_s=[[1.5, 0.9, 0]])
        _floor(sim, kind)
        sim.initialise()
        sim.advance(duration_s=0.3)
        out[kind] = (sim.tracker("floor").force_N, sim.positions_m[0],
                     sim.angular_velocities_rad_s[0])
    fm, fp_ = out["mesh"][0], out["plane"][0]
    # it crossed many triangle edges and vertices
    assert out["mesh"][1][0] - (-0.4) > 0.25  # > 3 cells of 1/12 m: many edges crossed
    scale = M * 9.81
    assert np.max(np.abs(fm - fp_)) < 1e-6 * scale  # no jumps at shared edges
    assert np.allclose(out["mesh"][1], out["plane"][1], atol=1e-9)
    assert np.allclose(out["mesh"][2], out["plane"][2], atol=1e-6)


@pytest.mark.parametrize("kind", ["plane", "mesh"])
@pytest.mark.parametrize("backend", BACKENDS)
def test_one_step_tangential_probe(backend, kind):
    dt, v, kt, mu = 5e-5, 2.0, 3e7, 0.65
    for delta, capped in ((1e-3, False), (1e-5, True)):
        sim = _system(backend, dt=dt, gravity=(0, 0, 0), friction=mu, zeta=0.0)
        sim.add_particles([[0.01, 0.02, R - delta]], [R], "rock", velocities_m_s=[[v, 0, 0]])
        _floor(sim, kind)
        sim.initialise()
        sim.advance(steps=1)
        f = sim.tracker("floor").force_N[0]   # force ON the floor
        fn = -f[2]
        ft = f[0]
        if capped:
            assert ft == pytest.approx(mu * fn, rel=1e-9)
            assert kt * v * dt > mu * fn
        else:
            assert ft == pytest.approx(kt * v * dt, rel=1e-9)  # 3,000 N
            assert ft == pytest.approx(3000.0, rel=1e-9)
        # the friction torque on the sphere: -r n x F_t, F_t on the sphere = -ft along x
        assert sim.forces_N[0, 0] == pytest.approx(-ft, rel=1e-12)


@pytest.mark.parametrize("backend", warp_slow)
def test_energy_conserved_frictionless_elastic(backend):
    """20 spheres in a box, no friction, damping or gravity: E conserved to 1e-4 over 1e5 steps."""
    rng = np.random.default_rng(7)
    period = 2 * math.pi * math.sqrt(M / 2 / 5e7)
    sim = _system(backend, dt=period / 200, gravity=(0, 0, 0), friction=0.0, zeta=0.0)
    g = np.arange(3) * 0.3 + 0.2
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    pos = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)[:20]
    sim.add_particles(pos, R, "rock", velocities_m_s=rng.normal(0, 1.0, (20, 3)))
    for name, p, n in (("x0", (0, 0, 0), (1, 0, 0)), ("x1", (0.9, 0, 0), (-1, 0, 0)),
                       ("y0", (0, 0, 0), (0, 1, 0)), ("y1", (0, 0.9, 0), (0, -1, 0)),
                       ("z0", (0, 0, 0), (0, 0, 1)), ("z1", (0, 0, 0.9), (0, 0, -1))):
        sim.add_plane(name, p, n, "rock")
    sim.initialise()

    def energy(s):
        x, r = s.positions_m, s.radii_m
        pe = 0.0
        d = np.linalg.norm(x[:, None] - x[None], axis=2)
        ov = (r[:, None] + r[None] - d)[np.triu_indices(len(r), 1)]
        pe += 0.5 * 5e7 * np.sum(ov[ov > 0] ** 2)
        for k in range(3):
            for w in (x[:, k] - r, 0.9 - x[:, k] - r):
                pe += 0.5 * 5e7 * np.sum(w[w < 0] ** 2)
        return s.kinetic_energy_J(rotational=True) + pe

    e0 = energy(sim)
    sim.advance(steps=100_000)
    n_collisions_lower_bound = sim.neighbour_rebuilds  # rebuilds: many contacts happened
    assert n_collisions_lower_bound > 10
    assert energy(sim) == pytest.approx(e0, rel=1e-4)


@pytest.mark.parametrize("kind", ["plane", "mesh"])
@pytest.mark.parametrize("backend", warp_slow)
def test_rolling_resistance_on_a_wall_decelerates_at_five_sevenths_mu_r_g(backend, kind):
    """Constant-torque rolling resistance M_r = mu_r R |F_n| on a wall contact.

    A sphere rolling without slip loses KE = (1/2)(7/5) m v^2 at the rate M_r omega =
    mu_r m g v, so it decelerates at a = (5/7) mu_r g (energy balance; e.g. Ai et al. 2011,
    Powder Technol. 206, model A) until it stops, and then stays at rest.
    """
    mu_r, v0, g = 0.1, 1.0, 9.81
    sim = DemSystem(DemSettings(dt_s=2e-5, verbose=False, n_threads=1, record_every=100,
                                rolling=True, steps_per_call=10 ** 6,
                                **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", RHO, 5e7, 3e7, 0.6, damping_ratio=0.3,
                                    rolling_friction=mu_r))
    z0 = R - M * g / 5e7  # at its static overlap: no bounce
    sim.add_particles([[-0.45, 0.01, z0]], [R], "rock", velocities_m_s=[[v0, 0, 0]],
                      angular_velocities_rad_s=[[0.0, v0 / R, 0.0]])  # rolling: w_y = v / R
    _floor(sim, kind)
    sim.initialise()
    sim.advance(duration_s=0.5)
    a = 5.0 / 7.0 * mu_r * g
    assert sim.velocities_m_s[0, 0] == pytest.approx(v0 - a * 0.5, rel=0.01)
    assert sim.positions_m[0, 0] - (-0.45) == pytest.approx(v0 * 0.5 - a * 0.125, rel=0.01)
    sim.advance(duration_s=1.2)  # past the stop at v0 / a = 1.43 s
    assert abs(sim.velocities_m_s[0, 0]) < 0.01 * v0
