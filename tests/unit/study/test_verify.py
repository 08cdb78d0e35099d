"""Checking a recommendation with the DEM (issue 15.6, second bullet).

The statistics on synthetic members (the Welch interval equals scipy's, the verdicts);
then the whole check at a tiny DEM scale (half of a 5.4 t pass of the small scenario, one
pass cut 1 s after the door opens, about 115 spheres, one thread) with 2 seeds on a 2-candidate grid: these check the
machinery, not DEM physics.
"""

import csv
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats
from small_dumping import mini_scenario

from hislo.study.case import RunSettings
from hislo.study.optimise import optimise_plan
from hislo.study.verify import (VERIFICATION_FILE, gain_verdict, plan_stats,
                                verification_block, verify_recommendation, welch_interval)

#: DumpSettings of the tiny members (as tests/unit/study/test_ensemble_dem.py)
TINY = dict(dipper_x_from_front_fraction=0.5, pass_max_s=1.0, fill_settle_max_s=1.0,
            fill_friction_settle_s=0.3, door_delay_s=0.05, write_vtk=False, write_pngs=False,
            n_threads=1)


def test_welch_interval_is_scipys():
    a, b = [9.1, 9.6, 8.7, 9.9], [8.1, 8.4, 8.0]
    iv = welch_interval(a, b)
    ref = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    # same formula, same t quantile: equal to round-off
    assert iv["low"] == pytest.approx(ref.low, rel=1e-12)
    assert iv["high"] == pytest.approx(ref.high, rel=1e-12)
    assert iv["difference"] == pytest.approx(np.mean(a) - np.mean(b), rel=1e-15)
    assert iv["n"] == [4, 3]


def test_verdicts():
    assert gain_verdict(welch_interval([10.0, 10.2, 10.1], [8.0, 8.1, 7.9])) == "confirmed"
    assert gain_verdict(welch_interval([8.0, 8.1, 7.9], [10.0, 10.2, 10.1])) == "contradicted"
    assert gain_verdict(welch_interval([9.0, 11.0, 10.0], [9.5, 10.5, 9.0])) == "not confirmed"
    one = welch_interval([10.0], [8.0])
    assert math.isnan(one["low"]) and gain_verdict(one) == "no interval"
    same = welch_interval([2.0, 2.0], [1.0, 1.0])  # no spread: a degenerate interval
    assert (same["low"], same["high"], gain_verdict(same)) == (1.0, 1.0, "confirmed")


def _plan(role, h, values, peaks, search):
    members = {"seed": list(range(1, len(values) + 1)), "vdv8_m_s1_75": values,
               "pass1_peak_dynamic_force_kN": peaks,
               "pass2_peak_dynamic_force_kN": [p - 10 for p in peaks]}
    return {"role": role, "dump_height_m": h, "sub_passes": 0, "door_opening_time_s": 1.0,
            "search_value": search, "search_in_range": True, "folder": "x",
            **plan_stats(members, "vdv8_m_s1_75")}


def test_the_peak_load_is_the_dem_s_not_the_momentum_flux_check():
    """A member's peak load is the largest of its passes' DEM dynamic peaks: the
    momentum-flux check of the same pass (pass<k>_momentum_flux_peak_dynamic_force_kN,
    larger here) ends with the same name and was once taken for it."""
    from hislo.study.verify import member_peaks_kN

    members = {"seed": [1, 2], "pass1_peak_dynamic_force_kN": [1166.0, 1207.0],
               "pass2_peak_dynamic_force_kN": [991.0, 1300.0],
               "pass1_momentum_flux_peak_dynamic_force_kN": [1226.0, 1373.0]}
    assert member_peaks_kN(members) == [1166.0, 1300.0]


def test_block_from_synthetic_members():
    res = SimpleNamespace(column="vdv8_m_s1_75", objective="vdv8",
                          settings={"impact_model": "momentum-flux"})
    plans = [_plan("recommended", 6.4, [15.0, 15.4, 15.2], [600, 640, 620], 16.0),
             _plan("scenario", 7.33, [18.0, 18.6, 18.3], [700, 690, 720], 18.2),
             _plan("runner-up", 6.8, [17.5, 15.0, 19.0], [650, 660, 640], 17.0)]
    block = verification_block(res, plans, 1.0)
    rec, ref, ru = block["plans"]
    assert ref["gain"] is None and block["verdict"] == rec["gain"]["verdict"] == "confirmed"
    assert rec["gain"]["difference"] == pytest.approx(18.3 - 15.2, rel=1e-12)
    assert rec["gain"]["search_gain"] == pytest.approx(2.2, rel=1e-12)
    assert ru["gain"]["verdict"] == "not confirmed"
    lo, hi = stats.t.interval(0.95, 2, loc=15.2, scale=np.std([15.0, 15.4, 15.2], ddof=1)
                              / math.sqrt(3))
    assert (rec["ci95_low"], rec["ci95_high"]) == pytest.approx((lo, hi), rel=1e-12)
    assert rec["peak_mean_kN"] == pytest.approx(620.0, rel=1e-12)  # the larger pass peak
    assert any(w.startswith("The DEM confirms the gain") for w in block["words"])


