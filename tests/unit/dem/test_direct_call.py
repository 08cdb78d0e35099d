"""numba_cpu.driver.DirectCall: the compiled entry point without numba's per-call typing."""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from hislo.dem.backends.numba_cpu.driver import DirectCall

Group = namedtuple("Group", "a b")


@njit
def _axpy(g, x, n):
    for i in range(n):
        g.a[i] += g.b[i] * x[i]
    return g.a.sum()


def test_same_result_as_the_dispatcher_through_the_entry_point():
    g = Group(np.zeros(4), np.arange(4.0))
    call = DirectCall(_axpy, 1)
    first = call(g, np.ones(4), 4)  # compiles through the dispatcher
    assert first == _axpy(Group(np.zeros(4), np.arange(4.0)), np.ones(4), 4) == 6.0
    assert call(g, np.ones(4), 4) == 12.0 and call._entry is not None  # entry point
    # another group object or other argument types: found again, or the dispatcher
    h = Group(np.zeros(4), np.ones(4))
    assert call(h, np.full(4, 2.0), 4) == 8.0
    assert call(h, np.full(4, 2.0, np.float32), 4) == 16.0  # float32: compiled anew
    assert call(h, np.full(4, 2.0, np.float32)[::-1], 4) == 24.0  # not contiguous
    assert g.a.tolist() == [0.0, 2.0, 4.0, 6.0]
