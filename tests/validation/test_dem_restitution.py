"""Single normal collisions in the DEM engine: the restitution asked for is delivered.

Oracle: the coefficient of restitution e given to ``LinearMaterial(restitution=e)`` or
``HertzMindlinMaterial(restitution=e)`` is the ratio of separation to approach speed of
one normal collision, under both ``DemSettings.no_tension`` settings, for two spheres of
unequal mass (two materials of equal e, mass ratio 23), a sphere on a plane and a sphere
on a triangle mesh (issue 11.1; conversions of docs/dem.md "Restitution"). Tolerance
0.5 % (the issue's): the time step is 1/400 of the shorter of the contact half-period
and the dashpot time m_eff/c_n, where the engine's first-order time-step error is below
0.1 % (measured, docs/dem.md).

The second test keeps the contact-time oracle t_c = π/ω_d of the tension-allowed linear
law (Itasca PFC 7 "Linear Contact Model: Calibrating the Normal Critical Damping Ratio";
notes §3.2).
"""

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, HertzMindlinMaterial, LinearMaterial
from hislo.dem.geometry import rectangle_mesh
from hislo.dem.materials import damping_ratio_from_restitution

from dem_backends import BACKENDS, settings_kwargs, warp_slow

R, RHO, KN = 0.1, 2739.0, 5e7
E_MOD, NU = 5e9, 0.25
V0 = 1.0
STEPS_PER_TIME_SCALE = 400
FAST_E = [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95]
GEOMETRIES = ["sphere-sphere", "sphere-plane", "sphere-mesh"]


def _mass(r, rho):
    return rho * 4.0 / 3.0 * math.pi * r ** 3


def _materials(model, e):
    if model == "linear":
        return [LinearMaterial(n, rho, KN, 0.6 * KN, 0.5, restitution=e)
                for n, rho in (("rock", RHO), ("steel", 7850.0))]
    return [HertzMindlinMaterial(n, rho, E_MOD, NU, 0.5, restitution=e)
            for n, rho in (("rock", RHO), ("steel", 7850.0))]


def _time_step_s(model, e, no_tension, meff, reff):
    """1/400 of the shorter of the contact half-period and the dashpot time [s]."""
    zeta = damping_ratio_from_restitution(e, no_tension=no_tension)
    if model == "linear":
        half_period = math.pi * math.sqrt(meff / KN)
    else:  # Hertz contact duration at V0 (Johnson 1985), E* of two equal materials
        e_star = E_MOD / (2.0 * (1.0 - NU ** 2))
        half_period = 2.868 * (meff ** 2 / (reff * e_star ** 2 * V0)) ** 0.2
    dashpot = half_period / (2.0 * math.pi * zeta) if zeta > 0 else math.inf
    return min(half_period, dashpot) / STEPS_PER_TIME_SCALE


def _system(model, e, no_tension, meff, reff, backend):
    dt = _time_step_s(model, e, no_tension, meff, reff)
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0, 0, 0), no_tension=no_tension,
                                contact_model=model, verbose=False, n_threads=1,
                                steps_per_call=10 ** 6, force_dt=True,
                                **settings_kwargs(backend)))
    for m in _materials(model, e):
        sim.add_material(m)
    return sim


def _run_until_apart(sim, apart, chunk_steps):
    for _ in range(200):
        sim.advance(steps=chunk_steps)
        if apart(sim):
            return
    raise AssertionError("the bodies did not separate")


