"""Any shovel, any truck (issue 13).

13.3, the vibration model follows the truck: every catalogued truck's operator gets that
truck's model, the report and summary.json say which and how it was made, and using
another truck's model is an explicit setting that the report warns about.

13.7, every pair runs: `hislo run` (its main job, analytic impact) for every shovel x truck
pair of the catalogue (63; the full set is ``slow``, a subset with each truck once and each
shovel at least once runs by default), each naming its truck model; an incompatible pair
is refused with the numbers; the CAT 793D's network is the calibrated data file, unchanged.
"""

import json

import numpy as np
import pytest

from hislo.scenario import list_entries, load_scenario
from hislo.scenario.toml_io import scenario_from_dict
from hislo.study.case import RunSettings, run_case

EXAMPLE_797F = "examples/ph4800xpc_cat797f.toml"
TRUCKS = sorted(e.name for e in list_entries("truck"))
PAIR_CLEARANCE_M = 3.7
"""The clearance D every pair's plan uses [m]: above every catalogued shovel's safe minimum
with the calibrated door (58.9 deg; the largest, the P&H 4800XPC's 3.4 m-class door,
needs 3.202 m) and high enough that the door clears the level of the earlier passes in
every pair (at 3.5 m a P&H 4800XPC over the shallow BelAZ 75710 body does not). It was
3.0 m with the 45 deg door (largest minimum then 2.671 m)."""


def _thesis_shovel_into(truck_name: str):
    return scenario_from_dict({
        "name": f"P&H 4100XPC -> {truck_name}", "shovel": {"catalogue": "P&H 4100XPC"},
        "truck": {"catalogue": truck_name}, "material": {"catalogue": "thesis rock"},
        "plan": {"clearance_m": PAIR_CLEARANCE_M}})


@pytest.mark.parametrize("truck_name", TRUCKS)
def test_every_truck_gets_its_own_model(truck_name):
    sc = _thesis_shovel_into(truck_name)
    case = run_case(sc, RunSettings("momentum-flux", upto="response"))
    meta = case.response.meta
    assert truck_name in case.response.model
    assert meta["truck_model_calibrated"] == (truck_name == "CAT 793D")
    assert "truck_model_mismatch" not in meta


def _run(tmp_path, settings):
    from hislo.job.run import main_job

    sc = load_scenario(EXAMPLE_797F)
    return main_job(sc, settings, tmp_path, optimise_options={"n_heights": 2,
                                                             "sub_passes": (0, 1)})


def test_797f_report_and_summary_name_the_797f_model(tmp_path):
    summary = _run(tmp_path, RunSettings("momentum-flux", sample_rate_hz=RUN_SAMPLE_RATE_HZ))
    vib = json.loads((tmp_path / "summary.json").read_text())["vibration"]
    assert vib == summary["vibration"]
    assert vib["truck"] == "CAT 797F" and "CAT 797F" in vib["network"]
    assert vib["calibrated"] is False and "catalogue" in vib["source"]
    assert "mismatch" not in vib
    html = (tmp_path / "report.html").read_text()
    assert "CAT 797F (parametric" in html and "CAT 793D +" not in html


def test_another_trucks_model_is_explicit_and_warned(tmp_path):
    settings = RunSettings("momentum-flux", vibration_options={"network": "cat-793d"},
                           sample_rate_hz=RUN_SAMPLE_RATE_HZ)
    summary = _run(tmp_path, settings)
    vib = summary["vibration"]
    assert vib["network"].startswith("CAT 793D") and "CAT 797F" in vib["mismatch"]
    html = (tmp_path / "report.html").read_text()
    assert "Warning: the scenario&#39;s truck is the CAT 797F" in html


# ------------------------------------------------------------------ every shovel x truck pair
SHOVELS = sorted(e.name for e in list_entries("shovel"))
ALL_PAIRS = [(s, t) for s in SHOVELS for t in TRUCKS]
SUBSET = [("Liebherr R 996B", "Komatsu 830E"), ("P&H 4100XPC", "CAT 793D"),
          ("Komatsu PC8000-6", "CAT 793F"), ("Liebherr R 9800", "Komatsu 930E"),
          ("Cat 6060", "Hitachi EH5000AC-3"), ("Cat 7495", "Komatsu 980E"),
          ("P&H 4800XPC", "CAT 797F"), ("Cat 7495", "Liebherr T 284"),
          ("P&H 4800XPC", "BelAZ 75710")]
