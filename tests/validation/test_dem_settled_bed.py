"""A settled bed's vertical force on its container equals its weight (statics), within 0.1 %.

The container is a triangle-mesh open box with named parts. What statics and Coulomb's law
guarantee, and so what is asserted (on any CPU and any rounding):
- the parts' forces add up to the box's (bookkeeping, to 1e-9);
- the box carries the bed's weight vertically and nothing horizontally (the bed is at rest);
- each contact's friction is at most mu times its normal force, so a side wall's vertical
  (friction) force is at most mu times its horizontal (normal) force, and the floor's
  horizontal force at most mu times its vertical force.
How the weight is shared between floor and walls is NOT asserted: it depends on the
settling history of a chaotic packing (measured on an AMD EPYC: floor 2480 N of 2453 N with
the default flags, 2155 N when numba compiles for a generic x86-64 target; walls pulled up
or pushed down accordingly), so any rounding difference can change it (issue 11.3).

Runs on both DEM backends (issue 18); the warp case (Warp's CPU device, one thread) is
slow: 101 s of CPU against about 20 s on numba (2-core AMD EPYC, 2026-12-17).
"""

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial, fill_box, open_box_mesh

from dem_backends import settings_kwargs, warp_slow


@pytest.mark.parametrize("backend", warp_slow)
def test_settled_bed_weight_on_container(backend):
    sim = DemSystem(DemSettings(dt_s=2.5e-5, verbose=False, n_threads=1, record_every=100,
                                local_damping=0.3, steps_per_call=4000,
                                **settings_kwargs(backend)))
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
    forces = sim.current_wall_forces_N()
    box = forces["box"]
    assert np.hypot(box[0], box[1]) < 1e-3 * weight  # at rest: no net horizontal force
    mu = 0.65
    for part, normal_axis in (("x_lo", 0), ("x_hi", 0), ("y_lo", 1), ("y_hi", 1)):
        f = forces[f"box/{part}"]
        # Coulomb at every contact. The few spheres touching the box's edges have inclined
        # normals that add a little normal force to a wall's vertical; measured at 0.1-0.3 of
        # the bound with either compilation, so the bound stands without a margin.
        assert abs(f[2]) <= mu * abs(f[normal_axis]), (part, f)
    floor = forces["box/floor"]
    assert np.hypot(floor[0], floor[1]) <= mu * abs(floor[2])
    moving, at_rest = sim.count_moving(1e-3)
    assert moving == 0 and at_rest == sim.n_particles
