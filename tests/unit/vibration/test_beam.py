"""Truck-body beam model (Ali 2016 §3.1, eqs. 3.1-3.28)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hislo.errors import InputError
from hislo.vibration.beam import (BeamOnFoundation, LoadDistribution, TriangularPulse,
                                  eq_3_32_pulses, finite_difference_response, ramp_response,
                                  ramp_response_rate, thesis_as_written_deflection_m,
                                  thesis_as_written_force_N)

STIFF = BeamOnFoundation(8.0, 5e9, 4375.0, 7.9e5, 3.5e4)      # 1st bending mode ~26 Hz
FLEXIBLE = BeamOnFoundation(8.0, 2e8, 4375.0, 7.9e5, 3.5e4)   # 1st bending mode ~5 Hz


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.6, 1.0, 2.5])
def test_ramp_response_solves_the_modal_equation(zeta):
    """Eq. 3.24's bracket (and its overdamped/critical forms) against an ODE solve."""
    w = 2 * np.pi * 3.0
    t = np.linspace(0, 2, 201)
    sol = solve_ivp(lambda tt, y: [y[1], tt - 2 * zeta * w * y[1] - w * w * y[0]], (0, 2),
                    [0, 0], t_eval=t, rtol=1e-11, atol=1e-14)
    assert np.allclose(ramp_response(t, w, zeta), sol.y[0], rtol=1e-6, atol=1e-9)
    assert np.allclose(ramp_response_rate(t, w, zeta), sol.y[1], rtol=1e-6, atol=1e-9)


def test_triangular_pulse_matches_eq_3_1():
    p = TriangularPulse(1e6, 0.1, 1.28)
    assert p.force_N(0.1 + 0.64) == pytest.approx(1e6)
    assert p.force_N([0.05, 0.1 + 1.28, 3.0]) == pytest.approx([0, 0, 0], abs=1e-6)
    # eq. 3.32 at H_t = 10 m: m sqrt(2 g H)/eps = 992.8 kN (Table 4.1 constants)
    (q,) = eq_3_32_pulses(90718.5, 10.0, 1.28)
    assert q.peak_N == pytest.approx(90718.5 * np.sqrt(2 * 9.81 * 10) / 1.28)


def test_uniform_load_moves_only_the_heave_mode():
    """Flaw 2: ∫cos(nπx/L) dx = 0 for n >= 1, so a uniform load excites only n = 0."""
    p = TriangularPulse(1e6, 0.1, 0.3)
    t = np.linspace(0, 1.5, 151)
    eta = STIFF.modal_coordinates(t, p, LoadDistribution.uniform(), n_modes=20)
    assert np.all(eta[1:] == 0.0) and np.max(np.abs(eta[0])) > 0
    u = STIFF.deflection_m(np.linspace(0, 8, 9), t, p)
    assert np.allclose(u, u[:, :1])                      # rigid heave: same at every x
    # the thesis as printed: zero response and zero "impact force" (eqs. 3.25, 3.27)
    assert np.all(thesis_as_written_deflection_m(STIFF, [0, 2, 4], t, p) == 0.0)
    assert np.all(thesis_as_written_force_N(STIFF, [1.0, 3.0], t, p) == 0.0)


@pytest.mark.parametrize("beam", [STIFF, FLEXIBLE], ids=["stiff", "flexible"])
def test_closed_form_agrees_with_finite_differences_within_1_percent(beam):
    """Eq. 3.24 (corrected) against FD in x + Crank-Nicolson in t, footprint load."""
    p = TriangularPulse(1e6, 0.1, 0.3)
    load = LoadDistribution.footprint(5.5, 2.0)
    t = np.linspace(0, 1.5, 301)
    fd = finite_difference_response(beam, t, p, load, n_nodes=121)
    xs = fd["x_m"][[0, 50, 68, 120]]
    u = beam.deflection_m(xs, t, p, load, n_modes=300)
    for k, i in enumerate([0, 50, 68, 120]):
        err = np.max(np.abs(fd["u_m"][:, i] - u[:, k])) / np.max(np.abs(u[:, k]))
        assert err < 0.01, (xs[k], err)
    R = beam.chassis_force_N(t, p, load)
    assert np.max(np.abs(fd["chassis_force_N"] - R)) / np.max(np.abs(R)) < 0.01
    if beam is FLEXIBLE:   # the bending modes matter here: the body does not move rigidly
        assert np.ptp(u[100]) > 0.05 * np.max(np.abs(u[100]))


def test_chassis_force_transmits_the_impulse_and_the_slow_load():
    """∫R dt = ∫F dt once the body is at rest; a slow pulse is passed on quasi-statically."""
    fast = TriangularPulse(1e6, 0.1, 0.2)
    t = np.linspace(0, 12, 24001)
    R = STIFF.chassis_force_N(t, fast)
    assert np.trapezoid(R, t) == pytest.approx(0.5 * 1e6 * 0.2, rel=1e-3)
    slow = TriangularPulse(1e6, 0.1, 40.0)
    t2 = np.linspace(0, 40, 401)
    assert np.allclose(STIFF.chassis_force_N(t2, slow), slow.force_N(t2), atol=0.01e6)


def test_thesis_as_written_force_is_axial_formula_of_the_slope():
    """Eq. 3.27 as printed, F = Y A du/dx, with a footprint (non-zero) load."""
    p = TriangularPulse(1e6, 0.1, 0.3)
    load = LoadDistribution.footprint(5.5, 2.0)
    t = np.linspace(0, 1.0, 51)
    x, h = 3.0, 1e-5
    du = (thesis_as_written_deflection_m(STIFF, [x + h], t, p, load)
          - thesis_as_written_deflection_m(STIFF, [x - h], t, p, load))[:, 0] / (2 * h)
    F = thesis_as_written_force_N(STIFF, [x], t, p, load)[:, 0]
    assert np.max(np.abs(F)) > 0
    assert np.allclose(F, STIFF.youngs_modulus_Pa * STIFF.area_m2 * du, rtol=1e-5,
                       atol=1e-6 * np.max(np.abs(F)))


def test_modal_frequencies_and_errors():
    f = STIFF.natural_frequencies_hz(3)
    assert f[0] == pytest.approx(np.sqrt(7.9e5 / 4375) / (2 * np.pi))
    assert f[1] == pytest.approx(np.sqrt((5e9 * (np.pi / 8) ** 4 + 7.9e5) / 4375) / (2 * np.pi))
    with pytest.raises(InputError, match="beam.length_m"):
        BeamOnFoundation(-1.0, 5e9, 4375.0, 7.9e5, 3.5e4)
    with pytest.raises(InputError, match="footprint"):
        STIFF.deflection_m([1.0], [0.5], TriangularPulse(1.0, 0, 1),
                           LoadDistribution.footprint(7.5, 2.0))
