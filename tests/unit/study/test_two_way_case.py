"""The two-way coupled DEM case (issue 17.3): the study layer builds the truck as the coupled
body, takes the response recorded in the run, and applies no mass schedule.

The DEM itself is replaced by a fake run (``dem_run``) that drives the real coupled body
(:class:`hislo.vibration.coupled.TruckBody` of the scenario's truck, as
:func:`hislo.study.coupling.two_way_stages` built it) through its own ``start`` /
``update`` under a prescribed wrench: what is faked is only the rock, the truck and the
wiring are real. The real small DEM run is the slow test at the end.
"""

import numpy as np
import pytest

from hislo.dem.coupled import RestingLoad
from hislo.errors import InputError
from hislo.scenario import default_scenario
from hislo.signals import ForceHistory
from hislo.study import case as case_mod
from hislo.study.case import RunSettings, run_case
from hislo.study.coupling import coupling_words, is_two_way
from hislo.vibration.coupled import TruckBody

H = 1e-3  # coupling interval of the fake run [s] (DumpSettings.coupling_dt_s)
T_END = 3.0  # the fake DEM's last sample [s]
LOAD_N = 2.0e5  # the rock's weight reaching the body, ramped over 1 s [N]


def _fake_dem(calls, resting=True):
    def dem_run(scenario, time_s, *, settings=None, out_dir=None, progress=False,
                coupled_body=None, fill_cache_dir=None):
        calls.append({"settings": settings, "body": coupled_body})
        body = coupled_body
        body.start(0.0, np.zeros(3), H)
        t = np.arange(1, int(round(T_END / H)) + 1) * H
        load = -LOAD_N * np.clip(t / 1.0, 0.0, 1.0)  # pressing down on the body: -z
        for tk, fz in zip(t, load):
            body.update(tk, np.array([0.0, 0.0, fz]), np.zeros(3))
        grid = np.arange(0.0, T_END + 1e-9, 1e-3)
        static = np.zeros((grid.size, 3))
        static[:, 2] = LOAD_N * np.clip(grid / 1.0, 0.0, 1.0)
        hist = ForceHistory(grid, static, np.zeros_like(static), "dem")
        # the rock at rest at the end: its weight, centred 1 m above the floor centre
        rock = RestingLoad(LOAD_N / 9.81, np.array([0.0, 0.0, 1.0]),
                           np.diag([2e4, 4e4, 5e4]))
        return hist, body.response(), (body, rock if resting else None)
    return dem_run


@pytest.fixture
def two_way_case(monkeypatch):
    import hislo.dumping.impact as dem_impact

    calls = []
    monkeypatch.setattr(dem_impact, "dem_run", _fake_dem(calls))

    def no_response_stage(*a, **k):
        raise AssertionError("the one-way response stage ran in a two-way case")

    monkeypatch.setattr(case_mod, "response_stage", no_response_stage)
    settings = RunSettings("dem", {"coupling": "two-way", "settings": {"coupling_dt_s": H}},
                           1000.0)
    case = run_case(default_scenario(), settings)
    return case, calls


def test_the_response_is_the_one_recorded_in_the_coupled_run(two_way_case):
    case, calls = two_way_case
    assert len(calls) == 1
    body = calls[0]["body"]
    assert isinstance(body, TruckBody)
    assert calls[0]["settings"].coupling == "two-way"
    # the response stage's output is the body's record, on the force grid
    rec = body.response()
    inside = case.response.time_s <= T_END
    t = case.response.time_s[inside]
    seat = case.response.accel_m_s2["seat"][inside]
    expected = np.interp(t, rec.time_s, rec.accel_m_s2["seat"][:, 2])
    # the same numbers up to the linear interpolation (both on 1 ms grids): 1e-9 m/s2
    np.testing.assert_allclose(seat[t >= H, 2], expected[t >= H], atol=1e-9)
    assert case.response.meta["mass_schedule"] is False
    assert case.response.meta["coupling"] == "two-way"
    assert case.response.meta["coupling_dt_s"] == pytest.approx(H)
    assert np.max(np.abs(seat[:, 2])) > 1e-3  # the ramp did shake the seat


