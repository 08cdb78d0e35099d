"""Shift recordings: loading shocks found, their VDV share, exposure with and without."""

import numpy as np
import pytest

from hislo.iso2631 import evaluate
from hislo.iso2631.shocks import analyse_shift, find_shock_windows

from .conftest import SHIFT_FS_HZ as FS
from .conftest import SHIFT_SHOCK_TIMES_S as SHOCK_TIMES
from .conftest import synthetic_shift as _shift


def test_finds_every_loading_shock():
    res = analyse_shift(_shift(), FS, exposure_s=8 * 3600)
    assert len(res.shocks) == len(SHOCK_TIMES)
    for s, t0 in zip(res.shocks, SHOCK_TIMES):
        assert s.start_s <= t0 + 0.05 <= s.end_s
        assert abs(s.peak_time_s - (t0 + 0.05)) < 0.2
        assert s.peak_m_s2 == pytest.approx(15.0, rel=0.15)
    # the shocks carry most of the fourth-power dose; shares are fractions of VDV_z^4
    assert 0.5 < res.shock_vdv4_share < 1.0
    assert res.without_shocks.vdv8_m_s1_75 < res.with_shocks.vdv8_m_s1_75
    assert res.without_shocks.a8_m_s2 < res.with_shocks.a8_m_s2
    # the quiet part is the 0.3 m/s^2 background (Wk near 1 in 4-20 Hz... a little less)
    assert res.without_shocks.a_w_axes_m_s2[2] == pytest.approx(
        evaluate(_shift(amp=0.0), FS, spinal=False).axes["z"].a_w_m_s2, rel=0.03)
    assert res.to_dict()["n_shocks"] == len(SHOCK_TIMES)


def test_with_shocks_matches_evaluate():
    a = _shift()
    res = analyse_shift(a, FS, exposure_s=6 * 3600)
    full = evaluate(a, FS, exposure_s=6 * 3600, spinal=False)
    assert res.with_shocks.a8_m_s2 == pytest.approx(full.a8_m_s2, rel=1e-9)
    assert res.with_shocks.vdv8_m_s1_75 == pytest.approx(full.vdv8_m_s1_75, rel=1e-9)


def test_no_shocks_in_background_only():
    res = analyse_shift(_shift(amp=0.0), FS)
    assert res.shocks == ()
    assert res.without_shocks.a8_m_s2 == pytest.approx(res.with_shocks.a8_m_s2)


def test_window_grouping():
    x = np.zeros(2000)
    x[[100, 150, 1000]] = 5.0
    w = find_shock_windows(x, 100.0, 1.0, min_gap_s=1.0, pre_s=0.1, post_s=0.2)
    assert w == [(90, 171), (990, 1021)]
