"""Small DEM systems shared by the unit tests."""

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial


def rock(**kw):
    base = dict(name="rock", density_kg_m3=2739.0, kn_N_m=5e7, kt_N_m=3e7, friction=0.65,
                damping_ratio=0.2)
    base.update(kw)
    return LinearMaterial(**base)


def small_bed(n_threads=1, seed=3, n_side=5, steps_per_call=1000, **settings):
    """A few dozen spheres dropped into a box of planes (random radii 0.08-0.12 m)."""
    rng = np.random.default_rng(seed)
    g = (np.arange(n_side) + 0.5) * 0.26
    X, Y, Z = np.meshgrid(g, g, g + 0.05, indexing="ij")
    pos = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1) + rng.uniform(-0.01, 0.01, (X.size, 3))
    rad = rng.uniform(0.08, 0.12, X.size)
    kw = dict(dt_s=5e-5, verbose=False, n_threads=n_threads, skin_m=0.02,
              steps_per_call=steps_per_call)
    kw.update(settings)
    sim = DemSystem(DemSettings(**kw))
    sim.add_material(rock())
    sim.add_particles(pos, rad, "rock", velocities_m_s=rng.normal(0, 0.5, (X.size, 3)))
    L = n_side * 0.26
    sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")
    sim.add_plane("x_lo", (0, 0, 0), (1, 0, 0), "rock")
    sim.add_plane("x_hi", (L, 0, 0), (-1, 0, 0), "rock")
    sim.add_plane("y_lo", (0, 0, 0), (0, 1, 0), "rock")
    sim.add_plane("y_hi", (0, L, 0), (0, -1, 0), "rock")
    return sim


@pytest.fixture
def bed_factory():
    return small_bed