def test_the_tail_continues_the_body_under_the_held_load(two_way_case):
    case, _ = two_way_case
    r = case.response
    assert r.time_s[-1] > T_END + 5.0  # lengthened by the decay rule
    assert r.time_s.size == case.force.time_s.size
    np.testing.assert_array_equal(r.time_s, case.force.time_s)
    assert case.times["decay_ratio"] <= case_mod.DECAY_FRACTION
    # the held force: the last DEM sample repeated over the tail
    assert case.force.static_N[-1, 2] == pytest.approx(LOAD_N)
    # continuous at the DEM's end: the tail's first samples follow the recorded ones
    # (within what the seat's acceleration changes in 2 ms of the ringing)
    a = r.accel_m_s2["seat"][:, 2]
    i = int(np.searchsorted(r.time_s, T_END))
    step = np.max(np.abs(np.diff(a[i - 50:i])))
    assert abs(a[i + 1] - a[i]) <= 3 * step + 1e-9
    assert case.exposure is not None and case.exposure.summary()


def test_summary_and_report_say_two_way(two_way_case):
    from hislo.job.run import vibration_note, vibration_notes

    case, _ = two_way_case
    note = vibration_note(case)
    assert note["coupling"] == "two-way coupled (coupling interval 0.001 s)"
    assert any("two-way coupled (coupling interval 0.001 s)" in s
               for s in vibration_notes(note))
    assert note["calibrated"] is True  # the truck model's note travels with the response


def test_one_way_stays_the_default():
    assert not is_two_way(RunSettings("dem"))
    assert not is_two_way(RunSettings("dem", {"coupling": "one-way"}))
    assert is_two_way(RunSettings("dem", {"settings": {"coupling": "two-way"}}))
    assert not is_two_way(RunSettings("momentum-flux"))


def test_compute_force_refuses_two_way_with_the_way_to_run_it():
    from hislo.dumping.impact import DemImpact

    with pytest.raises(InputError, match="run_case"):
        DemImpact().force_history(default_scenario(), np.linspace(0, 1, 11),
                                  coupling="two-way")


def test_two_way_refuses_another_vibration_model():
    settings = RunSettings("dem", {"coupling": "two-way"}, vibration_model="body-beam")
    with pytest.raises(InputError, match="multibody"):
        run_case(default_scenario(), settings)


def test_coupling_words_only_for_two_way():
    from hislo.signals import Response

    r = Response(np.array([0.0, 1.0]), {"seat": np.zeros((2, 3))}, "m")
    assert coupling_words(r) is None


def test_reproduce_coupling_is_refused_without_the_dem():
    from hislo.reporting.reproduce import check_coupling

    check_coupling("one-way", True, None)  # the default: as before
    check_coupling("both", False, None)
    check_coupling("two-way", False, (1, 2))  # seed ensembles of both couplings
    with pytest.raises(InputError, match="one-way, two-way, both"):
        check_coupling("three-way", False, None)
    with pytest.raises(InputError, match="--skip-dem"):
        check_coupling("both", True, None)


def test_case_figures_of_the_two_way_case(two_way_case):
    from hislo.study.coupling import COMPARISON_QUANTITIES, case_figures

    case, _ = two_way_case
    figs = case_figures(case)
    assert list(figs) == [q for q, _ in COMPARISON_QUANTITIES]
    rms = case.response.rms_m_s2("seat")
    assert figs["seat_rms_z_m_s2"] == pytest.approx(rms[2], rel=1e-12)
    assert figs["a8_m_s2"] == case.exposure.summary()["a8_m_s2"]
    assert figs["pass1_peak_dynamic_force_kN"] is None  # the fake run has no passes


def test_the_tail_carries_the_rock_at_rest_or_holds_the_last_wrench(monkeypatch):
    """With the rock's state at the DEM's end the tail carries it as a rigid load (its
    mass joins the truck: the seat's tail differs from the held wrench's); without it
    (a run that has none) the last wrench is held. Both decay."""
    import hislo.dumping.impact as dem_impact

    settings = RunSettings("dem", {"coupling": "two-way", "settings": {"coupling_dt_s": H}},
                           1000.0)
    tails = {}
    for resting in (True, False):
        monkeypatch.setattr(dem_impact, "dem_run", _fake_dem([], resting=resting))
        case = run_case(default_scenario(), settings)
        assert case.times["decay_ratio"] <= case_mod.DECAY_FRACTION
        assert bool(case.response.meta.get("tail_carried_at_rest")) is resting
        r = case.response
        tails[resting] = r.accel_m_s2["seat"][r.time_s > T_END + 0.5, 2]
    n = min(tails[True].size, tails[False].size)
    assert np.max(np.abs(tails[True][:n] - tails[False][:n])) > 1e-4
