"""Discharge of a flat-bottomed silo follows Beverloo's law W = C rho_b sqrt(g) (D - k d)^(5/2).

Beverloo, Leniger & van de Velde, Chem. Eng. Sci. 15:260 (1961); form and validity as in
Mankoc et al., Granular Matter 9 (2007); C about 0.55-0.65, k about 1.5 for spheres
(Nedderman 1992) -- reference/physics-and-equipment-notes.md section 3.3. Asserted: the
fitted C over several orifice sizes lies in 0.5-0.7.

A square silo 0.22 m wide, filled above 1.2 widths with about 14,000 spheres d = 1 cm,
and orifices D/d = 5-8 (silo width > 2.5 D) keep this test to minutes (slow). Obtained on
2026-12-13: C = 0.567, k = 1.65, rho_b = 1340 kg/m3. A smaller silo (0.16 m, D/d = 4-7,
width / D down to 2.3, intermittent flow at D/d = 4) gave C = 0.42-0.49: outside the law's
validity conditions.
"""

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial, fill_box, rectangle_mesh
from hislo.dem.geometry import disc_with_hole_mesh

RHO, R_MIN, R_MAX = 2500.0, 0.0045, 0.0055
D_MEAN = R_MIN + R_MAX
L = 0.22
KN = 2e4


def _material():
    return LinearMaterial("beads", RHO, KN, 0.8 * KN, 0.5, damping_ratio=0.3,
                          rolling_friction=0.05)


def _settings(**kw):
    base = dict(dt_s=5e-5, verbose=False, rolling=True, skin_m=0.002, record_every=20,
                steps_per_call=2000, domain_min_m=(-0.1, -0.1, -2.0),
                domain_max_m=(L + 0.1, L + 0.1, 1.0))
    base.update(kw)
    return DemSettings(**base)


def _walls(sim):
    for name, p, n in (("x0", (0, 0, 0), (1, 0, 0)), ("x1", (L, 0, 0), (-1, 0, 0)),
                       ("y0", (0, 0, 0), (0, 1, 0)), ("y1", (0, L, 0), (0, -1, 0))):
        sim.add_plane(name, p, n, "beads")


def settled_bed():
    sim = DemSystem(_settings(local_damping=0.4))
    sim.add_material(_material())
    pos, rad = fill_box((0, 0, 0), (L, L, 1.0), 18.0, RHO, radius_range_m=(R_MIN, R_MAX), seed=4)
    sim.add_particles(pos, rad, "beads")
    _walls(sim)
    sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "beads")
    sim.initialise()
    sim.settle(max_duration_s=1.5, kinetic_energy_J=1e-5)
    x = sim.positions_m
    top = np.percentile(x[:, 2] + sim.radii_m, 97)
    rho_b = float(sim.masses_kg.sum()) / (L * L * top)
    return x, sim.radii_m, rho_b, top


def discharge_rate(x, r, d_orifice):
    sim = DemSystem(_settings())
    sim.add_material(_material())
    sim.add_particles(x, r, "beads")
    _walls(sim)
    v, f = disc_with_hole_mesh((L / 2, L / 2, 0), L / 2, d_orifice / 2, n_around=64)
    sim.add_mesh("floor", v, f, material="beads")
    sim.add_plane("catch", (0, 0, -1.5), (0, 0, 1), "beads")
    sim.initialise()
    sim.advance(duration_s=0.15)  # start-up transient
    out0 = float(sim.masses_kg[sim.positions_m[:, 2] < -0.02].sum())
    t0 = sim.time_s
    sim.advance(duration_s=0.35)
    out1 = float(sim.masses_kg[sim.positions_m[:, 2] < -0.02].sum())
    return (out1 - out0) / (sim.time_s - t0)


@pytest.mark.slow
def test_beverloo_constant_in_range():
    x, r, rho_b, top = settled_bed()
    # validity (Mankoc et al. 2007): fill height above about 1.2 silo widths, so that the
    # rate does not depend on it (Janssen saturation)
    assert top > 1.2 * L
    sizes = np.array([5.0, 6.0, 7.0, 8.0]) * D_MEAN
    w = np.array([discharge_rate(x, r, d) for d in sizes])
    assert np.all(np.diff(w) > 0)
    slope, intercept = np.polyfit(sizes, w ** 0.4, 1)
    c = slope ** 2.5 / (rho_b * math.sqrt(9.81))
    k = -intercept / slope / D_MEAN
    print(f"Beverloo fit: C = {c:.3f}, k = {k:.2f}, rho_b = {rho_b:.0f} kg/m3, W = {w}")
    assert 0.5 <= c <= 0.7
