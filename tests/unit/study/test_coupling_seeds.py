"""The one-way/two-way comparison over seeds without a DEM run: the statistics of a row
against scipy.stats, and the ensembles it asks for (a stand-in for
:func:`hislo.study.dem_ensemble.run_case_ensemble`). The DEM runs themselves:
tests/integration/test_coupling_seeds.py (slow)."""

import math
from pathlib import Path

import numpy as np
import pytest

from hislo.errors import InputError
from hislo.io import read_csv_columns
from hislo.study.coupling import (BASE_COLUMNS, COMPARISON_QUANTITIES, SEED_COLUMNS,
                                  case_figures, coupling_comparison, seed_comparison_row)


def _row(one, two) -> dict:
    return dict(zip(BASE_COLUMNS[3:] + SEED_COLUMNS, seed_comparison_row(one, two)))


def test_a_row_is_scipys_t_and_welch_intervals():
    from scipy import stats

    one, two = [612.0, 655.0, 640.0, 598.0], [700.0, 690.0, 745.0]
    r = _row(one, two)
    assert r["one_way"] == pytest.approx(np.mean(one), rel=1e-12)
    assert r["two_way"] == pytest.approx(np.mean(two), rel=1e-12)
    assert r["difference_percent"] == pytest.approx(
        100 * (np.mean(two) - np.mean(one)) / np.mean(one), rel=1e-12)
    assert r["n"] == 3  # the smaller count where the couplings differ
    for c, v in (("one_way", one), ("two_way", two)):
        lo, hi = stats.t.interval(0.95, len(v) - 1, loc=np.mean(v), scale=stats.sem(v))
        assert (r[f"{c}_ci95_low"], r[f"{c}_ci95_high"]) == pytest.approx((lo, hi), rel=1e-12)
    ci = stats.ttest_ind(two, one, equal_var=False).confidence_interval(0.95)
    assert (r["difference_ci95_low"], r["difference_ci95_high"]) == pytest.approx(
        (ci.low, ci.high), rel=1e-12)
    assert r["difference_beyond_scatter"] is True  # the interval lies above 0


def test_beyond_scatter_only_where_the_interval_excludes_zero():
    assert _row([1.0, 2.0, 3.0], [1.5, 2.5, 3.5])["difference_beyond_scatter"] is False
    assert _row([5.0, 5.1, 4.9], [1.0, 1.1, 0.9])["difference_beyond_scatter"] is True
    one = _row([1.0], [2.0])  # an ensemble of one: means, no interval
    assert (one["one_way"], one["two_way"], one["n"]) == (1.0, 2.0, 1)
    assert math.isnan(one["difference_ci95_low"]) and one["difference_beyond_scatter"] is None


def test_missing_values_and_no_one_way_run():
    r = _row([1.0, float("nan"), 3.0], [2.0, 2.5, None])
    assert (r["one_way"], r["two_way"], r["n"]) == (2.0, 2.25, 2)
    r = _row(None, [2.0, 4.0])  # --coupling two-way: the two-way column only
    assert math.isnan(r["one_way"]) and r["two_way"] == 3.0
    assert math.isnan(r["difference_ci95_low"]) and r["difference_beyond_scatter"] is None
    r = _row([], [])  # a figure no member has (pass 2 of a one-pass plan)
    assert math.isnan(r["two_way"]) and r["n"] == 0


class _Ensemble:
    def __init__(self, members):
        self.members = members


