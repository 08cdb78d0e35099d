"""Response.continued: a response carried on past its end from tail samples (the shared
interpolation of the two-way run's tails, hislo.vibration.carry and hislo.study.coupling)."""

from __future__ import annotations

import numpy as np
import pytest

from hislo.signals import Response


def _resp(t, meta=None):
    a = np.column_stack([np.sin(t), 2 * t, np.ones_like(t)])
    return Response(t, {"seat": a, "cab_floor": -a}, "test", meta=meta or {"k": 1})


def test_keeps_the_original_samples_and_interpolates_the_tail_linearly():
    t = np.arange(0, 1.0001, 0.1)
    r = _resp(t)
    grid = np.arange(0, 2.0001, 0.1)
    tail_t = np.array([1.5, 2.0])
    tail = {"seat": np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]),
            "cab_floor": np.array([[5.0, 5.0, 5.0], [5.0, 5.0, 5.0]])}
    out = r.continued(grid, tail_t, tail)
    assert out.time_s.shape == grid.shape
    np.testing.assert_array_equal(out.accel_m_s2["seat"][: t.size], r.accel_m_s2["seat"])
    # halfway between the last sample (t = 1.0) and the first tail sample (t = 1.5)
    i = int(np.argmin(abs(grid - 1.2)))
    expect = r.accel_m_s2["seat"][-1] + (1.2 - 1.0) / 0.5 * (tail["seat"][0] - r.accel_m_s2["seat"][-1])
    np.testing.assert_allclose(out.accel_m_s2["seat"][i], expect, rtol=1e-12)
    np.testing.assert_allclose(out.accel_m_s2["seat"][-1], [1.0, 2.0, 3.0], rtol=1e-12)
    np.testing.assert_allclose(out.accel_m_s2["cab_floor"][-1], [5.0, 5.0, 5.0], rtol=1e-12)
    assert out.meta == {"k": 1} and out.meta is not r.meta


def test_meta_replaced_and_missing_point_named():
    t = np.arange(0, 1.0001, 0.1)
    r = _resp(t)
    grid = np.arange(0, 1.5001, 0.1)
    out = r.continued(grid, np.array([1.5]), {"seat": np.zeros((1, 3)),
                                              "cab_floor": np.zeros((1, 3))}, {"x": True})
    assert out.meta == {"x": True}
    with pytest.raises(KeyError, match="cab_floor"):
        r.continued(grid, np.array([1.5]), {"seat": np.zeros((1, 3))})
