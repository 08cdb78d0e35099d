"""Two-way coupling: an undamped sphere onto a spring-mounted plate (issue 17.4).

Reference: the exact piecewise-linear two-mass solution derived in
:func:`two_mass_impact`. Tolerance 1 % (issue 17): velocity Verlet with 100 steps per
contact period is accurate to ~0.1 % on both figures, so 1 % leaves room for the
contact's onset falling between two steps and for any CPU's rounding.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

from hislo.dem import DemSettings, DemSystem, LinearMaterial
from hislo.dem.coupled import SpringMountedBody

from dem_backends import BACKENDS, settings_kwargs

R_M = 0.05
RHO = 2700.0
KN = 1e6
PLATE = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float),
         np.array([[0, 1, 2], [0, 2, 3]]))


def two_mass_impact(m, M, kn, K, v0, t_end):
    """Exact motion of a sphere (mass m, speed v0 downwards) hitting a plate (mass M on
    a spring K) through a linear contact spring kn, no damping, no gravity.

    Coordinates: x, the sphere's upward displacement from where contact begins; y, the
    plate's upward displacement from its rest position. The overlap is δ = y − x.

    * Contact (δ > 0): M_q q'' + K_q q = 0 with q = (x, y), M_q = diag(m, M),
      K_q = [[kn, −kn], [−kn, kn + K]]. With the mass-normalised modes φ_i (K_q φ_i =
      ω_i² M_q φ_i, φ_iᵀ M_q φ_i = 1) and q(0) = 0, q'(0) = (−v0, 0):
      q(t) = Σ_i φ_i (φ_iᵀ M_q q'(0)) sin(ω_i t) / ω_i.
    * The contact ends at the first t_e > 0 with δ(t_e) = 0 (δ' > 0 at t = 0⁺); t_e is
      the root of a sum of two sines, bracketed on a fine grid and solved with Brent's
      method to machine precision.
    * Free flight (δ < 0): the sphere keeps x'(t_e); the plate oscillates freely,
      y(τ) = y_e cos Ωτ + (y'_e/Ω) sin Ωτ, Ω = √(K/M), τ = t − t_e, with amplitude
      A = √(y_e² + (y'_e/Ω)²).

    Returns the rebound velocity x'(t_e) [m/s], the largest |y| up to ``t_end`` [m]
    and t_e [s]; raises if the two meet again before ``t_end`` (not a single impact).
    """
    Mq = np.diag([m, M])
    Kq = np.array([[kn, -kn], [-kn, kn + K]])
    w2, phi = eigh(Kq, Mq)  # mass-normalised: phi.T Mq phi = I
    w = np.sqrt(w2)
    amp = phi.T @ Mq @ np.array([-v0, 0.0]) / w

    def q(t):
        return phi @ (amp * np.sin(w * t))

    def qd(t):
        return phi @ (amp * w * np.cos(w * t))

    delta = lambda t: q(t)[1] - q(t)[0]  # noqa: E731
    grid = np.linspace(1e-12, 4 * math.pi / w[0], 20001)
    vals = np.array([delta(t) for t in grid])
    k = int(np.flatnonzero(vals < 0)[0])
    t_e = brentq(delta, grid[k - 1], grid[k], xtol=1e-16, rtol=1e-15)
    x_e, y_e = q(t_e)
    v_e, yd_e = qd(t_e)
    tc = np.linspace(0.0, t_e, 5001)
    y_contact = np.array([q(t)[1] for t in tc])
    big = 2 * math.pi / math.sqrt(K / M)
    tf = np.linspace(0.0, t_end - t_e, 20001)
    om = math.sqrt(K / M)
    y_free = y_e * np.cos(om * tf) + yd_e / om * np.sin(om * tf)
    x_free = x_e + v_e * tf
    if np.any(y_free - x_free > 0.0):
        raise AssertionError("the sphere meets the plate again: not a single impact")
    assert t_end - t_e < big  # the window holds no more than one plate period
    return float(v_e), float(max(np.abs(y_contact).max(), np.abs(y_free).max())), t_e


def run_dem(M, K, v0, steps_per_contact=100, backend="numba"):
    """Sphere onto the spring-mounted plate in the engine (on ``backend``); returns
    (rebound velocity, largest plate offset, body, system, t_end)."""
    m = RHO * 4.0 / 3.0 * math.pi * R_M ** 3
    tc = math.pi * math.sqrt(m / KN)
    dt = tc / steps_per_contact
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0.0, 0.0, 0.0), verbose=False,
                                n_threads=1, **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", RHO, KN, 0.5 * KN, 0.0, damping_ratio=0.0))
    body = SpringMountedBody(M, K, 0.0, record=True)
    sim.add_mesh("plate", *PLATE, material="rock", motion=body)
    gap = 0.2 * v0 * dt * 7  # contact starts 1.4 steps into the run
    sim.add_particles([[0.0, 0.0, R_M + gap]], [R_M], "rock", velocities_m_s=[[0, 0, -v0]])
    sim.initialise()
    t_end = gap / v0 + 0.5 * 2 * math.pi * math.sqrt(M / K)
    sim.advance(duration_s=t_end)
    rec = sim.tracker("plate")
    return float(sim.velocities_m_s[0, 2]), float(np.abs(rec.offset_m[:, 2]).max()), body, \
        sim, t_end - gap / v0


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("mass_ratio, stiffness_ratio", [(10.0, 0.3), (3.0, 0.1), (3.0, 3.0)])
def test_sphere_on_spring_mounted_plate_matches_two_mass_solution(mass_ratio, stiffness_ratio,
                                                                  backend):
    m = RHO * 4.0 / 3.0 * math.pi * R_M ** 3
    M, K, v0 = mass_ratio * m, stiffness_ratio * KN, 1.0
    v_dem, y_dem, body, sim, t_end = run_dem(M, K, v0, backend=backend)
    v_ref, y_ref, _t_e = two_mass_impact(m, M, KN, K, v0, t_end)
    assert v_ref > 0.0  # a rebound
    assert v_dem == pytest.approx(v_ref, rel=0.01)
    assert y_dem == pytest.approx(y_ref, rel=0.01)
    # the tracker's offset and the body's own state are the same motion
    assert sim.mesh_offset_m("plate")[2] == pytest.approx(body.displacement_m, abs=1e-15)
    assert np.abs(body.history()["displacement_m"]).max() == pytest.approx(y_dem, rel=1e-12)


def test_two_mass_solution_limits():
    """The reference itself: a very heavy, stiffly mounted plate is a fixed wall (the
    sphere rebounds at v0 after the contact time π√(m/kn))."""
    m = 1.0
    v, _y, t_e = two_mass_impact(m, 1e9, 1e4, 1e13, 1.0, 0.05)
    assert v == pytest.approx(1.0, rel=1e-6)
    assert t_e == pytest.approx(math.pi * math.sqrt(m / 1e4), rel=1e-6)
