"""One-third-octave spectrum and the band method of ISO 2631-1 Eq. 9."""

import numpy as np
import pytest

from hislo.iso2631 import weighted_rms, weighting_gain
from hislo.iso2631.spectrum import band_method_a_w, third_octave_spectrum


def test_sine_lands_in_its_band_and_bands_sum_to_rms():
    fs = 512.0
    t = np.arange(int(64 * fs)) / fs
    x = np.sqrt(2) * 0.7 * np.sin(2 * np.pi * 8.0 * t)
    f, b = third_octave_spectrum(x, fs)
    assert f[np.argmax(b)] == 8.0
    assert b.max() == pytest.approx(0.7, rel=1e-6)
    _, bw = third_octave_spectrum(x, fs, "Wk")
    assert bw.max() == pytest.approx(0.7 * weighting_gain("Wk", 8.0), rel=1e-6)


def test_band_method_close_to_time_domain_a_w():
    fs = 500.0
    rng = np.random.default_rng(11)
    from scipy.signal import butter, sosfilt

    x = sosfilt(butter(4, [0.5, 60], btype="band", fs=fs, output="sos"),
                rng.standard_normal(int(300 * fs)))
    f, b = third_octave_spectrum(x, fs)
    # band method uses W at the nominal mid-band frequency: a few % from the exact value
    assert band_method_a_w(b, f, "Wk") == pytest.approx(weighted_rms(x, fs, "Wk"), rel=0.03)
    # and the weighted bands add up to the weighted r.m.s. (Parseval)
    _, bw = third_octave_spectrum(x, fs, "Wk")
    assert np.sqrt(np.sum(bw ** 2)) == pytest.approx(weighted_rms(x, fs, "Wk"), rel=0.01)
