"""A whole 8-hour shift at 1 kHz through the streaming evaluator (slow: ~30 s)."""

import numpy as np
import pytest

from hislo.iso2631 import weighting_gain
from hislo.iso2631.streaming import StreamingEvaluator


def _white_noise_a_w(name, sigma, fs):
    """a_w of white noise: sigma [2/fs integral_0^fs/2 |W(f)|^2 df]^(1/2) (Parseval)."""
    f = np.linspace(0.0, fs / 2, 2_000_001)
    return sigma * np.sqrt(np.trapezoid(weighting_gain(name, f) ** 2, f) * 2 / fs)


def _stream(hours, fs, sigma):
    rng = np.random.default_rng(21)
    ev = StreamingEvaluator(fs, dc_offset_m_s2=(0.0, 0.0, 0.0))
    n = int(hours * 3600 * fs)
    for i in range(0, n, 1 << 20):
        ev.update(sigma * rng.standard_normal((min(1 << 20, n - i), 3)))
    return ev.result(exposure_s=8 * 3600)


def test_ten_minutes_of_white_noise_matches_parseval():
    res = _stream(10 / 60, 1000.0, 0.4)
    for axis, w in (("x", "Wd"), ("y", "Wd"), ("z", "Wk")):
        # Wd passes ~2 Hz of effective bandwidth: 10 min gives ~1.5 % statistical scatter
        assert res.axes[axis].a_w_m_s2 == pytest.approx(_white_noise_a_w(w, 0.4, 1000.0),
                                                        rel=0.05)


@pytest.mark.slow
def test_eight_hour_shift_streams_and_matches_parseval():
    res = _stream(8.0, 1000.0, 0.4)
    assert res.duration_s == pytest.approx(8 * 3600)
    for axis, w in (("x", "Wd"), ("y", "Wd"), ("z", "Wk")):
        a_w = _white_noise_a_w(w, 0.4, 1000.0)
        assert res.axes[axis].a_w_m_s2 == pytest.approx(a_w, rel=3e-3)
        # stationary Gaussian: VDV^4 = 3 a_w^4 T (fourth moment of a normal variable)
        assert res.axes[axis].vdv_m_s1_75 == pytest.approx(a_w * (3 * 8 * 3600) ** 0.25,
                                                           rel=5e-3)
    assert res.a8_m_s2 == pytest.approx(res.a_health_m_s2)
