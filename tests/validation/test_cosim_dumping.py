"""Two-way dumping (issue 17.3): the small scenario with the body on the truck model.

The rock's mass reaches the truck through the contacts only (no mass schedule): after
each pass the contact load on the moving body equals the weight of the rock in it
within 2 % (the truck's residual bounce adds m_rock × a_body; measured 0.5 % and 0.1 %
on the two passes). The truck's response is recorded during the run, on the force
history's time grid.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "helpers"))

from small_dumping import mini_scenario, mini_settings  # noqa: E402

from hislo.errors import InputError  # noqa: E402

from dem_backends import HAS_WARP  # noqa: E402

# warp: slow too, with a longer timeout than the suite's 900 s: Warp's CPU device runs one
# thread, launch-bound at ~500 spheres (measured 2026-12-17, 2-vCPU AMD EPYC: 61 s warm,
# 152 s with the kernels compiling beside another process; numba 28 s); a busy machine
# can take several times that
BACKENDS_LONG = ["numba", pytest.param("warp", id="warp", marks=[
    pytest.mark.skipif(not HAS_WARP, reason="warp-lang is not installed"),
    pytest.mark.timeout(3600)])]


def test_two_way_needs_a_coupled_body_and_one_way_refuses_one():
    from hislo.dumping.runner import run_dumping

    with pytest.raises(InputError, match="coupled_body"):
        run_dumping(mini_scenario(), mini_settings(coupling="two-way"), None)
    with pytest.raises(InputError, match="coupled_body"):
        run_dumping(mini_scenario(), mini_settings(), None, coupled_body=object())


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS_LONG)
def test_two_way_dumping_of_the_small_scenario(tmp_path, backend):
    from hislo.dumping.runner import run_dumping
    from hislo.vibration.coupled import truck_body_for

    sc = mini_scenario()
    st = mini_settings(coupling="two-way", n_threads=1, write_vtk=False, backend=backend)
    body = truck_body_for(sc, st)
    res = run_dumping(sc, st, tmp_path, coupled_body=body)
    assert res.history.meta["coupling"] == "two-way"
    resp = res.response
    # on a uniform grid of the record interval over the history's span (the history's own
    # grid is sparse over the swing, where the carried truck recorded its response)
    assert resp is not None
    assert resp.time_s[0] == res.history.time_s[0]
    assert resp.time_s[-1] == pytest.approx(res.history.time_s[-1], abs=st.record_interval_s)
    assert np.diff(resp.time_s) == pytest.approx(st.record_interval_s, rel=1e-6)
    assert np.linalg.norm(resp.rms_m_s2("seat")) > 0.05  # the landing reaches the seat
    first = res.figures[0].first_contact_s
    before = resp.time_s < first - 0.05
    assert np.abs(resp.accel_m_s2["seat"][before]).max() < 1e-6  # nothing before the rock
    for f in res.figures:
        assert f.static_after_N == pytest.approx(f.weight_in_body_N, rel=0.02)
    assert (tmp_path / "truck_response.csv").is_file()