@pytest.fixture(scope="module")
def tiny_check(tmp_path_factory):
    """A 2-height search (momentum-flux, peak force) of the one-pass small scenario, then
    its DEM check with seeds 1 and 2 at half of a 5.4 t pass (about 115 spheres)."""
    out = tmp_path_factory.mktemp("verify")
    sc = mini_scenario().with_updates({"plan.passes": 1, "shovel.payload_per_pass_kg": 5400.0,
                                       "shift.loading_window_s": 70.0,
                                       "shift.loads_per_shift": 40})
    res = optimise_plan(sc, RunSettings("momentum-flux", sample_rate_hz=500.0), "peak-force",
                        heights=[3.5, 4.0], sub_passes=(0,), cycle_budget_s=100.0,
                        progress=False, allow_out_of_range=True)
    block = verify_recommendation(res, sc, "2", mass_scale=0.5, dem_settings=TINY,
                                  out_dir=out)
    return res, block, out


def test_tiny_dem_check_of_a_two_candidate_search(tiny_check):
    res, block, out = tiny_check
    roles = [p["role"] for p in block["plans"]]
    # the lower dump is recommended; the scenario's 4.0 m is also the only runner-up
    assert roles == ["recommended", "scenario+runner-up"]
    assert res.best["dump_height_m"] == 3.5
    for p in block["plans"]:
        assert p["n"] == 2 and p["seeds"] == [1, 2]
        assert p["peak_mean_kN"] > 0 and np.isfinite(p["ci95_low"])
    assert block["verdict"] in ("confirmed", "not confirmed", "contradicted")
    rows = list(csv.DictReader(open(out / VERIFICATION_FILE)))
    assert [r["role"] for r in rows] == roles and rows[0]["n_seeds"] == "2"
    assert "mean_peak_dynamic_force_kN" in rows[0] and rows[0]["mass_scale"] == "0.5"
    rec = json.loads(json.dumps(res.recommendation(), default=str))
    assert rec["verification"]["verdict"] == block["verdict"]
    assert "0.5 of the pass mass" in block["words"][0]


def _small_file(tmp_path):
    from hislo.scenario import save_scenario

    scen = tmp_path / "small.toml"
    save_scenario(mini_scenario().with_updates({
        "plan.passes": 1, "shovel.payload_per_pass_kg": 5400.0,
        "shift.loading_window_s": 70.0, "shift.loads_per_shift": 40}), scen)
    return scen


@pytest.mark.slow
def test_optimise_verify_from_the_command_line(tmp_path, capsys):
    """``hislo optimise --verify dem``: one seed a plan (no interval, said), the table and
    the recommendation's block written, the check in the explanation (slow: the DEM's
    default phases and threads)."""
    from hislo.cli import main

    out = tmp_path / "opt"
    main(["optimise", str(_small_file(tmp_path)), "--objective", "peak-force",
          "--heights", "3.5,4.0", "--sub-passes", "0", "--cycle-budget-s", "100",
          "--sample-rate-hz", "500", "--allow-out-of-range", "--verify", "dem",
          "--seeds", "1", "--verify-mass-scale", "0.5", "--out", str(out)])
    rec = json.loads((out / "recommendation.json").read_text())
    assert rec["verification"]["verdict"] in ("no interval", "same plan")
    assert [p["n"] for p in rec["verification"]["plans"]] == [1] * len(
        rec["verification"]["plans"])
    assert any(s.startswith("DEM check: ") for s in rec["explanation"]["sentences"])
    assert (out / "verification" / VERIFICATION_FILE).is_file()
    assert "DEM check: " in " ".join(capsys.readouterr().err.split())


@pytest.mark.slow
def test_run_verify_from_the_command_line(tmp_path):
    """``hislo run --verify dem``: summary.json's recommendation carries the check, and the
    report's explanation says it (slow: the whole main job and full-size DEM phases)."""
    from hislo.cli import main

    out = tmp_path / "run"
    main(["run", str(_small_file(tmp_path)), "--impact", "momentum-flux",
          "--sample-rate-hz", "500", "--n-heights", "2", "--sub-passes", "0",
          "--cycle-budget-s", "100", "--verify", "dem", "--verify-seeds", "1",
          "--out", str(out)])
    s = json.loads((out / "summary.json").read_text())
    assert s["recommendation"]["verification"]["verdict"] in ("no interval", "same plan")
    assert (out / "verification" / VERIFICATION_FILE).is_file()
    assert "DEM check:" in (out / "report.html").read_text()


def test_bad_verification_options_stop_before_the_search(tmp_path):
    from hislo.cli import main

    for extra in (["--verify", "dem", "--verify-mass-scale", "0"], ["--verify", "lbm"],
                  ["--verify", "dem", "--seeds", "0"]):
        with pytest.raises(SystemExit) as ended:
            main(["optimise", "--out", str(tmp_path / "o"), *extra])
        assert ended.value.code == 2  # a usage error naming the option
        assert not (tmp_path / "o" / "candidates.csv").exists()
