"""ISO 2631-5:2018 (vertical): Formula 1 transfer function, Annex D filter, Annex C example.

Reference values: shared/reference/iso2631/evaluation-notes.md section 4.1 (recomputed
from Formula 1 and cross-checked there), and the Annex C worked examples of ISO 2631-5:2018
(male R printed 1.22, female R printed 0.97 which recomputes to 0.962, see the notes' errata).
"""

import numpy as np
import pytest

from hislo.iso2631 import (
    acceleration_dose,
    daily_compressive_stress_MPa,
    daily_dose,
    daily_dose_conditions,
    evaluate_spinal,
    injury_probability,
    r_factor,
    response_peaks,
    spinal_response,
    spine_transfer,
)
from hislo.iso2631.spinal import ANNEX_D_A, ANNEX_D_B, FEMALE, MALE


def test_transfer_function_values():
    assert spine_transfer(0.0) == pytest.approx(1.0)
    f = np.array([5.0, 10.0, 20.0, 40.0, 80.0])
    assert np.abs(spine_transfer(f)) == pytest.approx([1.542, 0.822, 0.705, 0.328, 0.0056],
                                                      abs=6e-4)
    fine = np.linspace(1, 10, 9001)
    g = np.abs(spine_transfer(fine))
    assert g.max() == pytest.approx(1.586, abs=6e-4)
    assert fine[g.argmax()] == pytest.approx(4.71, abs=0.01)


def test_annex_d_filter_matches_formula_1():
    from scipy.signal import freqz

    f = np.geomspace(0.1, 80, 400)
    _, hd = freqz(ANNEX_D_B, ANNEX_D_A, worN=f, fs=256.0)
    # the notes quote "within 0.0015"; recomputed here the largest deviation is 0.0016
    # (near 0.1 Hz), far inside the clause 5.2 tolerance of +-0.04 up to 40 Hz
    assert np.max(np.abs(np.abs(hd) - np.abs(spine_transfer(f)))) < 0.002


def test_fft_and_annex_d_responses_agree_at_256_hz():
    rng = np.random.default_rng(5)
    from scipy.signal import butter, sosfilt

    a = sosfilt(butter(4, 30, fs=256, output="sos"), rng.standard_normal(256 * 60))
    r1 = spinal_response(a, 256.0, "fft")
    r2 = spinal_response(a, 256.0, "annex-d")
    assert np.sqrt(np.mean((r1 - r2) ** 2)) < 0.02 * np.sqrt(np.mean(r1 ** 2))


def test_annex_c_worked_example_male():
    # S_d = 1.62 MPa, N = 120 days/year, b = 20 years, n = 20 years -> R = 1.22 (printed)
    r = r_factor(1.62, days_per_year=120, years=20, start_age_years=20, model=MALE)
    assert r == pytest.approx(1.22, abs=0.005)
    assert r == pytest.approx(1.2177, abs=2e-4)


def test_annex_c_worked_example_female():
    # NOTE 5: S_d = 1.40 MPa (1.3992 exact); printed R = 0.97 recomputes to 0.962
    d_zd = 1.3992 / 0.025
    s_d = daily_compressive_stress_MPa(d_zd, FEMALE)
    assert s_d == pytest.approx(1.40, abs=0.005)
    r = r_factor(s_d, days_per_year=120, years=20, start_age_years=20, model=FEMALE)
    assert r == pytest.approx(0.9621, abs=2e-4)


def test_weibull_risk_matches_table_c2():
    # Table C.2: R for 10 / 50 / 90 % risk
    for model, rs in ((MALE, (0.72, 1.42, 2.17)), (FEMALE, (0.52, 0.87, 1.20))):
        assert [injury_probability(r, model) for r in rs] == pytest.approx([0.1, 0.5, 0.9],
                                                                           abs=0.012)


def test_dose_formulas():
    assert acceleration_dose([2.0]) == pytest.approx(2.14)
    assert acceleration_dose([1.0] * 64) == pytest.approx(1.07 * 2.0)
    assert daily_dose(10.0, 3600, 64 * 3600) == pytest.approx(20.0)
    # Formula 5 with one condition equals Formula 4 (D_z without the 1.07 already applied)
    assert daily_dose_conditions([10.0], [3600], [64 * 3600]) == pytest.approx(20.0)
    assert daily_dose_conditions([1.0, 1.0], [1, 1], [1, 1]) == pytest.approx(2 ** (1 / 6))


def test_peaks_between_zero_crossings():
    r = np.array([0.0, 1.0, 3.0, 2.0, -1.0, -5.0, 0.5, 4.0, -0.1, 2.0])
    assert response_peaks(r).tolist() == [3.0, 4.0, 2.0]
    assert response_peaks(-np.ones(5)).size == 0


def test_evaluate_spinal_on_shocks():
    fs = 1000.0
    t = np.arange(int(60 * fs)) / fs
    a = np.zeros_like(t)
    for t0 in (10.0, 25.0, 40.0):   # three half-sine shocks of 20 m/s^2, 50 ms
        m = (t >= t0) & (t < t0 + 0.05)
        a[m] = 20 * np.sin(np.pi * (t[m] - t0) / 0.05)
    res = evaluate_spinal(a, fs, daily_s=8 * 3600)
    assert res.n_peaks >= 3
    assert res.d_zd_m_s2 == pytest.approx(res.d_z_m_s2 * (8 * 60) ** (1 / 6))
    assert res.s_ed_MPa == pytest.approx(0.029 * res.d_zd_m_s2)
    assert 0 < res.injury_probability < 1
