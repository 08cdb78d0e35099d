"""A settled bed's vertical force on its container equals its weight (statics), within 0.1 %.

The container is a triangle-mesh open box with named parts; the floor carries less than
the weight because the walls carry part of it by friction (Janssen 1895), but floor plus
walls carry all of it.
"""

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial, fill_box, open_box_mesh


def test_settled_bed_weight_on_container():
    sim = DemSystem(DemSettings(dt_s=2.5e-5, verbose=False, n_threads=1, record_every=100,
                                local_damping=0.3, steps_per_call=4000))
    sim.add_material(LinearMaterial("rock", 2739.0, 5e7, 3e7, 0.65, damping_ratio=0.5))
    lo, hi = np.zeros(3), np.array([0.6, 0.6, 1.5])
    pos, rad = fill_box(lo + 0.001, hi - 0.001, 250.0, 2739.0, radius_range_m=(0.04, 0.06),
                        seed=11)
    sim.add_particles(pos, rad, "rock")
    v, f, parts = open_box_mesh(lo, hi, n_per_side=3)
    sim.add_mesh("box", v, f, material="rock", parts=parts)
    sim.initialise()
    ran = sim.settle(max_duration_s=6.0, kinetic_energy_J=1e-7)
    assert ran < 6.0 and sim.kinetic_energy_J() < 1e-7
    weight = float(sim.masses_kg.sum()) * 9.81
    fz = {p: -sim.current_wall_forces_N()[f"box/{p}"][2] for p in parts}
    total = -sim.current_wall_forces_N()["box"][2]
    assert total == pytest.approx(weight, rel=1e-3)
    assert sum(fz.values()) == pytest.approx(total, rel=1e-9)
    assert fz["floor"] < total  # the walls hold some of it by friction
    moving, at_rest = sim.count_moving(1e-3)
    assert moving == 0 and at_rest == sim.n_particles
