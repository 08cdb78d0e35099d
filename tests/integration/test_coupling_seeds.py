"""`hislo reproduce thesis --coupling both --seeds`'s table on a tiny scenario (slow: six
DEM runs of one pass, ~2 min on the shared 2 cores).

The dumping tests' 2:1 model, one pass of 5 % of the payload (as
tests/integration/test_coupling_comparison.py), seeds 1 and 2, one height. First the
thesis tables' ensemble of that height (:func:`run_dem_ensemble` in ``dem_Ht_4.00m/``, as
:func:`hislo.reporting.reproduce.dem_ensemble_tables` lays it out), then the comparison
over the seeds on the processes executor, then again on the serial executor after one
two-way member was deleted. A DEM run is chaotic: nothing here depends on where a sphere
lands. What is checked is bookkeeping and statistics:

- the members differ between seeds (two fills, two realisations);
- the table's means and intervals are scipy.stats' Student-t interval of each
  coupling's members and scipy's Welch interval of the difference of the means (the
  table holds 6 significant digits: rel 1e-5), ``difference_beyond_scatter`` says
  whether that interval excludes 0;
- the one-way members' DEM runs are the thesis tables' members, resumed, not run again
  (their pass files untouched, the same pass-1 peak to the last digit);
- a rerun recomputes only the missing member, on the serial executor, and it equals the
  processes executor's (same seed, same inputs: the engine is deterministic across
  thread counts and processes, docs/dem.md; BLAS single-threaded in every case,
  hislo.study.executors.run_case), the rest taken from the first run; a third run
  computes nothing.
"""

import json
import math
import shutil

import numpy as np
import pytest

from hislo.io import read_csv_columns
from small_dumping import MINI_SETTINGS, mini_scenario

SEEDS = (1, 2)
H = 4.0


def _case():
    from hislo.dumping.settings import DumpSettings

    sc = mini_scenario()
    sc = sc.with_updates({"plan.passes": 1,
                          "shovel.payload_per_pass_kg": 0.05 * sc.shovel.payload_per_pass_kg})
    dem = DumpSettings(**{**MINI_SETTINGS, "mass_scale": 1.0, "write_vtk": False,
                          "pass_max_s": 3.0, "n_threads": 1})
    return sc, dem


def _rows(folder) -> dict[int, dict]:
    return {s: json.loads((folder / f"seed_{s}" / "member.json").read_text())["row"]
            for s in SEEDS}


def _num(cell: str) -> float:
    return float(cell) if cell != "" else math.nan


def _check_intervals(cols, one_rows, two_rows):
    from scipy import stats

    for i, q in enumerate(cols["quantity"]):
        one = np.array([one_rows[s][q] for s in SEEDS], float)
        two = np.array([two_rows[s][q] for s in SEEDS], float)
        if not (np.all(np.isfinite(one)) and np.all(np.isfinite(two))):
            assert cols["difference_beyond_scatter"][i] == ""  # e.g. pass 2 of one pass
            continue
        assert int(cols["n"][i]) == len(SEEDS)
        for c, v in (("one_way", one), ("two_way", two)):
            assert _num(cols[c][i]) == pytest.approx(v.mean(), rel=1e-5)
            if v.std() == 0:
                continue
            lo, hi = stats.t.interval(0.95, v.size - 1, loc=v.mean(), scale=stats.sem(v))
            assert _num(cols[f"{c}_ci95_low"][i]) == pytest.approx(lo, rel=1e-5, abs=1e-9)
            assert _num(cols[f"{c}_ci95_high"][i]) == pytest.approx(hi, rel=1e-5, abs=1e-9)
        if one.std() == 0 and two.std() == 0:
            continue
        ci = stats.ttest_ind(two, one, equal_var=False).confidence_interval(0.95)
        lo, hi = _num(cols["difference_ci95_low"][i]), _num(cols["difference_ci95_high"][i])
        assert lo == pytest.approx(ci.low, rel=1e-5, abs=1e-9)
        assert hi == pytest.approx(ci.high, rel=1e-5, abs=1e-9)
        assert cols["difference_beyond_scatter"][i] == str(bool(lo > 0 or hi < 0))
        assert _num(cols["difference_percent"][i]) == pytest.approx(
            100 * (two.mean() - one.mean()) / one.mean(), rel=1e-4)


@pytest.mark.slow
def test_coupling_comparison_over_seeds(tmp_path):
    pytest.importorskip("hislo.dumping.runner")
    from hislo.study.coupling import (BASE_COLUMNS, COMPARISON_QUANTITIES, SEED_COLUMNS,
                                      coupling_comparison)
    from hislo.study.dem_ensemble import run_dem_ensemble

    sc, dem = _case()
    thesis = tmp_path / "dem_Ht_4.00m"  # the thesis tables' ensemble of this height
    run_dem_ensemble(sc, dem, SEEDS, thesis, executor="processes", workers=2)
    done = {p: p.stat().st_mtime_ns for p in thesis.glob("seed_*/work/pass*")}
    assert done
    said = []
    path = coupling_comparison(tmp_path, {H: sc}, dem, "both", said.append, seeds=SEEDS,
                               executor="processes", workers=2)
    cols = read_csv_columns(path)
    assert list(cols) == list(BASE_COLUMNS + SEED_COLUMNS)
    assert cols["quantity"] == [q for q, _ in COMPARISON_QUANTITIES]
    one_rows, two_rows = _rows(tmp_path / "dem_Ht_4.00m_one_way"), _rows(
        tmp_path / "dem_Ht_4.00m_two_way")
    # the members differ between seeds
    for rows in (one_rows, two_rows):
        assert rows[1]["pass1_peak_dynamic_force_kN"] != rows[2]["pass1_peak_dynamic_force_kN"]
        assert rows[1]["seat_rms_z_m_s2"] > 0 and rows[2]["lumbar_rms_z_m_s2"] > 0
    _check_intervals(cols, one_rows, two_rows)
    # the one-way members ran on the thesis tables' runs: resumed, not recomputed
    assert {p: p.stat().st_mtime_ns for p in thesis.glob("seed_*/work/pass*")} == done
    thesis_rows = _rows(thesis)
    for s in SEEDS:
        assert one_rows[s]["pass1_peak_dynamic_force_kN"] == \
            thesis_rows[s]["pass1_peak_dynamic_force_kN"]
        assert not (tmp_path / "dem_Ht_4.00m_one_way" / f"seed_{s}" / "work").exists()
        summary = json.loads((tmp_path / "dem_Ht_4.00m_two_way" / f"seed_{s}"
                              / "summary.json").read_text())
        assert (summary["coupling"], summary["settings"]["seed"]) == ("two-way", s)
    assert any("one-way (body held fixed" in m for m in said)
    assert any("two-way (body riding on the truck's suspension" in m for m in said)
    # a rerun on the serial executor computes only the deleted member, the same numbers
    first = path.read_text()
    shutil.rmtree(tmp_path / "dem_Ht_4.00m_two_way" / "seed_2")
    said.clear()
    coupling_comparison(tmp_path, {H: sc}, dem, "both", said.append, seeds=SEEDS)
    kept = [m for m in said if "kept from an earlier run" in m]
    assert len(kept) == 3 and any("two-way, seed 2 finished" in m for m in said)
    assert path.read_text() == first
    said.clear()  # and once more: nothing left to compute
    coupling_comparison(tmp_path, {H: sc}, dem, "both", said.append, seeds=SEEDS)
    assert sum("kept from an earlier run" in m for m in said) == 4
    assert not any(" finished in " in m for m in said)
    assert path.read_text() == first
