"""Analysis helpers on synthetic data (no DEM run): averaging, porosity, momentum flux."""

import math

import numpy as np
import pytest

from hislo.dumping.analysis import momentum_flux_from_discharge, moving_average, open_tip_z_m
from hislo.dumping.passes import PassRecord
from hislo.dumping.settings import DumpSettings
from hislo.dumping.setup import (expected_particle_count, fill_porosity,
                                 shortest_contact_period_s, time_step_s)
from hislo.scenario import default_scenario
from hislo.scenario.models import GRAVITY_M_S2


def test_moving_average_preserves_mean_and_constants():
    a = np.r_[np.zeros(50), np.ones(100), np.zeros(50)]
    m = moving_average(a, 20)
    assert m.sum() == pytest.approx(a.sum(), rel=0.02)
    assert np.allclose(moving_average(np.full(30, 3.0), 7), 3.0)
    assert np.array_equal(moving_average(a, 1), a)


def test_time_step_and_particle_count_of_the_thesis_case():
    s = default_scenario()
    st = DumpSettings()
    m_min = 2739 * 4 / 3 * math.pi * 0.1 ** 3  # Table 5.2: r_min 0.10 m
    assert shortest_contact_period_s(s.material, st) == pytest.approx(
        2 * math.pi * math.sqrt(0.5 * m_min / 5e7))
    assert time_step_s(s.material, st) == pytest.approx(shortest_contact_period_s(s.material, st) / 12)
    # 90,718.5 kg of spheres uniform in 0.10-0.15 m: about 3,890 (issue 6: "about 4,000")
    assert 3800 < expected_particle_count(s, st) < 4000


def test_fill_porosity_of_a_cubic_lattice():
    r, a = 0.1, 0.2  # touching spheres on a cubic lattice: porosity 1 - pi/6
    g = (np.arange(10) + 0.5) * a
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    p = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    n, h = fill_porosity(p, np.full(len(p), r), (0, 0), (2.0, 2.0), 0.0, 0.2)
    assert h == pytest.approx(2.0)
    assert n == pytest.approx(1 - math.pi / 6, rel=1e-9)


def _record(t_exit, u_exit, mass, surface_m):
    t = np.arange(0.0, 4.0, 1e-3)
    n = len(t_exit)
    return PassRecord(1, 0.0, 0.0, t, {"body": np.zeros((len(t), 3))}, np.zeros((len(t), 3)),
                      np.zeros(len(t)), {"time_s": t[::10], "surface_m": np.full(len(t[::10]), surface_m),
                                         "arrived_kg": np.zeros(len(t[::10]))},
                      np.full(n, np.nan), np.full(n, np.nan), np.asarray(t_exit, float),
                      -np.asarray(u_exit, float),
                      np.zeros(n), np.zeros(n), np.full(n, mass), np.ones(n, bool), {}, None, None, 4.0, 0, 0.0, 1e-4)


def test_momentum_flux_of_a_uniform_stream():
    # 1000 spheres of 10 kg leave the open door's tip plane z_d uniformly over 1 s at 8 m/s
    scen = default_scenario()
    z_d = open_tip_z_m(scen)
    sh = scen.shovel  # the catalogue door: 3.4 m, open to 58.9 deg (calibrated, issue 15.4)
    assert z_d == pytest.approx(7.33 - sh.door_length_m * math.sin(sh.door_open_angle_rad))
    assert z_d == pytest.approx(7.33 - 3.4 * math.sin(math.radians(58.9)))
    t_rim = 0.5 + np.linspace(0, 1, 1000, endpoint=False)
    rec = _record(t_rim, np.full(1000, 8.0), 10.0, 0.0)
    dyn, static = momentum_flux_from_discharge(rec, scen, DumpSettings(peak_window_s=0.05), 0.0)
    v = math.sqrt(8.0 ** 2 + 2 * GRAVITY_M_S2 * z_d)
    mid = (rec.time_s > 1.0) & (rec.time_s < 1.4)
    assert np.mean(dyn[mid]) == pytest.approx(10_000 * v, rel=0.02)  # mdot v, mdot = 10 t/s
    assert np.trapezoid(dyn, rec.time_s) == pytest.approx(10_000 * v, rel=0.01)  # total momentum
    assert static[-1] == pytest.approx(GRAVITY_M_S2 * 10_000)
    # a pile 1 m high shortens the fall (cushioning as shorter fall, physics notes 2.2)
    rec2 = _record(t_rim, np.full(1000, 8.0), 10.0, 1.0)
    dyn2, _ = momentum_flux_from_discharge(rec2, scen, DumpSettings(peak_window_s=0.05), 0.0)
    v2 = math.sqrt(8.0 ** 2 + 2 * GRAVITY_M_S2 * (z_d - 1.0))
    assert np.trapezoid(dyn2, rec.time_s) == pytest.approx(10_000 * v2, rel=0.01)


def test_the_static_load_on_a_swinging_body_is_the_rock_s_weight():
    """Two-way, the body may still swing on the truck's suspension when a pass ends: 20 t
    at rest on a body heaving 10 mm at 1.15 Hz load it with m (g + a_z). body_inertia_N
    recovers m a_z from the recorded heave (second differences at 1 ms: (ωh)²/12 = 4e-6
    inside the record) and the static figure, the mean of the last 0.2 s less it, is the
    weight to 1e-4 (the mean of the load alone is off by the mean of m a_z over those
    0.2 s: 0.5 % here, up to 5 % at another phase)."""
    from hislo.dumping.analysis import body_inertia_N, pass_figures

    m, amp, w = 20_000.0, 0.01, 2 * math.pi * 1.15
    rec = _record([1.0], [1.0], 1.0, 0.0)
    t = rec.time_s
    z = amp * np.sin(w * t)
    a = -amp * w * w * np.sin(w * t)
    rec.scan["arrived_kg"][:] = m
    rec.scan["in_dipper_kg"] = np.zeros(len(rec.scan["time_s"]))
    rec.force_N["body"][:, 2] = -m * (GRAVITY_M_S2 + a)  # the load ON the body: down
    assert np.all(body_inertia_N(rec, t) == 0.0)  # a fixed body (no heave recorded)
    rec.meta["body_offset_z_m"] = z
    inside = slice(2, -2)
    np.testing.assert_allclose(body_inertia_N(rec, t)[inside], m * a[inside],
                               atol=1e-4 * m * amp * w * w)
    figs = pass_figures(rec, default_scenario(), DumpSettings(), 0.0)
    assert figs.static_after_N == pytest.approx(m * GRAVITY_M_S2, rel=1e-4)
    tail = t >= t[-1] - 0.2
    assert abs(np.mean(-rec.force_N["body"][tail, 2]) / (m * GRAVITY_M_S2) - 1) > 0.003
