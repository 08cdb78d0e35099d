"""Two-way dumping over two passes (issue 17 speed): a pass ends when the rock is at rest
on the moving body, the truck is carried on with the rock between the passes, the
spheres move with the body, and the next pass starts from there (slow: ~30-60 s).

The dumping tests' 2:1 model (tests/helpers/small_dumping.py), two passes of 5 % of the
payload. The DEM run is chaotic: what is checked holds for any landing.
"""

import numpy as np
import pytest

from small_dumping import MINI_SETTINGS, mini_scenario

DEM = {**MINI_SETTINGS, "mass_scale": 1.0, "write_vtk": False, "pass_max_s": 8.0,
       "n_threads": 1}


@pytest.mark.slow
def test_two_way_passes_end_at_rest_on_the_body_and_the_truck_carries_the_rock(tmp_path):
    from hislo.dumping.runner import run_dumping
    from hislo.dumping.settings import DumpSettings
    from hislo.units import GRAVITY_M_S2
    from hislo.vibration.coupled import truck_body_for

    sc = mini_scenario()
    sc = sc.with_updates({"plan.passes": 2,
                          "shovel.payload_per_pass_kg": 0.05 * sc.shovel.payload_per_pass_kg})
    st = DumpSettings(**{**DEM, "coupling": "two-way"})
    res = run_dumping(sc, st, tmp_path, coupled_body=truck_body_for(sc, st), write_files=False)
    # both passes ended at rest on the body, not at the longest pass
    for rec in res.records:
        assert rec.settled_s is not None, f"pass {rec.index} did not settle"
    # the rock carried at the end is the rock in the body (its weight: the static load)
    static = res.figures[-1].static_after_N
    assert res.resting_load.mass_kg * GRAVITY_M_S2 == pytest.approx(static, rel=0.02)
    # the response is on a uniform grid and covers the swing between the passes,
    # where the carried truck recorded it, continuous at the first pass's end
    r = res.response
    t, z = r.time_s, r.accel_m_s2["seat"][:, 2]
    assert np.ptp(np.diff(t)) < 1e-9
    end1, start2 = res.records[0].end_s, res.records[1].t_offset_s
    assert start2 > end1 + 1.0
    i = int(np.searchsorted(t, end1))
    before = z[i - 20:i + 1]
    step = np.max(np.abs(np.diff(before)))
    assert abs(z[i + 1] - z[i]) <= 3 * step + 1e-9
    swing = (t > end1) & (t < start2)
    assert np.any(z[swing] != 0.0)
    assert r.meta["coupling"] == "two-way"
    # pass 2 starts from the carried state: the spheres moved with the body, so the
    # body's load at the first sample of pass 2 is the first pass's rock's weight, no
    # spike (within the settled rule's 1 % band and the door's first touch: 5 %)
    rec2 = res.records[1]
    fz0 = -rec2.force_N["body"][0, 2]
    assert fz0 == pytest.approx(res.figures[0].static_after_N, rel=0.05)