"""The default run's pairs: each truck once, each shovel at least once, the thesis's pair
and the examples' pair among them, big shovels with big trucks (few passes: 2-5)."""
RUN_SAMPLE_RATE_HZ = 500.0
"""The pair runs' sample rate [Hz]: a quarter of `hislo run`'s 2000 Hz keeps them at 5-13 s
of CPU each (the tables, figures and response scale with the samples) and is still above
twice the ISO 2631-1 weighting range (0.5-80 Hz). Cat 6060 -> CAT 797F: A(8) 0.47904 m/s^2
at 500 Hz against 0.47904 at 2000 Hz."""
OVERLOAD_WARN = 1.10
"""The pair plans load at most 110 % of the truck's rated payload: the warning line of the
makers' 10/10/20 overload policy (Caterpillar AEXQ0250-02, 2011, section 6)."""


def _pair_scenario(shovel: str, truck: str, **plan):
    import math

    data = {"name": f"{shovel} -> {truck}", "shovel": {"catalogue": shovel},
            "truck": {"catalogue": truck}, "material": {"catalogue": "thesis rock"},
            "plan": {"clearance_m": PAIR_CLEARANCE_M, **plan}}
    if "passes" not in plan:  # the most passes within 110 % of the rated payload, 1 to 10
        base = scenario_from_dict(data)
        n = math.floor(OVERLOAD_WARN * base.truck.rated_payload_kg
                       / base.shovel.payload_per_pass_kg)
        data["plan"]["passes"] = min(10, max(1, n))
    return scenario_from_dict(data)


def test_subset_covers_every_truck_once_and_every_shovel():
    assert sorted(t for _, t in SUBSET) == TRUCKS
    assert {s for s, _ in SUBSET} == set(SHOVELS)
    assert set(SUBSET) <= set(ALL_PAIRS)


def test_pair_clearance_clears_every_shovels_door():
    from hislo.scenario.clearance import minimum_clearance_m

    for shovel in SHOVELS:
        sc = _pair_scenario(shovel, "CAT 793D")
        assert minimum_clearance_m(sc.shovel) < PAIR_CLEARANCE_M, shovel


def _limit_errors(sc) -> list:
    """The InputErrors of the matching checks and, where hislo has them, of the loading
    plan's limits (hislo.scenario.matching.plan_report) for a scenario."""
    from hislo.scenario import matching

    reports = [matching.match_scenario(sc)]
    if hasattr(matching, "plan_report"):
        reports.append(matching.plan_report(sc))
    return [e for r in reports for e in r.errors()]


@pytest.mark.parametrize("shovel,truck", [
    pytest.param(*p, marks=() if p in SUBSET else pytest.mark.slow) for p in ALL_PAIRS])
def test_hislo_run_for_every_pair_names_its_truck_model(shovel, truck, tmp_path):
    """`hislo run` (its main job, the analytic momentum-flux impact that `hislo run` uses by
    default) for a catalogued pair: where the matching checks and the plan's limits pass,
    the run finishes and summary.json and report.html name the pair's truck model
    (calibrated only for the 793D); where they refuse the pair, the run stops with a
    ScenarioError listing each refused field. The loading-plan search gets the smallest
    grid: the scenario's own height, no sub-passes."""
    import html

    from hislo.errors import ScenarioError
    from hislo.job.run import main_job

    sc = _pair_scenario(shovel, truck)
    settings = RunSettings("momentum-flux", sample_rate_hz=RUN_SAMPLE_RATE_HZ)
    options = {"heights": [sc.dump_height_m], "sub_passes": (0,)}
    refused = _limit_errors(sc)
    if refused:
        with pytest.raises(ScenarioError) as info:
            main_job(sc, settings, tmp_path, optimise_options=options)
        for err in refused:
            assert f"{err.field} = " in str(info.value) and "is not valid: allowed" in str(err)
        return
    summary = main_job(sc, settings, tmp_path, optimise_options=options)
    vib = json.loads((tmp_path / "summary.json").read_text())["vibration"]
    assert vib == summary["vibration"]
    assert vib["truck"] == truck and vib["network"].startswith(truck)
    assert vib["calibrated"] is (truck == "CAT 793D") and "mismatch" not in vib
    assert ("calibrat" if truck == "CAT 793D" else "catalogue") in vib["source"]
    assert html.escape(vib["network"]) in (tmp_path / "report.html").read_text()
    assert len(summary["impact"]["passes"]) == sc.plan.passes
    a8 = summary["exposure"]["a8_m_s2"]
    assert np.isfinite(a8) and a8 > 0


