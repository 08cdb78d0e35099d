"""`hislo run` with the DEM impact model on a small scenario (slow: a DEM run of two passes).

The scenario is the dumping tests' 2:1 model (tests/unit/dumping/conftest.py), 13 % of the
pass mass; the loading-plan search uses momentum-flux (the DEM is too slow for it) and the
recommendation says so.
"""

import json

import pytest

from hislo.pipeline import RunSettings, main_job
from hislo.scenario import default_scenario

MINI = {
    "shovel.dipper_width_m": 2.0, "shovel.dipper_length_m": 1.6, "shovel.dipper_height_m": 2.0,
    "shovel.door_length_m": 1.6, "shovel.door_opening_time_s": 0.7,
    "shovel.dump_height_max_m": None,
    "truck.body_inside_width_m": 4.5, "truck.body_inside_length_m": 4.5,
    "truck.body_depth_m": 1.8, "truck.loading_height_empty_m": 4.4,
    "material.damping_ratio": 0.358,
    "plan.dump_height_m": 4.0, "plan.passes": 2,
}
DEM = {"settings": dict(mass_scale=0.13, dipper_x_from_front_fraction=0.5,
                        fill_settle_max_s=3.0, pass_max_s=5.0, door_delay_s=0.1,
                        write_pngs=False, write_vtk=False)}


@pytest.mark.slow
def test_run_with_dem_impact(tmp_path):
    pytest.importorskip("hislo.dumping.runner")
    sc = default_scenario().with_updates(MINI)
    summary = main_job(sc, RunSettings("dem", DEM), tmp_path,
                       optimise_options={"n_heights": 2, "sub_passes": (0, 1)})
    assert summary["impact"]["model"] == "dem"
    passes = summary["impact"]["passes"]
    assert len(passes) == 2 and all(p["peak_dynamic_force_kN"] > 0 for p in passes)
    assert summary["recommendation"]["impact_model"] == "momentum-flux"
    assert "DEM particle placement seed" in summary["provenance"]["seeds"]
    assert summary["exposure"]["a8_m_s2"] > 0
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["impact"]["peak_force_kN"] == summary["impact"]["peak_force_kN"]
    assert (tmp_path / "report.html").read_text().count("data:image/png;base64,") == 5
