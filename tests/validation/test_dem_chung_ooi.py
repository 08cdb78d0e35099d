"""Chung & Ooi (2011) benchmark tests 1 and 2 with the Hertz-Mindlin model.

Y.C. Chung & J.Y. Ooi, "Benchmark tests for verifying discrete element modelling codes at
particle impact level", Granular Matter 13:643-656 (2011). Set-ups as implemented in Yade
(Angelidakis, Chareyre & Caulk 2023); Hertz oracle values from
reference/physics-and-equipment-notes.md section 3.1 (F_max and t_c), asserted within 2 %.
"""

import math

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, HertzMindlinMaterial

from dem_backends import BACKENDS, settings_kwargs

# (name, E [Pa], nu, rho [kg/m^3], F_max [N], t_c [s]) -- notes section 3.1 table
TEST1 = [("glass", 4.8e10, 0.20, 2800.0, 10.70e3, 40.3e-6),
         ("limestone", 2.0e10, 0.25, 2500.0, 7.11e3, 54.2e-6)]
TEST2 = [("al_alloy", 7.0e10, 0.30, 2699.0, 11.37e3, 732e-6),
         ("mg_alloy", 4.0e10, 0.35, 1800.0, 7.23e3, 767e-6)]


def _overlap_duration(t, ov):
    inside = np.flatnonzero(ov > 0)
    i0, i1 = inside[0], inside[-1]
    t_in = t[i0 - 1] + (t[i0] - t[i0 - 1]) * (-ov[i0 - 1]) / (ov[i0] - ov[i0 - 1])
    t_out = t[i1] + (t[i1 + 1] - t[i1]) * ov[i1] / (ov[i1] - ov[i1 + 1])
    return t_out - t_in


@pytest.mark.parametrize("name,E,nu,rho,f_ref,tc_ref", TEST1)
@pytest.mark.parametrize("backend", BACKENDS)
def test_1_two_identical_spheres(backend, name, E, nu, rho, f_ref, tc_ref):
    R, v = 0.010, 10.0
    dt = tc_ref / 1500
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0, 0, 0), contact_model="hertz_mindlin",
                                verbose=False, n_threads=1, reference_speed_m_s=20.0,
                                **settings_kwargs(backend)))
    sim.add_material(HertzMindlinMaterial(name, rho, E, nu, friction=0.35, restitution=1.0))
    gap = 1e-5
    sim.add_particles([[-R - gap / 2, 0, 0], [R + gap / 2, 0, 0]], [R, R], name,
                      velocities_m_s=[[v, 0, 0], [-v, 0, 0]])
    sim.initialise()
    t, ov, fx = [], [], []

    def cb(s):
        x = s.positions_m
        t.append(s.time_s)
        ov.append(2 * R - (x[1, 0] - x[0, 0]))
        fx.append(abs(s.forces_N[0, 0]))

    sim.advance(steps=int(gap / (2 * v) / dt) + 1700, callback=cb, callback_every=1)
    assert max(fx) == pytest.approx(f_ref, rel=0.02)
    assert _overlap_duration(np.array(t), np.array(ov)) == pytest.approx(tc_ref, rel=0.02)
    v_out = sim.velocities_m_s[1, 0] - sim.velocities_m_s[0, 0]
    assert v_out == pytest.approx(2 * v, rel=1e-3)  # elastic: e = 1


@pytest.mark.parametrize("name,E,nu,rho,f_ref,tc_ref", TEST2)
@pytest.mark.parametrize("backend", BACKENDS)
def test_2_sphere_on_rigid_plane(backend, name, E, nu, rho, f_ref, tc_ref):
    R, v = 0.10, 0.2
    dt = tc_ref / 1500
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0, 0, 0), contact_model="hertz_mindlin",
                                verbose=False, n_threads=1, reference_speed_m_s=v,
                                record_every=1, steps_per_call=10 ** 6,
                                **settings_kwargs(backend)))
    sim.add_material(HertzMindlinMaterial(name, rho, E, nu, friction=0.0))
    # the wall is 1000 x stiffer (Chung & Ooi test 2 as set up in Yade)
    sim.add_material(HertzMindlinMaterial("wall", 7800.0, 1000 * E, nu, friction=0.0))
    gap = 1e-6
    sim.add_particles([[0, 0, R + gap]], [R], name, velocities_m_s=[[0, 0, -v]])
    sim.add_plane("plane", (0, 0, 0), (0, 0, 1), "wall")
    sim.initialise()
    sim.advance(steps=int(gap / v / dt) + 1700)
    rec = sim.tracker("plane")
    fz = -rec.force_N[:, 2]
    assert fz.max() == pytest.approx(f_ref, rel=0.02)
    on = rec.time_s[fz > 0]
    # contact time from the force record (resolution dt = t_c/1500)
    assert on[-1] - on[0] + dt == pytest.approx(tc_ref, rel=0.02)
    assert sim.velocities_m_s[0, 2] == pytest.approx(v, rel=1e-3)


def test_hertz_oracle_formulas_reproduce_notes():
    """F_max and t_c of the notes recomputed from Hertz theory (glass, test 1)."""
    E, nu, rho, R, v = 4.8e10, 0.2, 2800.0, 0.01, 20.0
    es = 1 / (2 * (1 - nu ** 2) / E)
    rs = R / 2
    ms = rho * 4 / 3 * math.pi * R ** 3 / 2
    dmax = (15 * ms * v ** 2 / (16 * es * math.sqrt(rs))) ** 0.4
    fmax = 4 / 3 * es * math.sqrt(rs) * dmax ** 1.5
    tc = 2.868 * (ms ** 2 / (rs * es ** 2 * v)) ** 0.2
    assert fmax == pytest.approx(10.70e3, rel=5e-3)
    assert tc == pytest.approx(40.3e-6, rel=5e-3)
