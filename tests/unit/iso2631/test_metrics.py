"""ISO 2631-1 clause 6 quantities on weighted signals with closed-form values."""

import numpy as np
import pytest

from hislo.errors import InputError
from hislo.iso2631 import (
    additional_methods_needed,
    crest_factor,
    mtvv,
    rms,
    running_rms_exponential,
    running_rms_linear,
    vdv,
    vector_sum,
)

FS = 1000.0


def _sine(amp, f, duration_s, fs=FS):
    t = np.arange(int(round(duration_s * fs))) / fs
    return amp * np.sin(2 * np.pi * f * t)


def test_rms_vdv_crest_of_a_sine():
    x = _sine(2.0, 5.0, 20.0)               # 100 whole cycles
    assert rms(x) == pytest.approx(2.0 / np.sqrt(2), rel=1e-9)
    # integral of (A sin)^4 over T = 3/8 A^4 T
    assert vdv(x, FS) == pytest.approx(2.0 * (3.0 / 8.0 * 20.0) ** 0.25, rel=1e-9)
    assert crest_factor(x) == pytest.approx(np.sqrt(2), rel=1e-6)


def test_mtvv_of_a_burst():
    x = np.zeros(int(20 * FS))
    x[5000:7000] = _sine(1.0, 10.0, 2.0)    # 2 s burst, r.m.s. 1/sqrt(2)
    assert mtvv(x, FS) == pytest.approx(1 / np.sqrt(2), rel=1e-6)
    y = np.zeros(int(20 * FS))
    y[5000:5500] = _sine(1.0, 10.0, 0.5)    # 0.5 s burst inside a 1 s window
    assert mtvv(y, FS) == pytest.approx(np.sqrt(0.5) / np.sqrt(2), rel=1e-6)
    assert running_rms_linear(y, FS).shape == (y.size - 1000 + 1,)


def test_exponential_running_rms_steady_state_and_decay():
    x = np.ones(int(10 * FS))
    r = running_rms_exponential(x, FS, 1.0)
    # y[n] = (dt/tau) sum_{k<=n} alpha^k = (dt/tau) (1 - alpha^(n+1)) / (1 - alpha)
    alpha = np.exp(-1 / FS)
    for n in (999, x.size - 1):
        assert r[n] ** 2 == pytest.approx((1 / FS) * (1 - alpha ** (n + 1)) / (1 - alpha),
                                          rel=1e-9)
    # the continuous Eq. 3 value after 1 s from rest, 1 - exp(-1), within dt/(2 tau)
    assert r[999] ** 2 == pytest.approx(1 - np.exp(-1.0), rel=1e-3)
    assert mtvv(x, FS, integration="exponential") == pytest.approx(r.max())


def test_multi_axis_arrays():
    x = np.c_[_sine(1, 5, 4), _sine(2, 5, 4)]
    assert np.allclose(rms(x), [1 / np.sqrt(2), np.sqrt(2)])
    assert vdv(x, FS).shape == (2,)
    assert mtvv(x, FS).shape == (2,)


def test_additional_method_rules():
    flags = additional_methods_needed(1.0, 1.2, 1.5 * 100 ** 0.25, 5.0, 100.0)
    assert flags == {"crest_factor_above_9": False, "mtvv_ratio_above_1_5": False,
                     "vdv_ratio_above_1_75": False, "any": False}
    assert additional_methods_needed(1.0, 1.6, 1.0, 5.0, 100.0)["mtvv_ratio_above_1_5"]
    assert additional_methods_needed(1.0, 1.0, 1.8 * 100 ** 0.25, 5.0, 100.0)[
        "vdv_ratio_above_1_75"]
    assert additional_methods_needed(1.0, 1.0, 1.0, 9.5, 100.0)["any"]


def test_vector_sum_and_errors():
    assert vector_sum([0.3, 0.4, 0.5], [1.4, 1.4, 1.0]) == pytest.approx(
        np.sqrt(0.42 ** 2 + 0.56 ** 2 + 0.25))
    with pytest.raises(InputError, match="k"):
        vector_sum([1, 2, 3], [1, 1])
    with pytest.raises(InputError):
        rms(np.zeros(0))
    with pytest.raises(InputError, match="integration"):
        mtvv(np.ones(10), FS, integration="peak")
    assert crest_factor(np.zeros(10)) == 0.0
