"""Two passes of the small dumping scenario: conservation, static load, cushioning, model check."""

import numpy as np
import pytest

from hislo.scenario.models import GRAVITY_M_S2


def test_no_particle_lost(mini_run):
    scen, res = mini_run
    n_pass = res.fill.n
    fin = res.records[-1].final_state["positions_m"]
    assert len(fin) == 2 * n_pass  # every sphere of both passes is still simulated
    half_w = scen.truck.body_inside_width_m / 2
    half_l = scen.truck.body_inside_length_m / 2
    assert np.all(np.abs(fin[:, 1]) < half_w) and np.all(np.abs(fin[:, 0]) < half_l + 0.6)
    assert np.all(fin[:, 2] > 0) and np.all(fin[:, 2] < scen.dump_height_m)
    assert all(f.spilled_kg == 0 for f in res.figures)  # nothing fell to the ground


def test_static_load_equals_weight(mini_run):
    scen, res = mini_run
    for k, f in enumerate(res.figures, start=1):
        weight = GRAVITY_M_S2 * res.fill.mass_kg * k
        assert f.static_after_N == pytest.approx(weight, rel=0.005), f"pass {k}"
        assert f.weight_in_body_N == pytest.approx(weight, rel=0.005)
    # the history's static part ends at the weight of both passes
    assert res.history.static_N[-1, 2] == pytest.approx(2 * GRAVITY_M_S2 * res.fill.mass_kg, rel=0.005)


def test_second_pass_is_cushioned(mini_run):
    _, res = mini_run
    p1, p2 = res.figures
    assert p2.peak_dynamic_N < p1.peak_dynamic_N
    # the pile of pass 1 raises the surface under the dipper (shorter fall)
    s1 = res.records[0].scan["surface_m"][0]
    s2 = res.records[1].scan["surface_m"][0]
    assert s2 > s1 + 0.3


def test_dynamic_peak_matches_momentum_flux_of_same_discharge(mini_run):
    _, res = mini_run
    for f in res.figures:
        assert f.peak_dynamic_N == pytest.approx(f.mf_peak_dynamic_N, rel=0.25), f.index


def test_timeline_is_ordered(mini_run):
    scen, res = mini_run
    p1, p2 = res.figures
    assert p1.door_open_s < p1.first_contact_s < p1.peak_s
    assert p1.shovel_done_s is not None and p1.shovel_done_s < p2.door_open_s
    # the 30 s swing is on the time axis though it is not integrated
    kept = res.records[1].meta["bed_history_kept"]
    assert p2.door_open_s - p1.shovel_done_s == pytest.approx(
        scen.plan.swing_time_s + (0.0 if kept else 0.5), abs=1e-6)  # + bed_relax_s if not
    assert np.all(np.diff(res.history.time_s) > 0)


def test_fill_reports_porosity(mini_run):
    _, res = mini_run
    assert 0.3 < res.fill.porosity < 0.6
    assert res.fill.mass_kg == pytest.approx(0.13 * 90718.5, rel=0.01)


def test_rerun_resumes_from_finished_passes(mini_run, make_mini_settings):
    from hislo.dumping.runner import run_dumping

    scen, res = mini_run
    again = run_dumping(scen, make_mini_settings(), res.out_dir, write_files=False)
    assert again.wall_s < 0.5 * max(sum(r.wall_s for r in res.records), 1.0) + 5
    assert np.array_equal(again.history.vertical_total_N, res.history.vertical_total_N)


def test_outputs_written(mini_run):
    _, res = mini_run
    names = {p.name for p in res.files}
    assert {"force_history.csv", "passes.csv", "discharge.csv", "summary.json",
            "force_history.png"} <= names


@pytest.mark.slow  # ~35 s; the default run keeps the pass-2 case below (a mid-pass checkpoint too)
def test_interrupted_run_resumes_from_its_checkpoint(mini_run, make_mini_settings, tmp_path,
                                                     monkeypatch):
    from hislo.dumping import runner

    scen, res = mini_run
    st = make_mini_settings(checkpoint_interval_s=0.5)
    calls = {"n": 0}

    def stop(self, info):  # the user presses Ctrl-C 1.2 s into pass 1
        calls["n"] += 1
        if info["pass"] == 1 and info["t_local_s"] > 1.2:
            raise KeyboardInterrupt

    monkeypatch.setattr(runner.LiveProgress, "__call__", stop)
    with pytest.raises(KeyboardInterrupt):
        runner.run_dumping(scen, st, tmp_path, progress=False)
    assert (tmp_path / "work" / "pass1.ckpt.npz").is_file()
    monkeypatch.undo()
    again = runner.run_dumping(scen, st, tmp_path, write_files=False)
    assert again.records[0].steps == res.records[0].steps
    np.testing.assert_allclose(again.history.vertical_total_N, res.history.vertical_total_N,
                               rtol=1e-9, atol=1e-6)


def test_vtk_snapshots_at_key_instants(mini_run):
    _, res = mini_run
    names = {p.name for p in (res.out_dir / "vtk").glob("*.vtu")}
    for key in ("pass1_first_arrival", "pass1_dipper_empty", "pass2_end"):
        assert any(n.startswith(key) for n in names), key


def test_second_pass_is_added_to_the_settled_bed(mini_run):
    """Pass 2 continues pass 1's system: the bed keeps its contact histories (no
    relaxation wait) and the load on the body before the door opens is the bed's weight."""
    _, res = mini_run
    r1, r2 = res.records
    assert r2.meta["bed_history_kept"], r2.meta["bed_history_note"]
    assert r2.door_open_s - r2.t_offset_s == pytest.approx(mini_settings_door_delay(), abs=1e-9)
    before = (r2.time_s - r2.t_offset_s) < (r2.door_open_s - r2.t_offset_s)
    fz = -r2.force_N["body"][before, 2]
    n = len(fz) // 20 * 20
    fz = fz[:n].reshape(-1, 20).mean(axis=1)  # 20 ms means (single-sphere rattle averaged)
    w_bed = GRAVITY_M_S2 * (r1.masses_kg.sum() - r1.scan["spilled_kg"][-1])
    assert np.abs(fz - w_bed).max() < 0.01 * w_bed  # no jump when the load is added


def mini_settings_door_delay():
    from small_dumping import MINI_SETTINGS

    return MINI_SETTINGS["door_delay_s"]


def test_run_interrupted_in_the_second_pass_resumes(mini_run, make_mini_settings, tmp_path,
                                                    monkeypatch):
    """Pass 2 runs in pass 1's system: its checkpoint carries the whole bed, the pass's
    start time, the door law and the hoist table."""
    from hislo.dumping import runner

    scen, res = mini_run
    st = make_mini_settings(checkpoint_interval_s=0.5)

    def stop(self, info):  # Ctrl-C 1.2 s into pass 2
        if info["pass"] == 2 and info["t_local_s"] > 1.2:
            raise KeyboardInterrupt

    monkeypatch.setattr(runner.LiveProgress, "__call__", stop)
    with pytest.raises(KeyboardInterrupt):
        runner.run_dumping(scen, st, tmp_path, progress=False)
    assert (tmp_path / "work" / "pass2.ckpt.npz").is_file()
    monkeypatch.undo()
    again = runner.run_dumping(scen, st, tmp_path, write_files=False)
    assert again.records[1].meta["bed_history_kept"]
    assert again.records[1].steps == res.records[1].steps
    np.testing.assert_allclose(again.history.vertical_total_N, res.history.vertical_total_N,
                               rtol=1e-9, atol=1e-6)
