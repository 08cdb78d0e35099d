"""Two-way coupling: a settled granular bed in a spring-mounted box (issue 17.4).

The box (mass M on a vertical spring K) holds a bed of mass m_b resting on its floor.
Once the bed has settled (with a heavily damped mount), the mount's dashpot is removed
and the box given a small upward velocity: box and bed heave together at

    f = √(K / (M + m_b)) / 2π,

as long as the bed's own contact frequency is far above f (here ~25 times) and the
acceleration stays below g (the bed does not lift off; 0.1 g here). Tolerance 2 %
(issue 17): the bed's compliance lowers the frequency by ~½ (m_b/(M + m_b)) K/k_bed
≈ 0.2 %, the zero-crossing estimate over four periods is good to ~0.1 %.

The decay of the oscillation comes from the contacts' damping inside the bed (granular
damping); it is measured (logarithmic decrement of successive peaks, an equivalent
damping ratio) and reported, not asserted beyond being small. Measured: none at 0.1 g
(ζ = 0.0000: the bed moves with the box); with a kick to ~1.5 g (``kick_g=3``) the bed
lifts off in the first cycle, the heave falls from 33.6 to 5.7 mm in that cycle
(ζ ≈ 0.27 for it) and then, below g, does not decay further.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial
from hislo.dem.coupled import SpringMountedBody

from box_mesh import box_mesh
from dem_backends import warp_slow, settings_kwargs

R_M = 0.02
KN = 1e5


def heave_run(n_side=6, layers=4, mass_ratio=1.0, heave_hz=3.0, periods=4.2, kick_g=0.2,
              backend="numba"):
    """Settle a bed in the mounted box, then kick the box (velocity ``kick_g`` g / ω);
    returns (times [s], offset from the loaded rest position [m],
    expected f [Hz], bed mass [kg], body)."""
    m_p = 2700.0 * 4.0 / 3.0 * math.pi * R_M ** 3
    dt = math.pi * math.sqrt(m_p / KN) / 30
    sim = DemSystem(DemSettings(dt_s=dt, verbose=False, n_threads=1,
                                **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", 2700.0, KN, 0.5 * KN, 0.5, restitution=0.3))
    side = n_side * 2 * R_M * 1.05
    m_bed = m_p * n_side * n_side * layers
    M = mass_ratio * m_bed
    K = (2 * math.pi * heave_hz) ** 2 * (M + m_bed)
    body = SpringMountedBody(M, K, 2.0 * math.sqrt(K * M), record=True)  # critical: settle
    sim.add_mesh("box", *box_mesh(side, side, 0.3), material="rock", motion=body)
    g = (np.arange(n_side) - (n_side - 1) / 2) * 2 * R_M * 1.05
    X, Y, Z = np.meshgrid(g, g, R_M * 1.05 + np.arange(layers) * 2 * R_M * 1.05, indexing="ij")
    jitter = 1e-4 * np.sin(np.arange(X.size))  # break the lattice's symmetry a little
    sim.add_particles(np.c_[X.ravel() + jitter, Y.ravel() - jitter, Z.ravel()], R_M, "rock")
    sim.initialise()
    sim.advance(duration_s=0.6)
    body.damping_N_s_m = 0.0
    u_eq = -m_bed * 9.81 / K
    omega = 2 * math.pi * heave_hz
    # the box alone gets kick_g g / omega; shared with the bed, the heave's peak
    # acceleration is about kick_g M / (M + m_bed) g (0.1 g by default: no lift-off)
    body.set_velocity(kick_g * 9.81 / omega)
    t_kick = sim.time_s
    sim.advance(duration_s=periods / heave_hz)
    h = body.history()
    keep = h["time_s"] >= t_kick
    t, u = h["time_s"][keep], h["displacement_m"][keep] - u_eq
    return t, u, heave_hz, m_bed, body


def zero_crossing_frequency_Hz(t, u):
    """Frequency from the upward zero crossings (linear interpolation) [Hz]."""
    i = np.flatnonzero((u[:-1] < 0) & (u[1:] >= 0))
    tz = t[i] - u[i] * (t[i + 1] - t[i]) / (u[i + 1] - u[i])
    return (tz.size - 1) / (tz[-1] - tz[0])


def decay_ratio(u):
    """Equivalent damping ratio from the logarithmic decrement of successive maxima
    (the first two are left out: the kick is given to the box alone; the bed takes up its
    share of the momentum and its own fast mode dies out during the first period)."""
    i = np.flatnonzero((u[1:-1] > u[:-2]) & (u[1:-1] >= u[2:])) + 1
    peaks = u[i][u[i] > 0][2:]
    delta = np.log(peaks[:-1] / peaks[1:]).mean()
    return delta / math.sqrt(4 * math.pi ** 2 + delta ** 2), peaks


@pytest.mark.slow
@pytest.mark.parametrize("backend", warp_slow)
def test_bed_in_spring_mounted_box_heaves_at_box_plus_bed_frequency(capsys, backend):
    t, u, f_expected, m_bed, body = heave_run(backend=backend)
    f = zero_crossing_frequency_Hz(t, u)
    zeta, peaks = decay_ratio(u)
    with capsys.disabled():
        print(f"\nbed heave ({backend}): m_bed {m_bed:.2f} kg, f {f:.4f} Hz (expected {f_expected:.4f} "
              f"Hz, {f / f_expected - 1:+.2%}), granular damping ratio {zeta:.4f} "
              f"(peaks {np.round(peaks * 1e3, 3).tolist()} mm)")
    assert f == pytest.approx(f_expected, rel=0.02)
    assert -0.005 < zeta < 0.2  # at 0.1 g the bed moves as one: hardly any decay
