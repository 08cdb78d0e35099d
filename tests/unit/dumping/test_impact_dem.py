"""The registered impact model ``dem`` (hislo.impact.compute_force) on a tiny case."""

import numpy as np
import pytest

from hislo.errors import InputError
from hislo.impact import available_models, compute_force
from hislo.scenario.models import GRAVITY_M_S2


def test_dem_model_is_registered():
    assert "dem" in available_models()


def test_compute_force_with_dem(mini_scenario_obj, tmp_path):
    scen = mini_scenario_obj.with_updates({"plan.passes": 1})
    f = compute_force(scen, model="dem", sample_rate_hz=500.0, out_dir=tmp_path,
                      settings={"mass_scale": 0.03, "dipper_x_from_front_fraction": 0.5,
                                "pass_max_s": 4.5, "write_pngs": False, "write_vtk": False})
    assert f.model == "dem" and f.sample_rate_hz == pytest.approx(500.0, rel=0.01)
    mass = 0.03 * scen.shovel.payload_per_pass_kg
    assert f.static_N[-1, 2] == pytest.approx(GRAVITY_M_S2 * mass, rel=0.02)
    assert f.vertical_total_N[-1] == pytest.approx(GRAVITY_M_S2 * mass, rel=0.02)
    assert f.passes[0].peak_dynamic_N > 0 and np.all(np.diff(f.time_s) > 0)


def test_bad_settings_are_a_clear_error(mini_scenario_obj):
    with pytest.raises(InputError, match="settings"):
        compute_force(mini_scenario_obj, model="dem", settings={"mass_scale": 7})
