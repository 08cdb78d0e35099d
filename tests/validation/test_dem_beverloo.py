"""Discharge of a flat-bottomed silo follows Beverloo's law W = C rho_b sqrt(g) (D - k d)^(5/2).

Beverloo, Leniger & van de Velde, Chem. Eng. Sci. 15:260 (1961); form and validity as in
Mankoc et al., Granular Matter 9 (2007); C about 0.55-0.65, k 1.3-2.9 (about 1.5 for
spheres; Nedderman 1992) -- reference/physics-and-equipment-notes.md section 3.3.

A square silo 0.25 m wide (L = 25 d), filled to 1.23 widths with 19,700 spheres d = 1 cm
(Janssen saturation: the rate does not depend on the fill height above about 1.2 L), and
orifices D/d = 8, 9, 10 (L >= 2.5 D). The orifices are well above the jamming threshold of
spheres (D/d about 5): at D/d = 5 a run on one CPU flowed and on another (AMD EPYC,
2026-12-16) arched and stopped, a chaotic outcome and not physics, so the test no longer
depends on it. Each orifice starts from the same settled bed; the rate is the slope of the
discharged mass over 0.10-0.40 s (the flow is steady from about 0.05 s on; at most 2 kg of
the 26 kg leave, so the fill stays above 1.1 L).

Asserted (physics, for any trajectory): the flow is steady (no arch), the rate grows with D,
and Beverloo's law with constants inside the published ranges (C 0.55-0.65, k 1.3-2.9)
reproduces every measured rate to 10 %. C and k are asserted as a pair because a fit of both
over a narrow range of openings is ill-conditioned ("satisfactory only if a small range of
openings is considered", Mankoc 2007): the two constants trade against each other along a
valley, so the free fit moves far along it for a few per cent of noise in W. The 10 %: the
rate over 0.3 s differed by 1.5-7 % between the two runs below (the same bed settled 1.0 or
1.5 s: another trajectory), and the two 0.15 s halves of a window by 0-14 %: about 4 %
standard deviation, so 10 % is about 2.5 standard deviations on each orifice.

Measured on 2026-12-17, shared 2-vCPU AMD EPYC (load 6-9), seed 4: W = 2.29, 3.40,
4.70 kg/s, rho_b = 1350 kg/m3; best published pair C = 0.617, k = 2.00 (largest misfit
0.6 %); free fit C = 0.612, k = 1.98; the 0.15 s halves 2.30/2.30, 3.18/3.51, 4.67/4.76 kg/s;
15 min wall (0.87e9 sphere-steps, 10 % fewer than the D/d = 5-8 version). A longer
exploratory run (settled 1.5 s) gave W = 2.33, 3.66, 4.77 kg/s over the same window, best
pair C = 0.632, k = 1.95 (misfit 3.4 %), free fit C = 0.61, k = 1.90. The same test with
NUMBA_CPU_NAME=generic (no FMA): W = 2.38, 3.38, 4.80 kg/s, best pair C = 0.582, k = 1.80
(misfit 1.3 %), free fit C = 0.590, k = 1.82.

Runs on both DEM backends (issue 18: numba, and warp on Warp's CPU device), slow on both.
The warp case (2026-12-17, same machine, load about 3, seed 4): W = 2.34, 3.51, 4.84 kg/s,
rho_b = 1349 kg/m3, best published pair C = 0.647, k = 2.05 (largest misfit 1.0 %), free
fit C = 0.646, k = 2.05; 558 s of CPU (one thread), 9.1 min wall.
"""

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial, fill_box
from hislo.dem.geometry import disc_with_hole_mesh

from dem_backends import BACKENDS, settings_kwargs

RHO, R_MIN, R_MAX = 2500.0, 0.0045, 0.0055
D_MEAN = R_MIN + R_MAX
L = 0.25
KN = 2e4
FILL_KG = 26.0
ORIFICES_D = np.array([8.0, 9.0, 10.0]) * D_MEAN
SAMPLE_S, T_STEADY_S, T_END_S = 0.02, 0.10, 0.40
C_RANGE, K_RANGE = (0.55, 0.65), (1.3, 2.9)  # Nedderman (1992), physics notes 3.3
MISFIT = 0.10  # about 2.5 sigma of the rate over 0.3 s (module docstring)


def _material():
    return LinearMaterial("beads", RHO, KN, 0.8 * KN, 0.5, damping_ratio=0.3,
                          rolling_friction=0.05)


def _settings(backend, **kw):
    base = dict(**settings_kwargs(backend), dt_s=5e-5, verbose=False, rolling=True, skin_m=0.002, record_every=20,
                steps_per_call=2000, domain_min_m=(-0.1, -0.1, -2.0),
                domain_max_m=(L + 0.1, L + 0.1, 1.0))
    base.update(kw)
    return DemSettings(**base)