def collide(model, geometry, e, no_tension, backend="numba"):
    """Restitution delivered by one normal collision [-]."""
    if geometry == "sphere-sphere":
        r2 = 2.0 * R
        m1, m2 = _mass(R, RHO), _mass(r2, 7850.0)
        sim = _system(model, e, no_tension, m1 * m2 / (m1 + m2), R * r2 / (R + r2), backend)
        sim.add_particles([[0.0, 0.0, 0.0]], [R], "rock", velocities_m_s=[[V0, 0, 0]])
        sim.add_particles([[R + r2, 0.0, 0.0]], [r2], "steel",
                          velocities_m_s=[[0, 0, 0]])
        sim.initialise()
        _run_until_apart(sim, lambda s: np.diff(s.positions_m[:, 0])[0] > R + r2, 500)
        v = sim.velocities_m_s[:, 0]
        assert sim.velocities_m_s[:, 1:] == pytest.approx(0.0, abs=1e-12)
        return (v[1] - v[0]) / V0
    sim = _system(model, e, no_tension, _mass(R, RHO), R, backend)
    if geometry == "sphere-plane":
        sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "steel")
    else:  # 4 x 4 x 2 triangles; the sphere lands inside a face, off every edge
        v, f = rectangle_mesh((-1.0, -1.0, 0.0), (2.0, 0, 0), (0, 2.0, 0), 4, 4)
        sim.add_mesh("floor", v, f, material="steel")
    sim.add_particles([[0.13, 0.31, R]], [R], "rock", velocities_m_s=[[0, 0, -V0]])
    sim.initialise()
    _run_until_apart(sim, lambda s: s.positions_m[0, 2] > R, 500)
    assert sim.velocities_m_s[0, :2] == pytest.approx(0.0, abs=1e-12)
    return sim.velocities_m_s[0, 2] / V0


@pytest.mark.parametrize("no_tension", [True, False], ids=["no_tension", "tension"])
@pytest.mark.parametrize("geometry", GEOMETRIES)
@pytest.mark.parametrize("e", FAST_E)
@pytest.mark.parametrize("backend", BACKENDS)
def test_linear_restitution_delivered(backend, e, geometry, no_tension):
    assert collide("linear", geometry, e, no_tension, backend) == pytest.approx(e, rel=5e-3)


@pytest.mark.parametrize("no_tension", [True, False], ids=["no_tension", "tension"])
@pytest.mark.parametrize("geometry", GEOMETRIES)
@pytest.mark.parametrize("e", FAST_E)
@pytest.mark.parametrize("backend", BACKENDS)
def test_hertz_mindlin_restitution_delivered(backend, e, geometry, no_tension):
    assert collide("hertz_mindlin", geometry, e, no_tension, backend) == pytest.approx(
        e, rel=5e-3)


@pytest.mark.slow
@pytest.mark.parametrize("model", ["linear", "hertz_mindlin"])
@pytest.mark.parametrize("no_tension", [True, False], ids=["no_tension", "tension"])
@pytest.mark.parametrize("geometry", GEOMETRIES)
@pytest.mark.parametrize("backend", BACKENDS)
def test_restitution_delivered_dense_sweep(backend, model, geometry, no_tension):
    """e = 0.05, 0.10, ..., 0.95 (19 values) for every law, setting and geometry."""
    es = np.round(np.arange(0.05, 0.951, 0.05), 2)
    got = np.array([collide(model, geometry, float(e), no_tension, backend) for e in es])
    assert np.max(np.abs(got / es - 1.0)) < 5e-3


@pytest.mark.parametrize("backend", BACKENDS)
def test_contact_time_with_tension(backend):
    """Two equal spheres, ζ = 0.3, no_tension=False: the overlap lasts t_c = π/ω_d (1 %)."""
    zeta, steps_per_contact = 0.3, 2000
    meff = _mass(R, RHO) / 2
    wn = math.sqrt(KN / meff)
    tc = math.pi / (wn * math.sqrt(1 - zeta ** 2))
    dt = tc / steps_per_contact
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0, 0, 0), no_tension=False,
                                verbose=False, n_threads=1, steps_per_call=10 ** 6,
                                **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", RHO, KN, 3e7, 0.0, damping_ratio=zeta))
    sim.add_particles([[-R, 0, 0], [R, 0, 0]], [R, R], "rock",
                      velocities_m_s=[[V0, 0, 0], [-V0, 0, 0]])
    sim.initialise()
    overlaps = []
    sim.advance(steps=int(1.2 * steps_per_contact), callback_every=1,
                callback=lambda s: overlaps.append(2 * R - np.ptp(s.positions_m[:, 0])))
    inside = np.flatnonzero(np.asarray(overlaps) > 0)
    # the contact starts at step 0; it ends between the last positive overlap and the next
    assert (inside[-1] + 1) * dt == pytest.approx(tc, rel=1e-2)
    assert inside.size == inside[-1] + 1  # one contact, no re-contact
