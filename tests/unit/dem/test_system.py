"""DemSystem lifecycle, inputs, guards, determinism."""

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, HertzMindlinMaterial, LinearMaterial
from hislo.errors import InputError, SimulationError

from .conftest import rock, small_bed


def one_sphere(**settings):
    kw = dict(dt_s=1e-5, verbose=False, n_threads=1)
    kw.update(settings)
    sim = DemSystem(DemSettings(**kw))
    sim.add_material(rock())
    return sim


def test_unknown_material_names_close_match():
    sim = one_sphere()
    with pytest.raises(InputError, match="did you mean 'rock'"):
        sim.add_particles([[0, 0, 0]], [0.1], material="rok")


def test_material_of_other_model_rejected():
    sim = one_sphere()
    with pytest.raises(InputError, match="HertzMindlinMaterial|LinearMaterial"):
        sim.add_material(HertzMindlinMaterial("glass", 2800, 4.8e10, 0.2, 0.35))


def test_bad_radius_named():
    sim = one_sphere()
    with pytest.raises(InputError, match=r"radii_m\[1\]"):
        sim.add_particles([[0, 0, 0], [1, 0, 0]], [0.1, -0.1], material="rock")


def test_settings_reject_unknown_keyword():
    with pytest.raises(ValueError, match="extra"):
        DemSettings(dt_s=1e-5, time_step=3)


def test_damping_given_twice_rejected():
    with pytest.raises(InputError, match="one of"):
        LinearMaterial("r", 2700, 1e7, 1e7, 0.5, damping_ratio=0.1, restitution=0.5)


def test_time_step_refused_above_tenth_of_contact_period():
    sim = one_sphere(dt_s=3e-4)
    sim.add_particles([[0, 0, 0.5], [0, 0, 1]], [0.1, 0.1], material="rock")
    with pytest.raises(InputError, match="contact period"):
        sim.initialise()


def test_time_step_forced_runs_and_period_reported():
    sim = one_sphere(dt_s=3e-4, force_dt=True)
    sim.add_particles([[0, 0, 0.5], [0, 0, 1]], [0.1, 0.1], material="rock")
    sim.initialise()
    m = 2739 * 4 / 3 * np.pi * 0.1 ** 3
    assert sim.contact_period_s == pytest.approx(2 * np.pi * np.sqrt(m / 2 / 5e7), rel=1e-12)


def test_domain_guard_names_particle_and_axis():
    sim = one_sphere(domain_min_m=(-1, -1, -0.5), domain_max_m=(1, 1, 2))
    sim.add_particles([[0, 0, 0.5], [0.5, 0, 0.5]], [0.1, 0.1], material="rock",
                      velocities_m_s=[[0, 0, 0], [0, 0, 0]])
    sim.initialise()
    with pytest.raises(SimulationError, match=r"particle [01] .*left the domain along z"):
        sim.advance(duration_s=0.5)


def test_overlap_guard_names_both_particles():
    sim = one_sphere(max_overlap_fraction=0.1)
    sim.add_particles([[0, 0, 0], [0.15, 0, 0]], [0.1, 0.1], material="rock")
    with pytest.raises(SimulationError, match=r"t = 0 s .*overlaps particle [01] by 0.05"):
        sim.initialise()  # the initial state is checked too


def test_speed_guard():
    sim = one_sphere(max_speed_m_s=5.0)
    sim.add_particles([[0, 0, 0]], [0.1], material="rock", velocities_m_s=[[6, 0, 0]])
    sim.initialise()
    with pytest.raises(SimulationError, match="max_speed_m_s"):
        sim.advance(steps=2)


def test_free_fall_matches_analytic():
    sim = one_sphere(dt_s=1e-3, force_dt=True)  # no contacts: any step is exact
    sim.add_particles([[0, 0, 10.0]], [0.1], material="rock", velocities_m_s=[[1, 0, 2]])
    sim.initialise()
    sim.advance(steps=500)
    t = 0.5
    x = sim.positions_m[0]
    # velocity Verlet is exact for constant acceleration
    assert x == pytest.approx([t, 0, 10 + 2 * t - 0.5 * 9.81 * t * t], rel=1e-12, abs=1e-12)
    assert sim.time_s == pytest.approx(0.5)


def test_public_arrays_keep_input_order_after_spatial_sort():
    sim = small_bed()
    r0 = sim._batches[0].radii.copy()
    sim.initialise()
    sim.advance(steps=300)
    assert np.array_equal(sim.radii_m, r0)
    assert not np.array_equal(sim.a.particles.public_id, np.arange(len(r0)))  # internally re-sorted


def test_results_identical_for_1_and_2_threads():
    a = small_bed(n_threads=1)
    b = small_bed(n_threads=2)
    for s in (a, b):
        s.initialise()
        s.advance(steps=400)
    assert np.array_equal(a.positions_m, b.positions_m)
    assert np.array_equal(a.angular_velocities_rad_s, b.angular_velocities_rad_s)
    assert np.array_equal(a.tracker("floor").force_N, b.tracker("floor").force_N)


def test_history_survives_neighbour_rebuilds():
    """Same run with a tiny skin (many rebuilds, re-sorts) and a large one (few)."""
    a = small_bed(skin_m=0.004)
    b = small_bed(skin_m=0.05)
    for s in (a, b):
        s.initialise()
        s.advance(steps=1500)
    assert a.neighbour_rebuilds > 3 * b.neighbour_rebuilds
    # identical physics; only the summation order of forces may differ after re-sorting
    assert np.allclose(a.positions_m, b.positions_m, atol=1e-9)


def test_count_moving_and_kinetic_energy():
    sim = one_sphere()
    sim.add_particles([[0, 0, 1], [1, 0, 1]], [0.1, 0.1], "rock",
                      velocities_m_s=[[0, 0, 0], [2, 0, 0]])
    sim.initialise()
    assert sim.count_moving(0.05) == (1, 1)
    m = 2739 * 4 / 3 * np.pi * 1e-3
    assert sim.kinetic_energy_J() == pytest.approx(0.5 * m * 4)


def test_configuration_after_initialise_refused():
    sim = one_sphere()
    sim.add_particles([[0, 0, 1]], [0.1], "rock")
    sim.initialise()
    with pytest.raises(InputError, match="before initialise"):
        sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")


def test_progress_and_callback_stop():
    sim = small_bed()
    sim.initialise()
    seen = []

    def cb(s):
        seen.append(s.step)
        return s.step < 30  # stop after the third call

    sim.advance(steps=100, progress=True, callback=cb, callback_every=10)
    assert seen == [10, 20, 30] and sim.step == 30


def test_numba_refuses_float32_that_bypassed_validation():
    """precision='float32' is the warp backend's; settings copied without validation
    (model_copy, as a resumed checkpoint's may be) are refused when numba prepares."""
    s = DemSettings(dt_s=1e-5, verbose=False).model_copy(update={"precision": "float32"})
    sim = DemSystem(s)
    sim.add_material(rock())
    sim.add_particles(np.array([[0.0, 0.0, 0.5], [0.5, 0.0, 0.5]]), np.array([0.1, 0.1]),
                      "rock")
    with pytest.raises(InputError, match=r"DemSettings.precision.*float64.*numba"):
        sim.initialise()