def _walls(sim):
    for name, p, n in (("x0", (0, 0, 0), (1, 0, 0)), ("x1", (L, 0, 0), (-1, 0, 0)),
                       ("y0", (0, 0, 0), (0, 1, 0)), ("y1", (0, L, 0), (0, -1, 0))):
        sim.add_plane(name, p, n, "beads")


def settled_bed(backend="numba", seed=4):
    sim = DemSystem(_settings(backend, local_damping=0.4))
    sim.add_material(_material())
    pos, rad = fill_box((0, 0, 0), (L, L, 1.0), FILL_KG, RHO, porosity=0.72,
                        radius_range_m=(R_MIN, R_MAX), seed=seed)
    sim.add_particles(pos, rad, "beads")
    _walls(sim)
    sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "beads")
    sim.initialise()
    sim.settle(max_duration_s=1.0, kinetic_energy_J=1e-5)
    x = sim.positions_m
    top = np.percentile(x[:, 2] + sim.radii_m, 97)
    rho_b = float(sim.masses_kg.sum()) / (L * L * top)
    return x, sim.radii_m, rho_b, top


def discharged_mass(x, r, d_orifice, backend="numba"):
    """Times [s] and mass below the orifice [kg] every SAMPLE_S up to T_END_S."""
    sim = DemSystem(_settings(backend))
    sim.add_material(_material())
    sim.add_particles(x, r, "beads")
    _walls(sim)
    v, f = disc_with_hole_mesh((L / 2, L / 2, 0), L / 2, d_orifice / 2, n_around=64)
    sim.add_mesh("floor", v, f, material="beads")
    sim.add_plane("catch", (0, 0, -1.5), (0, 0, 1), "beads")
    sim.initialise()
    t, m = [], []
    while sim.time_s < T_END_S - 1e-9:
        sim.advance(duration_s=SAMPLE_S)
        t.append(sim.time_s)
        m.append(float(sim.masses_kg[sim.positions_m[:, 2] < -0.02].sum()))
    return np.array(t), np.array(m)


def rate(t, m, t0, t1):
    """Least-squares slope of the discharged mass over [t0, t1] [kg/s]."""
    sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    return float(np.polyfit(t[sel], m[sel], 1)[0])


def best_published_misfit(w, rho_b):
    """Smallest, over (C, k) in the published ranges, of the largest relative misfit
    |W_measured / W_Beverloo - 1| over the orifices; and that (C, k)."""
    cs, ks = np.linspace(*C_RANGE, 101), np.linspace(*K_RANGE, 161)
    c, k = np.meshgrid(cs, ks, indexing="ij")
    gap = np.clip(ORIFICES_D[None, None, :] - k[..., None] * D_MEAN, 1e-9, None)
    pred = c[..., None] * rho_b * math.sqrt(9.81) * gap ** 2.5
    err = np.max(np.abs(w / pred - 1.0), axis=-1)
    i = np.unravel_index(np.argmin(err), err.shape)
    return float(err[i]), float(c[i]), float(k[i])


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
def test_beverloo_law_with_published_constants(backend):
    x, r, rho_b, top = settled_bed(backend)
    # validity (Mankoc et al. 2007): fill height above about 1.2 silo widths
    assert top > 1.2 * L
    runs = [discharged_mass(x, r, d, backend) for d in ORIFICES_D]
    w = np.array([rate(t, m, T_STEADY_S, T_END_S) for t, m in runs])
    mid = 0.5 * (T_STEADY_S + T_END_S)
    halves = np.array([[rate(t, m, T_STEADY_S, mid), rate(t, m, mid, T_END_S)] for t, m in runs])
    err, c_best, k_best = best_published_misfit(w, rho_b)
    slope, intercept = np.polyfit(ORIFICES_D, w ** 0.4, 1)
    print(f"Beverloo: W = {np.round(w, 3)} kg/s, halves {np.round(halves, 2).tolist()}, "
          f"rho_b = {rho_b:.0f} kg/m3; best published pair C = {c_best:.3f}, k = {k_best:.2f} "
          f"(largest misfit {100 * err:.1f} %); free fit C = "
          f"{slope ** 2.5 / (rho_b * math.sqrt(9.81)):.3f}, k = {-intercept / slope / D_MEAN:.2f}")
    # steady flow, no arch: each half of the window carries at least half the mean rate
    # (measured halves differ by 7-14 %; an arch stops the flow)
    assert np.all(halves > 0.5 * w[:, None])
    assert np.all(np.diff(w) > 0)
    assert err <= MISFIT
