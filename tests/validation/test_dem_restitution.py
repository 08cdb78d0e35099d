"""Two-sphere normal impact, linear spring-dashpot: restitution and contact time.

Oracle: e = exp(-pi zeta / sqrt(1 - zeta^2)), t_c = pi / omega_d with omega_d =
omega_n sqrt(1 - zeta^2), omega_n = sqrt(k_n / m_eff) (Itasca PFC 7 "Linear Contact
Model: Calibrating the Normal Critical Damping Ratio", after Kawaguchi et al. 1992; table
in reference/physics-and-equipment-notes.md section 3.2). Exact when the contact ends as
the overlap returns to zero, so the normal force may become tensile (no_tension=False).
"""

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial

R, RHO, KN = 0.1, 2739.0, 5e7
M = RHO * 4 / 3 * math.pi * R ** 3
MEFF = M / 2


def collide(zeta: float, steps_per_contact: int = 5000):
    wn = math.sqrt(KN / MEFF)
    tc = math.pi / (wn * math.sqrt(1 - zeta ** 2))
    dt = tc / steps_per_contact
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0, 0, 0), no_tension=False,
                                verbose=False, n_threads=1, steps_per_call=10 ** 6))
    sim.add_material(LinearMaterial("rock", RHO, KN, 3e7, 0.0, damping_ratio=zeta))
    v0 = 1.0
    gap = 2e-4
    sim.add_particles([[-R - gap / 2, 0, 0], [R + gap / 2, 0, 0]], [R, R], "rock",
                      velocities_m_s=[[v0, 0, 0], [-v0, 0, 0]])
    sim.initialise()
    overlaps, times = [], []
    cb = lambda s: (overlaps.append(2 * R - (s.positions_m[1, 0] - s.positions_m[0, 0])),  # noqa
                    times.append(s.time_s))
    sim.advance(steps=int((gap / (2 * v0)) / dt) + 1 + int(1.2 * steps_per_contact),
                callback=cb, callback_every=1)
    ov = np.array(overlaps)
    t = np.array(times)
    inside = np.flatnonzero(ov > 0)
    i0, i1 = inside[0], inside[-1]
    # linear interpolation of the two zero crossings of the overlap
    t_in = t[i0 - 1] + (t[i0] - t[i0 - 1]) * (-ov[i0 - 1]) / (ov[i0] - ov[i0 - 1])
    t_out = t[i1] + (t[i1 + 1] - t[i1]) * ov[i1] / (ov[i1] - ov[i1 + 1])
    v_rel_out = sim.velocities_m_s[1, 0] - sim.velocities_m_s[0, 0]
    return v_rel_out / (2 * v0), t_out - t_in, tc


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7])
def test_restitution_and_contact_time(zeta):
    e, t_contact, tc = collide(zeta)
    e_exact = math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))
    assert e == pytest.approx(e_exact, rel=5e-3)
    assert t_contact == pytest.approx(tc, rel=1e-2)


def test_tabulated_restitution_values():
    """The notes' table (section 3.2): zeta 0.2 -> e 0.52662, 0.5 -> 0.16303."""
    from hislo.dem import restitution_from_damping_ratio, damping_ratio_from_restitution

    assert restitution_from_damping_ratio(0.2) == pytest.approx(0.52662, abs=1e-5)
    assert restitution_from_damping_ratio(0.5) == pytest.approx(0.16303, abs=1e-5)
    assert damping_ratio_from_restitution(0.5) == pytest.approx(0.21545, abs=1e-5)