def test_the_ensembles_their_folders_and_the_table(tmp_path, monkeypatch):
    """One ensemble of whole cases per coupling and height, on the given executor; the
    one-way members' runs in the thesis tables' folders (dem_Ht_<h>m/seed_<n>/)."""
    import hislo.study.dem_ensemble as ens

    calls = []
    values = {"one-way": [600.0, 640.0], "two-way": [610.0, 700.0]}

    def fake(scenario, settings, seeds, out_dir, **kw):
        coupling = settings.impact_options["coupling"]
        calls.append((Path(out_dir).name, coupling, settings.impact_options["settings"]
                      ["coupling"], kw["run_dir"], kw["figures"], kw["executor"], seeds))
        for s in seeds:
            kw["on_member"]({"seed": s, "row": {}, "wall_s": 60.0}, "computed")
        return _Ensemble({"seed": list(seeds),
                          "pass1_peak_dynamic_force_kN": values[coupling]}), None

    monkeypatch.setattr(ens, "run_case_ensemble", fake)
    from hislo.dumping.settings import DumpSettings

    said = []
    path = coupling_comparison(tmp_path, {4.9: None, 7.33: None}, DumpSettings(), "both",
                               said.append, seeds="2", executor="processes", workers=2)
    assert [c[:3] for c in calls] == [
        ("dem_Ht_7.33m_one_way", "one-way", "one-way"),
        ("dem_Ht_7.33m_two_way", "two-way", "two-way"),
        ("dem_Ht_4.90m_one_way", "one-way", "one-way"),
        ("dem_Ht_4.90m_two_way", "two-way", "two-way")]
    assert calls[0][3] == tmp_path / "dem_Ht_7.33m" and calls[1][3] is None
    assert all(c[4] is case_figures and c[5] == "processes" and c[6] == (1, 2) for c in calls)
    assert any("seed 2 finished in 1.0 min (2 of 2)" in m for m in said)
    cols = read_csv_columns(path)
    assert list(cols) == list(BASE_COLUMNS + SEED_COLUMNS)
    assert len(cols["quantity"]) == 2 * len(COMPARISON_QUANTITIES)
    i = cols["quantity"].index("pass1_peak_dynamic_force_kN")
    assert cols["dumping_distance_Ht_m"][i] == "7.33"
    assert (float(cols["one_way"][i]), float(cols["two_way"][i])) == (620.0, 655.0)
    assert cols["n"][i] == "2" and cols["difference_beyond_scatter"][i] == "False"
    j = cols["quantity"].index("seat_rms_z_m_s2")  # no member has it here
    assert cols["two_way"][j] == "" and cols["difference_beyond_scatter"][j] == ""


def test_the_comparison_still_needs_a_two_way_run():
    from hislo.dumping.settings import DumpSettings

    with pytest.raises(InputError, match="two-way or both"):
        coupling_comparison(Path("."), {}, DumpSettings(), "one-way", seeds="2")


def test_the_command_refuses_what_it_cannot_run(tmp_path, capsys):
    from hislo.cli import main

    for args, word in ((["--coupling", "both", "--skip-dem", "--seeds", "2"], "--seeds"),
                       (["--coupling", "both", "--skip-dem"], "--skip-dem"),
                       (["--coupling", "both", "--workers", "2"], "--workers")):
        with pytest.raises(SystemExit) as exc:
            main(["reproduce", "thesis", *args, "--out", str(tmp_path / "o")])
        assert exc.value.code == 2
        assert word in capsys.readouterr().err


def test_the_console_sums_up_what_two_way_changes(tmp_path):
    from hislo.io import write_csv_atomic
    from hislo.reporting.cli import coupling_lines

    base = {"dumping_distance_Ht_m": [7.33, 7.33], "quantity": ["a8_m_s2", "spilled_kg"],
            "unit": ["m/s2", "kg"], "one_way": [0.626, 1.0], "two_way": [0.648, 2.0],
            "difference_percent": [3.5, 100.0]}
    write_csv_atomic(tmp_path / "one.csv", base)
    assert coupling_lines(tmp_path / "one.csv") == [
        "H_t = 7.33 m, operator's daily exposure A(8): one-way 0.626 m/s², two-way "
        "0.648 m/s² (+3.5 %; one seed each: may lie inside the seed scatter)"]
    seeds = {**base, "n": [4, 4], "difference_beyond_scatter": [False, True]}
    write_csv_atomic(tmp_path / "seeds.csv", seeds)
    assert coupling_lines(tmp_path / "seeds.csv")[0].endswith(
        "(+3.5 %; within the seed scatter, 95 % interval of 4 seeds)")
    assert coupling_lines(tmp_path / "missing.csv") == []
