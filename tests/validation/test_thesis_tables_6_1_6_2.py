"""Ali (2016) Tables 4.2–4.8, 6.1 and 6.2, recomputed with eq. 3.32 and compared.

Tolerances (issue 2): Table 6.1 within 1 % in every cell, Table 6.2 within 0.8 points.
The thesis read Table 6.1 off MAPLE plots; its values lie 0.2–1.0 % below eq. 3.32
evaluated exactly. The 1 % is taken relative to hislo's exact value: the worst cell,
M = 3 at H_t = 4.90 m (thesis 172 kN, eq. 3.32 173.73 kN), is 0.995 % of the exact value
(1.005 % of the printed one).
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from hislo.reporting.thesis_data import THESIS_HEIGHTS_M, height_column, thesis_table
from hislo.reporting.thesis_math import (SUB_PASSES, experiments_table, peak_table_kN,
                                         percent_vs_first)
from hislo.scenario import default_scenario

BASE = default_scenario()


@pytest.fixture(scope="module")
def peaks():
    return peak_table_kN(BASE, THESIS_HEIGHTS_M)


def _ref_grid(name):
    _, rows = thesis_table(name)
    return np.array([[float(r[height_column(h)]) for h in THESIS_HEIGHTS_M] for r in rows])


def test_table_6_1_every_cell_within_1_percent(peaks):
    ref = _ref_grid("table_6_1_math_peak_force_kN")
    rel = np.abs(peaks - ref) / peaks
    assert rel.max() <= 0.01, f"worst cell {rel.max():.4%}"
    # and the thesis values are plot readings: never above the exact apex
    assert np.all(ref <= peaks + 0.5)


def test_table_6_2_every_cell_within_0_8_points(peaks):
    ref = _ref_grid("table_6_2_math_percent_vs_7.33_M0")
    assert np.abs(percent_vs_first(peaks) - ref).max() <= 0.8


def test_tables_4_2_to_4_8_geometry():
    exp = experiments_table(BASE, THESIS_HEIGHTS_M)
    _, ref = thesis_table("tables_4_2_to_4_8_experiments")
    for i, r in enumerate(ref):
        assert exp["dumping_distance_Ht_m"][i] == pytest.approx(float(r["dumping_distance_Ht_m"]))
        assert exp["clearance_D_m"][i] == pytest.approx(float(r["clearance_D_m"]), abs=1e-9)
        # B = 5.871 m (Table 5.1) against the tables' rounded 5.87 m
        assert exp["shovel_dumping_height_A_m"][i] == pytest.approx(
            float(r["shovel_dumping_height_A_m"]), abs=0.0015)


def test_reproduce_writes_the_reference_names_and_columns(tmp_path):
    from hislo.reporting.thesis_math import write_math_tables

    ref_dir = Path(__file__).resolve().parents[2] / "src" / "hislo" / "data" / "thesis"
    paths, rows = write_math_tables(BASE, THESIS_HEIGHTS_M, tmp_path)
    names = {p.name for p in paths}
    for name in ("tables_4_2_to_4_8_experiments.csv", "table_6_1_math_peak_force_kN.csv",
                 "table_6_2_math_percent_vs_7.33_M0.csv"):
        assert name in names
        with open(tmp_path / name) as fh, open(ref_dir / name) as ref:
            assert next(csv.reader(fh)) == next(csv.reader(ref))
    assert len([r for r in rows if r["table"] == "table_6_1_math_peak_force_kN"]) == 28
