"""The coupled truck carried on with the rock at rest on it (issue 17, the two-way
run's swings and tail): the rigid load's mass properties, the carried model, its
static limit and its continuity with the coupled run."""

from __future__ import annotations

import numpy as np
import pytest

from hislo.dem.coupled import RestingLoad
from hislo.errors import InputError
from hislo.vibration.carry import CarriedTail, _carried_system, carry_at_rest
from hislo.vibration.coupled import TruckBody
from hislo.vibration.models import load_model

G = 9.81


@pytest.fixture(scope="module")
def model():
    return load_model("cat-793d")


def _body(model, h=2e-3, ref=(0.0, 0.0, 0.0)):
    body = TruckBody(model, coupling_dt_s=h, points=("seat", "lumbar"))
    body.start(0.0, np.asarray(ref, float), h)
    return body


def test_resting_load_of_two_spheres():
    """Two 1 kg spheres of 0.1 m radius at x = ±1 m: c = 0, J = diag(0.008, 2.008,
    2.008) kg m² (parallel axes plus 2/5 m a² each), exactly."""
    load = RestingLoad.of_spheres([[-1.0, 0, 0], [1.0, 0, 0]], [1.0, 1.0], [0.1, 0.1])
    assert load.mass_kg == 2.0
    assert load.centroid_m == pytest.approx([0, 0, 0], abs=1e-15)
    assert load.inertia_kg_m2 == pytest.approx(np.diag([0.008, 2.008, 2.008]), abs=1e-12)
    assert load.weight_N == pytest.approx([0, 0, -2 * G])
    w = load.wrench_about([0.0, 1.0, 0.0])  # the weight 1 m beside the point: a moment
    assert w == pytest.approx([0, 0, -2 * G, 2 * G, 0, 0])
    with pytest.raises(InputError, match="at least one sphere"):
        RestingLoad.of_spheres(np.zeros((0, 3)), [], [])


def test_the_carried_mass_matrix_is_the_models_payload_matrix(model):
    """A load at the model's payload centroid with the payload box's inertia gives the
    model's own mass matrix with that payload (the one-way chain's mass schedule) to
    round-off."""
    m = 60_000.0
    lx, ly, lz = model.payload_box_m
    J = m / 12 * np.diag([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])
    load = RestingLoad(m, np.array([0.0, 0.0, model.payload_centroid_height_m]), J)
    at = np.asarray(model.load_origin_m) + load.centroid_m
    Tc = model.point_matrix(model.load_body, at)
    Sr = model.selection(model.load_body)[3:]
    M = model.mass_matrix() + m * Tc.T @ Tc + Sr.T @ J @ Sr
    np.testing.assert_allclose(M, model.mass_matrix(m), rtol=1e-12, atol=1e-9)
    Phi, Gam, C_acc, D_acc, Fg = _carried_system(_body(model), load)
    assert Fg == pytest.approx([0, 0, -m * G])
    assert Phi.shape == (2 * model.n_dof, 2 * model.n_dof) and Gam.shape[1] == 3


def test_at_rest_under_the_load_stays_at_rest(model):
    """From the static deflection under the load's weight (K q = T_cᵀ F_g, q̇ = 0) the
    carried truck does not move: accelerations below 1e-9 m/s², state unchanged to 1e-12
    m; afterwards the body's wrench is the weight about its reference point."""
    load = RestingLoad(50_000.0, np.array([1.0, 0.3, 1.2]), np.diag([1e5, 2e5, 2e5]))
    ref = np.array([0.5, 0.0, 0.0])
    body = _body(model, ref=ref)
    Tc = model.point_matrix(model.load_body, np.asarray(model.load_origin_m) + load.centroid_m)
    q = np.linalg.solve(model.stiffness_matrix(), Tc.T @ load.weight_N)
    n = model.n_dof
    st = body.state()
    st[1:1 + n], st[1 + n:1 + 2 * n] = q, 0.0
    body.set_state(st)
    resp = carry_at_rest(body, load, 1.0)
    assert resp.time_s.size == 500 and resp.time_s[0] == pytest.approx(2e-3)
    for p in ("seat", "lumbar"):
        assert np.max(np.abs(resp.accel_m_s2[p])) < 1e-9
    after = body.state()
    assert after[1:1 + n] == pytest.approx(q, abs=1e-12)
    assert after[0] == st[0]  # no DEM time passed
    assert after[-6:] == pytest.approx(load.wrench_about(ref), rel=1e-12)
    assert resp.meta["carried_at_rest"] is True
    with pytest.raises(InputError, match="duration_s"):
        carry_at_rest(body, load, -1.0)


def test_a_sudden_load_ends_at_its_static_deflection(model):
    """From the empty truck at rest, the load put on at once: after 250 s (the slowest
    mode, decay rate 0.075 1/s, down by e^{-19}) the state is the static deflection
    K⁻¹ T_cᵀ F_g (1e-6 m), at rest; on the way the seat was shaken."""
    load = RestingLoad(40_000.0, np.array([-1.0, 0.0, 1.0]), np.diag([8e4, 1.5e5, 1.5e5]))
    body = _body(model, h=0.02)
    resp = carry_at_rest(body, load, 250.0)
    Tc = model.point_matrix(model.load_body, np.asarray(model.load_origin_m) + load.centroid_m)
    q = np.linalg.solve(model.stiffness_matrix(), Tc.T @ load.weight_N)
    n = model.n_dof
    x = body.state()[1:1 + 2 * n]
    assert x[:n] == pytest.approx(q, abs=1e-6)
    assert np.max(np.abs(x[n:])) < 1e-6
    assert np.max(np.abs(resp.accel_m_s2["seat"][:, 2])) > 0.1


def test_carried_tail_extends_a_response(model):
    from hislo.signals import Response

    h = 1e-3
    load = RestingLoad(40_000.0, np.array([0.0, 0.0, 1.0]), np.diag([8e4, 1.5e5, 1.5e5]))
    body = _body(model, h=h)
    t0 = np.arange(0.0, 1.0 + 1e-9, 1e-3)
    resp = Response(t0, {"seat": np.zeros((t0.size, 3)), "lumbar": np.zeros((t0.size, 3))},
                    "m", (), None, {"coupling": "two-way"})
    tail = CarriedTail(body, load, 1.0)
    longer = np.arange(0.0, 3.0 + 1e-9, 1e-3)
    out = tail.extend(resp, longer)
    assert out.time_s.size == longer.size
    assert out.meta["tail_carried_at_rest"] is True
    # the tail is the truck ringing under the sudden load, the recorded part untouched
    assert np.all(out.accel_m_s2["seat"][:t0.size] == 0.0)
    assert np.max(np.abs(out.accel_m_s2["seat"][t0.size:, 2])) > 0.1
    # extending again only carries on what is new (same samples where they overlap)
    again = tail.extend(out, np.arange(0.0, 4.0 + 1e-9, 1e-3))
    np.testing.assert_array_equal(again.accel_m_s2["seat"][:longer.size],
                                  out.accel_m_s2["seat"])
    assert body.state()[1:] == pytest.approx(np.r_[np.zeros(2 * model.n_dof), np.zeros(6)])
