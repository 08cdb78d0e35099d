"""Multibody assembly, modal analysis and the exact-discretisation solver."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hislo.errors import DataFileError, InputError, SimulationError
from hislo.signals import ForceHistory
from hislo.vibration.human import SeatedHuman
from hislo.vibration.modal import modal_analysis
from hislo.vibration.models import load_model
from hislo.vibration.multibody import (Body, Element, MultibodyModel, Point, model_from_dict,
                                       point_map)
from hislo.vibration.response import truck_response
from hislo.vibration.solve import modal_discretisation, simulate, state_space


def block_on_four_springs(k=1e6, c=2e4, m=1000.0):
    """A 1 m x 2 m block on four equal corner springs (x, y, z)."""
    body = Body("block", m, (200.0, 100.0, 250.0), (0.0, 0.0, 0.5))
    corners = [(sx * 1.0, sy * 0.5, 0.0) for sx in (-1, 1) for sy in (-1, 1)]
    els = tuple(Element(f"spring{i}", "ground", "block", p, p, (k / 2, k / 2, k), (c, c, c))
                for i, p in enumerate(corners))
    return MultibodyModel("block", (body,), els, (Point("top", "block", (0.3, 0.2, 1.0)),),
                          "block", (0.0, 0.0, 1.0))


def test_point_map_is_small_rotation_kinematics():
    r = np.array([1.0, 2.0, 3.0])
    theta = np.array([0.01, -0.02, 0.03])
    u = point_map(r) @ np.concatenate([np.zeros(3), theta])
    assert np.allclose(u, np.cross(theta, r))


def test_static_deflection_equals_weight_over_stiffness():
    """Payload weight W at the stiffness centre: heave W / (4 k), no rotation."""
    model = block_on_four_springs()
    W = 218000 * 9.81
    q = model.static_deflection_m([0, 0, -W], (0.0, 0.0, 0.0))
    assert q[2] == pytest.approx(-W / 4e6, rel=1e-12)
    assert np.allclose(q[[0, 1, 3, 4, 5]], 0, atol=1e-12)


def test_cat_793d_static_deflection_under_the_payload():
    """Springs in series per corner: body-floor sag under 218 t matches the corner chains."""
    model = load_model()
    W = 218000 * 9.81
    q = model.static_deflection_m([0, 0, -W])
    # total vertical reaction of the tyres equals the applied weight (equilibrium)
    K = model.stiffness_matrix()
    reaction = 0.0
    for e in model.elements:
        if e.body_a == "ground":
            reaction += e.stiffness_N_m[2] * (model.element_map(e) @ q)[2]
    assert -reaction == pytest.approx(W, rel=1e-9)
    # heave of the sprung body from the lever rule over the corner series stiffnesses
    xf = model.body("front_wheel_left").com_m[0]
    x_load = model.load_origin_m[0]
    front_share = x_load / xf
    kf = 1 / (1 / model.element("strut_front_left").stiffness_N_m[2]
              + 1 / model.element("tyre_front_left").stiffness_N_m[2])
    kr_tyre = 2 * model.element("tyre_rear_left_inner").stiffness_N_m[2]
    kr = 1 / (1 / model.element("strut_rear_left").stiffness_N_m[2] + 1 / kr_tyre)
    z_front = front_share * W / (2 * kf)
    z_rear = (1 - front_share) * W / (2 * kr)
    sag_expected = z_rear + (z_front - z_rear) * x_load / xf
    sag = -(model.point_matrix("dump_body", np.asarray(model.load_origin_m)) @ q)[2]
    assert sag == pytest.approx(sag_expected, rel=0.02)
    assert np.allclose(K, K.T, rtol=1e-12, atol=1e-12 * np.abs(K).max())


def test_free_undamped_energy_is_conserved():
    """No damping, no force: ½q̇ᵀMq̇ + ½qᵀKq stays constant (exact discretisation)."""
    model = load_model(calibrated=False)
    M, K = model.mass_matrix(), model.stiffness_matrix()
    n = model.n_dof
    ss = state_space(M, K, np.zeros_like(K), model.load_matrix(), [])
    md = modal_discretisation(ss)
    rng = np.random.default_rng(1)
    x0 = np.concatenate([1e-3 * rng.standard_normal(n), 1e-2 * rng.standard_normal(n)])
    _, _, _, states = simulate(md, ss, np.zeros((4001, 3)), 1e-3, x0, want_state=True)
    q, v = states[:, :n], states[:, n:]
    energy = 0.5 * np.einsum("ij,jk,ik->i", v, M, v) + 0.5 * np.einsum("ij,jk,ik->i", q, K, q)
    assert np.ptp(energy) / energy[0] < 1e-8


def test_solver_matches_an_independent_integration():
    """Exact discretisation vs solve_ivp (Radau) on the block model with a ramped force."""
    model = block_on_four_springs()
    M, K, C = model.mass_matrix(), model.stiffness_matrix(), model.damping_matrix()
    top = model.point_matrix("block", (0.3, 0.2, 1.0))
    ss = state_space(M, K, C, model.load_matrix((0.4, -0.3, 0.0)), [top])
    md = modal_discretisation(ss)
    t = np.arange(0, 1.0, 1e-3)
    f = np.column_stack([2e3 * np.sin(7 * t), 0 * t, -5e4 * np.clip(t / 0.2, 0, 1)])
    acc, disp, _, _ = simulate(md, ss, f, 1e-3, want_state=True)
    rhs = lambda tt, x: ss.A @ x + ss.B @ np.array([2e3 * np.sin(7 * tt), 0,
                                                   -5e4 * min(tt / 0.2, 1.0)])
    sol = solve_ivp(rhs, (0, t[-1]), np.zeros(12), method="Radau", t_eval=t, rtol=1e-10,
                    atol=1e-13, max_step=1e-3)
    ref_disp = (ss.C_disp @ sol.y).T
    assert np.max(np.abs(disp - ref_disp)) < 1e-4 * np.max(np.abs(ref_disp))


def test_stiff_tyres_stay_stable_at_a_coarse_step():
    """A 1e10 N/m contact with a 5 ms step: exact discretisation does not blow up."""
    model = block_on_four_springs(k=1e10, c=1e5)
    ss = state_space(model.mass_matrix(), model.stiffness_matrix(), model.damping_matrix(),
                     model.load_matrix(), [model.point_matrix("block", (0, 0, 1.0))])
    md = modal_discretisation(ss)
    f = np.zeros((2000, 3))
    f[10:, 2] = -1e4
    _, disp, _, _ = simulate(md, ss, f, 5e-3, want_state=True)
    assert np.all(np.isfinite(disp))
    assert disp[-1, 2] == pytest.approx(-1e4 / 4e10, rel=1e-3)


def test_unrestrained_model_is_refused():
    body = Body("free", 10.0, (1.0, 1.0, 1.0), (0, 0, 0), ("x", "z"))
    el = Element("zonly", "ground", "free", (0, 0, 0), (0, 0, 0), (0, 0, 1e4), (0, 0, 10))
    model = MultibodyModel("free", (body,), (el,), (), "free", (0, 0, 0))
    with pytest.raises(SimulationError, match="rigid-body"):
        modal_discretisation(state_space(model.mass_matrix(), model.stiffness_matrix(),
                                         model.damping_matrix(), model.load_matrix(), []))


def test_data_file_errors_name_the_parameter():
    with pytest.raises(DataFileError, match="source"):
        model_from_dict({"model": {"load_origin_m": {"value": [0, 0, 0]}},
                         "bodies": {"a": {"mass_kg": {"value": 1.0, "source": "x"},
                                          "inertia_kg_m2": {"value": [1, 1, 1], "source": "x"},
                                          "com_m": {"value": [0, 0, 0], "source": "x"}}}})
    with pytest.raises(InputError, match="elements.e.body"):
        MultibodyModel("m", (Body("a", 1.0, (1, 1, 1), (0, 0, 0)),),
                       (Element("e", "ground", "b", (0, 0, 0), (0, 0, 0), (1, 1, 1),
                                (1, 1, 1)),), (), "a", (0, 0, 0))
    with pytest.raises(InputError, match="did you mean"):
        load_model().point("seet")


def test_every_shipped_parameter_has_a_source():
    model = load_model()
    assert len(model.sources) > 60
    assert all(s.strip() for s in model.sources.values())


def test_human_model_primary_resonance_4_to_5_hz():
    """Boileau & Rakheja (1998): apparent-mass peak at 4.57 Hz (evaluation-notes §6.2)."""
    human = SeatedHuman.from_model(load_model())
    assert human == SeatedHuman.boileau_rakheja_1998()
    f0 = human.primary_resonance_hz()
    assert 4.0 <= f0 <= 5.0
    assert f0 == pytest.approx(4.57, abs=0.05)
    assert human.apparent_mass_kg([0.5])[0] == pytest.approx(sum(human.mass_kg), rel=0.02)
    t10 = human.transmissibility([10.0])[0]
    assert t10 == pytest.approx([0.57, 0.54, 0.63, 0.67], abs=0.02)


def test_modal_analysis_reports_heave_and_pitch_of_the_chassis():
    modes = modal_analysis(load_model())
    assert np.all(np.diff(modes.undamped_hz) >= -1e-9)
    low = [r for r in modes.table() if r["f_undamped_Hz"] < 3]
    assert any("chassis.z" in r["dominant"].split(",")[0] for r in low)
    assert any("chassis.ry" in r["dominant"].split(",")[0] for r in low)
    assert np.all((modes.damping_ratio > 0) & (modes.damping_ratio <= 1.0 + 1e-9))


def test_truck_response_shapes_and_linearity():
    t = np.arange(0, 6, 1 / 500)
    fz = 1e6 * np.where((t > 0.5) & (t < 0.6), np.sin(np.pi * (t - 0.5) / 0.1), 0.0)
    f1 = ForceHistory(t, np.zeros_like(t), fz, "pulse")
    f2 = ForceHistory(t, np.zeros_like(t), 2 * fz, "pulse")
    r1, r2 = truck_response(f1), truck_response(f2)
    assert r1.points == ("seat", "lumbar", "cervical")
    assert r1.accel_m_s2["seat"].shape == (t.size, 3)
    assert np.allclose(r2.accel_m_s2["seat"], 2 * r1.accel_m_s2["seat"], atol=1e-9)
    assert np.max(np.abs(r1.accel_m_s2["seat"][t < 0.5])) == 0.0   # causal
    with pytest.raises(InputError, match="point"):
        truck_response(f1, points=("steering_wheel",))


def test_mass_schedule_adds_the_material_at_rest_before_each_pass():
    from hislo.impact import compute_force
    from hislo.scenario import default_scenario
    from hislo.vibration.response import _segments

    for name in ("aouad-point", "thesis-triangular"):
        f = compute_force(default_scenario(), name, sample_rate_hz=200.0)
        segs = _segments(f, True)
        t = f.time_s
        first = [p for i0, _, p in segs if t[i0] < f.passes[1].start_s]
        second = [p for i0, _, p in segs if t[i0] >= f.passes[1].start_s]
        assert all(p == 0.0 for p in first)
        assert second == [pytest.approx(f.passes[0].mass_kg)]
    model = load_model()
    dm = model.mass_matrix(90718.5) - model.mass_matrix()
    i = model.dof_labels.index("dump_body.z")
    assert dm[i, i] == pytest.approx(90718.5)


def test_moving_load_point_uses_its_load_weighted_mean():
    t = np.arange(0, 3, 1 / 500)
    fz = 1e6 * np.where((t > 0.5) & (t < 0.6), np.sin(np.pi * (t - 0.5) / 0.1), 0.0)
    moving = np.column_stack([np.where(fz > 0, 1.0, 9.0), 0 * t, 0 * t])
    r1 = truck_response(ForceHistory(t, np.zeros_like(t), fz, "p", point_m=moving))
    r2 = truck_response(ForceHistory(t, np.zeros_like(t), fz, "p", point_m=[1.0, 0, 0]))
    assert np.allclose(r1.accel_m_s2["seat"], r2.accel_m_s2["seat"])
