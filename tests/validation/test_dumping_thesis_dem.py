"""Ali (2016) section 6.2, Tables 6.3-6.7: the two-pass DEM at full size (slow path).

Full size: 90,718.5 kg a pass (about 3,900 spheres of r 0.10-0.15 m, Table 5.2), both
passes, H_t = 7.33 m and 4.90 m (Tables 4.2 and 4.8). Minutes per height: marked slow.
What is asserted, with its source:
- static load after pass 1 = weight of 100 short tons, 890 kN (g = 9.81, Table 4.1),
  within 0.5 %; the thesis's 438 kN (Table 6.4) is half of it (reference README);
- the reference columns of tables_6_3_to_6_5 / 6_6_6_7 / dem_timeline are written exactly,
  first (the interval columns of issue 15.3 follow them);
- the fill is packed: bulk porosity <= 0.37 (Table 5.2's 0.32-0.33 is PFC's generation
  target with overlapping balls; a random packing of these spheres reaches ~0.36,
  docs/dumping.md), reported in each height's summary.json;
- the load is discharged and stays in the body: nothing is left in the dipper or on the
  door at either height (the dipper is hoisted over the pile where needed,
  DumpSettings.hoist) and less than 3 % of the 181 t spills onto the ground (with the
  calibrated 58.9 deg door, 8 seeds, 2026-12-17: 2.2-3.4 t at 7.33 m, 3.3-4.3 t = 1.8-2.4 %
  at 4.90 m; seed 1 is asserted, any realisation of it on another CPU is another draw);
- pass 2 is added to pass 1's settled bed (its contact histories kept);
- pass 2 is cushioned (peak below pass 1's) at 7.33 m (Table 6.5: 8.2-10.5 %); not asserted
  at 4.90 m, where the second stream falls onto a heap that reaches the hoisted door;
- the pass-1 peak falls with the height (Table 6.3: 838 -> 692 kN);
- each pass-1 dynamic peak is within 30 % of the momentum flux of the same DEM discharge
  (8 seeds with the calibrated door: 0.78-0.93 of it at 4.90 m, 0.87-0.95 at 7.33 m)
  (pass 2 only at 7.33 m: at 4.90 m the second load creeps out onto the heap right under
  the door, no free fall, docs/dumping.md).
"""

import csv
from pathlib import Path

import pytest

from dem_backends import BACKENDS

REF = Path("/work/shared/reference/thesis")


@pytest.fixture(scope="module", params=BACKENDS)
def thesis_runs(request, tmp_path_factory):
    """Both heights on one DEM backend (numba, or warp on Warp's CPU device: issue 18)."""
    from hislo.dumping import DumpSettings
    from hislo.dumping.reproduce import thesis_dem_tables

    out = tmp_path_factory.mktemp(f"thesis_dem_{request.param}")
    files, hist = thesis_dem_tables(out, [7.33, 4.90], DumpSettings(backend=request.param))
    return out, files, hist


@pytest.mark.slow
def test_tables_have_the_reference_columns(thesis_runs):
    out, _, _ = thesis_runs
    for name in ("tables_6_3_to_6_5_dem_passes_kN.csv", "tables_6_6_6_7_dem_percent.csv",
                 "dem_timeline_s.csv"):
        ours = next(csv.reader(open(out / name)))
        if (REF / name).is_file():
            ref = next(csv.reader(open(REF / name)))
            assert ours[:len(ref)] == ref
            assert ours[-1] == "n_seeds"


@pytest.mark.slow
def test_static_load_is_the_weight_of_100_short_tons(thesis_runs):
    out, _, _ = thesis_runs
    rows = list(csv.DictReader(open(out / "tables_6_3_to_6_5_dem_passes_kN.csv")))
    for r in rows:
        assert float(r["static_load_kN"]) == pytest.approx(90718.5 * 9.81 / 1e3, rel=0.005)
        assert float(r["static_load_kN"]) == pytest.approx(2 * 438, rel=0.02)  # Table 6.4 x 2


@pytest.mark.slow
def test_cushioning_and_height_trend(thesis_runs):
    out, _, _ = thesis_runs
    rows = {float(r["dumping_distance_Ht_m"]): r for r in
            csv.DictReader(open(out / "tables_6_3_to_6_5_dem_passes_kN.csv"))}
    r = rows[7.33]
    assert float(r["pass2_peak_kN"]) < float(r["pass1_peak_kN"])
    assert float(rows[7.33]["pass1_peak_kN"]) > float(rows[4.9]["pass1_peak_kN"])


@pytest.mark.slow
def test_dem_peaks_follow_momentum_flux_of_their_discharge(thesis_runs):
    out, _, _ = thesis_runs
    for r in csv.DictReader(open(out / "dem_comparison.csv")):
        free_fall = r["quantity"] == "pass1_peak_kN" or (
            r["quantity"] == "pass2_peak_kN" and float(r["dumping_distance_Ht_m"]) > 7)
        if free_fall:
            assert float(r["hislo_dem"]) == pytest.approx(float(r["momentum_flux_dem_discharge"]),
                                                          rel=0.30)


@pytest.mark.slow
def test_fill_packed_discharged_and_kept_in_the_body(thesis_runs):
    import json

    out, _, _ = thesis_runs
    for h in ("7.33", "4.90"):
        run = out / f"dem_Ht_{h}m"
        summ = json.loads((run / "summary.json").read_text())
        assert summ["fill_porosity_achieved"] <= 0.37
        assert summ["bed_contact_history_kept"] == [True]
        rows = list(csv.DictReader(open(run / "passes.csv")))
        for r in rows:
            assert float(r["retained_in_dipper_kg"]) < 0.001 * 90718.5
        assert float(rows[-1]["spilled_total_kg"]) < 0.03 * 2 * 90718.5
