"""Thesis tables from DEM results: exact reference columns, percentages, comparison rows."""

import csv
from pathlib import Path

import pytest

from hislo.dumping import reproduce as rp

REF = Path("/work/shared/reference/thesis")


def test_columns_are_the_reference_columns():
    for name, cols in (("tables_6_3_to_6_5_dem_passes_kN.csv", rp.PASSES_COLUMNS),
                       ("tables_6_6_6_7_dem_percent.csv", rp.PERCENT_COLUMNS),
                       ("dem_timeline_s.csv", rp.TIMELINE_COLUMNS)):
        if (REF / name).is_file():
            assert next(csv.reader(open(REF / name))) == cols


def test_thesis_constants_match_the_reference_csv():
    if not (REF / "tables_6_3_to_6_5_dem_passes_kN.csv").is_file():
        pytest.skip("reference tables not available")
    for row in csv.DictReader(open(REF / "tables_6_3_to_6_5_dem_passes_kN.csv")):
        h = round(float(row["dumping_distance_Ht_m"]), 2)
        assert rp.THESIS_PASSES[h] == pytest.approx(
            [float(row[c]) for c in rp.PASSES_COLUMNS[1:]])
    for row in csv.DictReader(open(REF / "dem_timeline_s.csv")):
        h = round(float(row["dumping_distance_Ht_m"]), 2)
        assert rp.THESIS_TIMELINE[h] == pytest.approx(
            [float(row[c]) for c in rp.TIMELINE_COLUMNS[1:]])


def test_tables_and_comparison_from_runs(mini_run):
    _, res = mini_run
    results = {7.33: res, 4.90: res}  # the same run under two labels: percentages are 0
    tabs = rp.table_rows(results)
    p = tabs["passes"]
    f1, f2 = res.figures
    assert p["pass1_peak_kN"][0] == pytest.approx(f1.peak_dynamic_N / 1e3)
    assert p["static_load_kN"][0] == pytest.approx(f1.static_after_N / 1e3)
    assert p["cushioning_percent"][0] == pytest.approx(
        100 * (f1.peak_dynamic_N - f2.peak_dynamic_N) / f1.peak_dynamic_N)
    assert tabs["percent"]["percent_reduction_vs_7.33"] == [0.0, 0.0]
    cmp = rp.comparison_rows(results)
    for d, why in zip(cmp["diff_vs_thesis_percent"], cmp["explanation"]):
        assert (why != "") == (d is not None and abs(d) > 10)
    static = [i for i, q in enumerate(cmp["quantity"]) if q == "static_load_kN"]
    assert all("half the weight" in cmp["explanation"][i] for i in static)
