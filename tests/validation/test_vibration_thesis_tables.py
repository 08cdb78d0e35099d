"""hislo's calibrated CAT 793D against Ali (2016) Tables 5.4 and 6.8 (MSC ADAMS results).

Reference values are read from tests/data/thesis/ (copies of the thesis's tables, as
printed). Tolerances are those of issue 5: first-pass seat z within 10 %, lumbar and
cervical z within 15 % (Table 5.4, after calibration); seat r.m.s. falling monotonically by
5-30 % from H_t = 7.33 m to 4.90 m (Table 6.8's trend: the thesis has 3.189 -> 2.862,
-10.3 %).
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from hislo.vibration.calibrate import aouad_force, pass_rms, LOAD
from hislo.vibration.reproduce import seat_rms_by_height, thesis_vibration_tables
from hislo.vibration.response import truck_response

DATA = Path(__file__).parents[1] / "data" / "thesis"


def read(name):
    with open(DATA / name, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def table_5_4_response():
    force = aouad_force(2000.0)
    r = truck_response(force, None, ("seat", "lumbar", "cervical"), load=LOAD)
    return {p: pass_rms(r, force, p) for p in ("seat", "lumbar", "cervical")}


@pytest.mark.parametrize("location,tol", [("seat", 0.10), ("lumbar", 0.15), ("cervical", 0.15)])
def test_table_5_4_first_pass_vertical_rms(table_5_4_response, location, tol):
    """Ali (2016) Table 5.4 (Aouad & Frimpong 2013): seat 3.56, lumbar 1.12, cervical 0.90 m/s²."""
    ref = {r["location"]: float(r["z_up_down_m_s2"]) for r in read(
        "table_5_4_aouad_frimpong_2013_rms.csv") if r["pass"] == "1"}
    got = table_5_4_response[location][0, 2]
    assert got == pytest.approx(ref[location], rel=tol)


def test_table_6_8_trend_seat_rms_falls_5_to_30_percent():
    heights = [7.33, 6.33, 6.00, 5.50, 5.33, 5.00, 4.90]
    res = seat_rms_by_height(heights, "thesis-triangular")
    rms = res["rms"]
    assert np.all(np.diff(rms) < 0), rms
    drop = 1 - rms[-1] / rms[0]
    assert 0.05 <= drop <= 0.30, drop
    thesis = [float(r["seat_vertical_rms_m_s2"]) for r in read("tables_6_8_6_9_seat_rms.csv")]
    assert 1 - thesis[-1] / thesis[0] == pytest.approx(0.1025, abs=1e-3)   # the thesis's own


def test_reproduced_tables_keep_the_reference_columns(tmp_path):
    paths = thesis_vibration_tables(tmp_path, [7.33, 4.90])
    names = {p.name for p in paths}
    for ref in ("table_5_4_aouad_frimpong_2013_rms.csv", "table_5_5_rms_new_vs_aouad.csv",
                "tables_6_8_6_9_seat_rms.csv"):
        assert ref in names
        with open(DATA / ref) as fh:
            head_ref = fh.readline().strip().split(",")
        with open(tmp_path / ref) as fh:
            head = fh.readline().strip().split(",")
        assert head[:len(head_ref)] == head_ref
    assert {"fig_6_21_seat_rms.png", "fig_6_22_seat_rms_reduction.png"} <= names
    rows = list(csv.DictReader(open(tmp_path / "tables_6_8_6_9_seat_rms.csv")))
    assert [float(r["dumping_distance_Ht_m"]) for r in rows] == [7.33, 4.90]
    assert all(float(r["seat_vertical_rms_m_s2"]) > 0 for r in rows)
    t54 = list(csv.DictReader(open(tmp_path / "table_5_4_aouad_frimpong_2013_rms.csv")))
    assert len(t54) == 6 and all(float(r["a_wz_Wk_m_s2"]) > 0 for r in t54)
