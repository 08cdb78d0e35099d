"""The compiled loops of TruckBody (hislo.vibration.coupled_kernels) against numpy.

The kernels sum in another order than BLAS, so they agree with the numpy expressions of
the scheme to rounding: 1e-12 of each array's largest entry (the differences measured
are ~1e-15).
"""

from __future__ import annotations

import numpy as np
import pytest

from hislo.vibration.coupled import TruckBody
from hislo.vibration.models import load_model

REL = 1e-12  # rounding of ~100-term sums in another order


def _rodrigues(theta):
    """R of rotation vectors (n, 3): I + sin φ K + (1 − cos φ) K K (numpy reference)."""
    ang = np.linalg.norm(theta, axis=1)
    u = theta / np.where(ang > 0, ang, 1.0)[:, None]
    k = np.zeros((theta.shape[0], 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -u[:, 2], u[:, 1], -u[:, 0]
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = u[:, 2], -u[:, 1], u[:, 0]
    s, c = np.sin(ang)[:, None, None], np.cos(ang)[:, None, None]
    return np.eye(3)[None] + s * k + (1 - c) * (k @ k)


@pytest.fixture(scope="module")
def body():
    b = TruckBody(load_model("cat-793d"), coupling_dt_s=4 * 2e-4, points=("seat",))
    b.start(0.5, np.array([0.4, -0.3, 0.2]), 2e-4)
    return b


def _close(a, b):
    return np.abs(a - b).max() <= REL * np.abs(b).max()


def test_poses_follow_the_state_path(body):
    rng = np.random.default_rng(5)
    body.set_state(np.concatenate([[0.5], rng.normal(size=body._x.size) * 1e-3,
                                   rng.normal(size=6) * 1e5]))
    ts = 0.5 + np.arange(5) * 2e-4
    rows = body.poses(ts)
    m = body._mats
    y = m["path_x"] @ body._x + m["path_q"] @ body._Q
    R = _rodrigues(y[:, 3:6])
    c = body._ref + y[:, 0:3]
    assert _close(rows[:, 0:9], R.reshape(-1, 9))
    assert _close(rows[:, 9:12], c - np.einsum("nij,j->ni", R, body._ref))
    assert _close(rows[:, 12:15], y[:, 9:12]) and _close(rows[:, 18:21], y[:, 6:9])
    assert np.array_equal(rows[:, 15:18], c)
    # one time at a time: the same rows, to the bit
    assert np.array_equal(np.vstack([body.poses(np.array([t])) for t in ts]), rows)
    Rk = rows[:, 0:9].reshape(-1, 3, 3)  # a rotation: R Rᵀ = I to rounding
    assert np.abs(np.einsum("nij,nkj->nik", Rk, Rk) - np.eye(3)).max() < REL


def test_update_advances_the_state_and_records(body):
    rng = np.random.default_rng(6)
    x0, q0 = rng.normal(size=body._x.size) * 1e-3, rng.normal(size=6) * 1e5
    body.set_state(np.concatenate([[0.5], x0, q0]))
    f, tq = rng.normal(size=3) * 1e5, rng.normal(size=3) * 1e4
    body.update(0.5 + 4 * 2e-4, f, tq)
    m = body._mats
    q1 = np.concatenate([f, tq])
    want = m["Phi"] @ x0 + m["Gam0"] @ q0 + m["Gam1"] @ q1
    assert _close(body._x, want)
    assert _close(body._rec_y[-1], m["C_acc"] @ want + m["D_acc"] @ q1)
    # the cached path of the new interval is the one computed afresh from the state
    rows = body.poses(0.5 + 4 * 2e-4 + np.arange(5) * 2e-4)
    body.set_state(body.state())
    assert np.array_equal(body.poses(0.5 + 4 * 2e-4 + np.arange(5) * 2e-4), rows)
