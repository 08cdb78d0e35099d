"""Exposure arithmetic against the published anchors compiled in
shared/reference/iso2631/evaluation-notes.md (sections 2.2 and 7)."""

import pytest

from hislo.iso2631 import a8_m_s2, estimated_vdv, hgcz_zone, vdv_zone


def test_thesis_loading_window_illustration():
    # notes section 7: thesis a_w = 3.56 m/s^2 over 800 s of impacts per shift
    assert a8_m_s2(3.56, 800.0) == pytest.approx(0.59, abs=0.005)     # "0.59 m/s^2"
    assert estimated_vdv(3.56, 800.0) == pytest.approx(26.5, abs=0.05)  # "26.5 m/s^1.75"


def test_niosh_2018_classifications():
    # NIOSH 2018 Tables 2 and 3 as quoted in the notes: a_wz 0.49 within, 0.35 below (8 h);
    # VDV 16 within, 23 above
    for form in ("B.1", "B.2"):
        assert hgcz_zone(0.49, 8 * 3600, form) == "within"
        assert hgcz_zone(0.35, 8 * 3600, form) == "below"
    assert vdv_zone(16.0) == "within"
    assert vdv_zone(23.0) == "above"
