"""Frequency weightings: analog definition, FFT and digital-filter realisations."""

import numpy as np
import pytest

from hislo.errors import InputError
from hislo.iso2631 import (
    WEIGHTING_NAMES,
    apply_weighting,
    filter_error_db,
    filter_upsampling_factor,
    weighted_rms,
    weighting_gain,
    weighting_response,
    weighting_sos,
)
from hislo.iso2631.weighting import FILTER_TOLERANCE_DB, NOMINAL_RANGE_HZ


def _sine(f_hz, fs_hz, duration_s, rms=1.0):
    t = np.arange(int(round(duration_s * fs_hz))) / fs_hz
    return np.sqrt(2.0) * rms * np.sin(2 * np.pi * f_hz * t)


def test_band_limits_and_dc():
    for name in WEIGHTING_NAMES:
        h = weighting_response(name, [0.0, 1e5])
        assert abs(h[0]) == 0.0          # high-pass band limit: no DC
        assert abs(h[1]) < 1e-4          # low-pass band limit


def test_wb_iso_and_bs6841_conventions_agree():
    # ISO K = 1.024 with (w5/w6)^2 equals BS 6841 K = 0.4 without it (README: factor 2.56)
    f = np.geomspace(0.5, 80, 50)
    h = weighting_gain("Wb", f)
    w5, w6 = 2.5, 4.0
    assert np.allclose(h * (w6 / w5) ** 2 * 0.4 / 1.024, h * 2.56 * 0.4 / 1.024, rtol=1e-12)
    assert np.isclose(0.4 * (w6 / w5) ** 2, 1.024, rtol=1e-12)


def test_unknown_weighting_is_a_clear_error():
    with pytest.raises(InputError, match="weighting = 'wk'.*did you mean 'Wk'"):
        weighting_response("wk", 1.0)


@pytest.mark.parametrize("name,f_hz", [("Wk", 5.0), ("Wk", 16.0), ("Wd", 1.0), ("Wd", 8.0),
                                       ("Wc", 4.0), ("We", 2.0), ("Wj", 10.0), ("Wb", 6.3)])
@pytest.mark.parametrize("method", ["fft", "filter"])
def test_unit_rms_sine_gives_weighting_factor(name, f_hz, method):
    fs = 1000.0
    aw = apply_weighting(_sine(f_hz, fs, 40.0), fs, name, method)
    steady = aw[int(20 * fs):]                    # start-up transient gone after 20 s
    tol = 1e-3 if method == "fft" else 0.02       # filter: 0.15 dB over the nominal range
    assert np.sqrt(np.mean(steady ** 2)) == pytest.approx(weighting_gain(name, f_hz), rel=tol)


def test_wf_sine_motion_sickness_band():
    fs = 20.0
    aw = apply_weighting(_sine(0.16, fs, 400.0), fs, "Wf", "fft")
    assert np.sqrt(np.mean(aw[4000:] ** 2)) == pytest.approx(weighting_gain("Wf", 0.16), rel=2e-3)


def test_weighted_rms_whole_record_close_to_factor():
    fs = 500.0
    x = _sine(4.0, fs, 200.0)
    assert weighted_rms(x, fs, "Wk") == pytest.approx(weighting_gain("Wk", 4.0), rel=5e-3)
    two = weighted_rms(np.c_[x, 2 * x], fs, "Wk")
    assert two.shape == (2,) and two[1] == pytest.approx(2 * two[0], rel=1e-12)


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wc", "Wb"])
def test_fft_and_filter_agree_on_broadband_record(name):
    fs = 1000.0
    rng = np.random.default_rng(7)
    from scipy.signal import butter, sosfilt

    # broadband content up to 80 Hz (the nominal range), 30 s
    x = sosfilt(butter(8, 80.0, fs=fs, output="sos"), rng.standard_normal(30_000))
    y_fft = apply_weighting(x, fs, name, "fft")
    y_flt = apply_weighting(x, fs, name, "filter")
    err = np.sqrt(np.mean((y_fft - y_flt) ** 2)) / np.sqrt(np.mean(y_fft ** 2))
    assert err < 0.01
    assert np.sqrt(np.mean(y_flt ** 2)) == pytest.approx(np.sqrt(np.mean(y_fft ** 2)), rel=5e-3)


def test_filter_resamples_at_low_rate_and_still_agrees():
    fs = 200.0
    assert filter_upsampling_factor("Wk", fs) > 1
    rng = np.random.default_rng(3)
    from scipy.signal import butter, sosfilt

    x = sosfilt(butter(8, 60.0, fs=fs, output="sos"), rng.standard_normal(12_000))
    y_fft = apply_weighting(x, fs, "Wk", "fft")
    y_flt = apply_weighting(x, fs, "Wk", "filter")
    assert y_flt.shape == x.shape
    assert np.sqrt(np.mean(y_flt ** 2)) == pytest.approx(np.sqrt(np.mean(y_fft ** 2)), rel=0.02)


@pytest.mark.parametrize("name", WEIGHTING_NAMES)
def test_filter_accuracy_where_no_resampling_is_chosen(name):
    for fs in (256.0, 500.0, 1000.0, 2000.0):
        factor = filter_upsampling_factor(name, fs)
        err = filter_error_db(name, fs * factor,
                              np.geomspace(NOMINAL_RANGE_HZ[name][0],
                                           min(NOMINAL_RANGE_HZ[name][1], 0.45 * fs), 50))
        assert np.max(np.abs(err)) <= FILTER_TOLERANCE_DB


def test_filter_at_1khz_needs_no_resampling_for_seat_weightings():
    for name in ("Wk", "Wd"):
        assert filter_upsampling_factor(name, 1000.0) == 1
        assert weighting_sos(name, 1000.0).shape[1] == 6


def test_shape_and_bad_input():
    x = np.zeros((100, 3))
    assert apply_weighting(x, 100.0, "Wd").shape == (100, 3)
    x[5, 1] = np.nan
    with pytest.raises(InputError, match=r"accel_m_s2\[5\]"):
        apply_weighting(x, 100.0, "Wd")
    with pytest.raises(InputError, match="fs_hz"):
        apply_weighting(np.zeros(10), -1.0, "Wd")
    with pytest.raises(InputError, match="method"):
        apply_weighting(np.zeros(10), 100.0, "Wd", method="iir")
