"""Shared synthetic records for the iso2631 tests."""

import numpy as np
import pytest

SHIFT_FS_HZ = 200.0
SHIFT_SHOCK_TIMES_S = (60.0, 95.0, 130.0, 170.0, 400.0, 430.0, 465.0, 500.0)


def synthetic_shift(duration_s=600.0, amp=15.0, seed=4, fs=SHIFT_FS_HZ,
                    shock_times=SHIFT_SHOCK_TIMES_S):
    """0.3 m/s^2 band-limited (1-20 Hz) background on x, y, z plus 100 ms half-sine jolts
    of ``amp`` [m/s^2] on z at ``shock_times`` [s]."""
    from scipy.signal import butter, sosfilt

    rng = np.random.default_rng(seed)
    n = int(duration_s * fs)
    noise = sosfilt(butter(2, [1.0, 20.0], btype="band", fs=fs, output="sos"),
                    rng.standard_normal((n, 3)), axis=0)
    a = 0.3 * noise / noise.std(axis=0)
    t = np.arange(n) / fs
    for t0 in shock_times:
        m = (t >= t0) & (t < t0 + 0.1)
        a[m, 2] += amp * np.sin(np.pi * (t[m] - t0) / 0.1)
    return a


@pytest.fixture
def shift_record():
    return synthetic_shift()