def test_incompatible_pair_is_refused_with_the_numbers():
    """A truck too high for the shovel: the matching check is an InputError naming the
    field, the value, the allowed range and by how much; the scenario itself is refused
    (the plan's door tip is out of the shovel's reach); a shovel too small for the truck
    (more than 10 passes) is an InputError too."""
    from hislo.errors import HisloError, InputError, ScenarioError
    from hislo.scenario.matching import match_report

    sc = _pair_scenario("P&H 4100XPC", "CAT 797F")
    high = sc.truck.model_copy(update={"loading_height_empty_m": 11.5})
    report = match_report(sc.shovel, high, sc.material)
    assert not report.ok
    (err,) = report.errors()
    assert isinstance(err, InputError)
    assert err.field == "shovel.dump_height_max_m" and err.value == pytest.approx(12.8)
    assert "too low for the CAT 797F" in str(err) and ">= " in str(err)
    with pytest.raises(ScenarioError, match="dump_height_max_m"):
        report.raise_if_failed()
    with pytest.raises(HisloError, match="outside the P&H 4100XPC's dump height range"):
        scenario_from_dict({"name": "too high", "shovel": {"catalogue": "P&H 4100XPC"},
                            "truck": {"catalogue": "CAT 797F", "loading_height_empty_m": 11.5},
                            "material": {"catalogue": "thesis rock"},
                            "plan": {"clearance_m": PAIR_CLEARANCE_M}})
    small = sc.shovel.model_copy(update={"payload_per_pass_kg": 20000.0})
    (err,) = match_report(small, sc.truck, sc.material).errors()
    assert isinstance(err, InputError) and err.field == "shovel.payload_per_pass_kg"
    assert "19 passes" in str(err)


# ------------------------------------------------------------------ the 793D stays as it was
def test_the_793d_model_is_the_calibrated_data_file():
    """The CAT 793D scenario's vibration network is the shipped data file with its
    calibration overlay, read afresh here (not the parametric builder), and its mass
    (empty and with the rated payload), stiffness and damping matrices equal the ones
    stored before issue 13 (tests/data/vibration; no golden table of a default run exists,
    so this is the check that the 793D's results are unchanged). 1e-12 relative: the same
    parsing and assembly on any x86 CPU."""
    from pathlib import Path

    from hislo.scenario import default_scenario
    from hislo.vibration.models import SHIPPED, data_path
    from hislo.vibration.multibody import apply_overrides, model_from_dict, read_toml
    from hislo.vibration.registry import get_vibration_model, vibration_options

    sc = default_scenario()
    mb = get_vibration_model("multibody")
    model, note = mb.network_and_note(vibration_options("multibody"), sc)
    assert note["truck_model_calibrated"] is True and model.name.startswith("CAT 793D")
    model_file, overlay = SHIPPED["cat-793d"]
    data = read_toml(data_path(model_file))
    params = {(k if "." in k else f"model.{k}"): v
              for k, v in read_toml(data_path(overlay))["parameters"].items()}
    fresh = model_from_dict(apply_overrides(data, params, overlay), model_file)
    stored = np.load(Path(__file__).parents[1] / "data" / "vibration"
                     / "cat_793d_calibrated_matrices.npz")
    payload = sc.truck.rated_payload_kg
    assert payload == 218000.0
    for name, of in (("mass_empty", lambda m: m.mass_matrix(0.0)),
                     ("mass_rated_payload", lambda m: m.mass_matrix(payload)),
                     ("stiffness", lambda m: m.stiffness_matrix()),
                     ("damping", lambda m: m.damping_matrix())):
        np.testing.assert_array_equal(of(model), of(fresh))
        np.testing.assert_allclose(of(model), stored[name], rtol=1e-12, atol=0)


def test_heave_pitch_band_is_its_stated_rule():
    """The band every truck's heave and pitch must fall in (tests/unit/vibration/
    test_parametric.py) is an estimate, no published range having been found
    (hislo.vibration.parametric.HEAVE_PITCH_BAND_HZ): the 793D prior's empty pitch halved
    and heave doubled, rounded to 0.5 Hz. Recomputed here from the prior model."""
    from hislo.vibration.models import load_model
    from hislo.vibration.parametric import (HEAVE_PITCH_BAND_HZ, HEAVE_PITCH_BAND_RULE,
                                            rigid_body_frequencies_hz)

    rb = rigid_body_frequencies_hz(load_model("cat-793d", calibrated=False))
    assert rb["pitch_hz"] == pytest.approx(0.88, abs=0.005)   # the figures the rule quotes
    assert rb["heave_hz"] == pytest.approx(1.22, abs=0.005)
    to_half_hz = lambda f: round(f / 0.5) * 0.5
    assert (to_half_hz(rb["pitch_hz"] / 2), to_half_hz(rb["heave_hz"] * 2)) == HEAVE_PITCH_BAND_HZ
    assert "halved and doubled" in HEAVE_PITCH_BAND_RULE
