"""Two-way coupling: the rigid limit and the energy balance of a spring-mounted plate
(issue 17.4).

* Rigid limit: with a very stiff mount (K = 800 k_n, a mount frequency 2.4 times the
  contact's) the contact force on the body equals the fixed-plate run's within 1 % of
  the peak at every sample (issue 17's tolerance; the mount's compliance changes the
  force by ~k_n/K = 0.1 %).
* Energy: the work of the contact forces on the body, W = Σ ½(F_n + F_{n+1})(u_{n+1} −
  u_n), equals the change of its mechanical energy ½Mu'² + ½Ku² plus its dashpot's
  dissipation Σ ½C(u'_n² + u'_{n+1}²)h within 1 % (issue 17) of the largest |W|
  (velocity Verlet's energy error is O((ωh)²) ≈ 1e-4 here).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial
from hislo.dem.coupled import SpringMountedBody

from dem_backends import BACKENDS, settings_kwargs

R_M = 0.05
KN = 1e6
M_SPHERE = 2700.0 * 4.0 / 3.0 * math.pi * R_M ** 3
DT = math.pi * math.sqrt(M_SPHERE / KN) / 50
PLATE = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float),
         np.array([[0, 1, 2], [0, 2, 3]]))


def _drop(motion, duration_s=0.08, backend="numba"):
    sim = DemSystem(DemSettings(dt_s=DT, verbose=False, n_threads=1,
                                **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", 2700.0, KN, 0.5 * KN, 0.5, restitution=0.5))
    sim.add_mesh("plate", *PLATE, material="rock", motion=motion)
    x = np.array([-0.4, -0.2, 0.0, 0.2, 0.4])
    sim.add_particles(np.c_[x, 0.5 * x, R_M + 0.001 + 0.004 * np.arange(5)], R_M, "rock",
                      velocities_m_s=[0.3, 0.0, -1.5])
    sim.initialise()
    sim.advance(duration_s=duration_s)
    return sim


@pytest.mark.parametrize("backend", BACKENDS)
def test_rigid_limit_matches_fixed_plate(backend):
    fixed = _drop(None, backend=backend).tracker("plate")
    k = 800 * KN
    mass = 50.0
    body = SpringMountedBody(mass, k, 2 * 0.5 * math.sqrt(k * mass))
    stiff = _drop(body, backend=backend).tracker("plate")
    peak = np.abs(fixed.force_N[:, 2]).max()
    assert peak > 5 * M_SPHERE * 9.81  # an impact, not the weight
    diff = np.abs(stiff.force_N[:, 2] - fixed.force_N[:, 2]).max()
    assert diff <= 0.01 * peak, f"largest difference {diff / peak:.2%} of the peak"
    assert np.abs(stiff.offset_m[:, 2]).max() < 1e-4  # it hardly moves


def energy_terms(body: SpringMountedBody):
    """Cumulative contact work W, mechanical-energy change ΔE and dashpot loss D [J]."""
    h = body.history()
    t, u, v, f = h["time_s"], h["displacement_m"], h["velocity_m_s"], h["force_N"]
    work = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(u))])
    energy = 0.5 * body.mass_kg * v ** 2 + 0.5 * body.stiffness_N_m * u ** 2
    loss = np.concatenate([[0.0], np.cumsum(0.5 * body.damping_N_s_m
                                            * (v[1:] ** 2 + v[:-1] ** 2) * np.diff(t))])
    return work, energy - energy[0], loss


@pytest.mark.parametrize("backend", BACKENDS)
def test_energy_balance_of_the_mounted_plate(backend):
    mass, k = 20.0, 2e5
    body = SpringMountedBody(mass, k, 2 * 0.05 * math.sqrt(k * mass), record=True)
    _drop(body, duration_s=0.15, backend=backend)
    work, d_energy, loss = energy_terms(body)
    scale = np.abs(work).max()
    assert scale > 0.0 and loss[-1] > 0.01 * scale  # the dashpot took a share
    err = np.abs(work - d_energy - loss).max()
    assert err <= 0.01 * scale, f"energy balance off by {err / scale:.3%} of max |W|"
