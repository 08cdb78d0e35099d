"""The truck as a coupled body (issue 17.2): convergence in the coupling interval.

An elastic 1.4 t rock (r = 0.5 m, no contact damping: the contact force has no jump, so
what is measured is the coupling, not the force's onset between two DEM steps) lands at
6.5 m/s on a plate carried by the calibrated CAT 793D model. Halving the coupling
interval (4 -> 2 DEM steps of 0.1 ms) changes the seat r.m.s. by less than 1 %
(issue 17; measured 0.03 % on the vertical axis, the first-order-hold update of the
truck's state makes the scheme close to second order: 8 -> 4 steps changed it 0.12 %).
"""

from __future__ import annotations

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial
from hislo.vibration.coupled import TruckBody
from hislo.vibration.models import load_model

from dem_backends import BACKENDS, settings_kwargs

PLATE = (np.array([[-4, -3, 0], [4, -3, 0], [4, 3, 0], [-4, 3, 0]], float),
         np.array([[0, 1, 2], [0, 2, 3]]))


def drop_on_truck(coupling_dt_s, dt_s=1e-4, duration_s=0.6, motion=True, backend="numba"):
    model = load_model("cat-793d")
    sim = DemSystem(DemSettings(dt_s=dt_s, verbose=False, n_threads=1,
                                **settings_kwargs(backend)))
    sim.add_material(LinearMaterial("rock", 2700.0, 5e7, 3e7, 0.6, damping_ratio=0.0))
    body = TruckBody(model, coupling_dt_s=coupling_dt_s)
    sim.add_mesh("body", *PLATE, material="rock", motion=body if motion else None)
    sim.add_particles([[1.0, 0.5, 0.8]], 0.5, "rock", velocities_m_s=[0.0, 0.0, -6.0])
    sim.initialise()
    sim.advance(duration_s=duration_s)
    return sim, body


@pytest.mark.parametrize("backend", BACKENDS)
def test_halving_the_coupling_interval_changes_seat_rms_below_1_percent(backend):
    _s1, coarse = drop_on_truck(4e-4, backend=backend)
    _s2, fine = drop_on_truck(2e-4, backend=backend)
    assert coarse.coupling_steps(1e-4) == 4 and fine.coupling_steps(1e-4) == 2
    a = np.linalg.norm(coarse.response().rms_m_s2("seat"))
    b = np.linalg.norm(fine.response().rms_m_s2("seat"))
    assert a > 1.0  # the impact reaches the seat
    assert a == pytest.approx(b, rel=0.01)
    for p in ("lumbar", "cervical"):
        assert np.linalg.norm(coarse.response().rms_m_s2(p)) == pytest.approx(
            np.linalg.norm(fine.response().rms_m_s2(p)), rel=0.01)
