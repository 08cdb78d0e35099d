"""Nonlinear oil-pneumatic strut option (polytropic gas spring + orifice damping)."""

import numpy as np
import pytest

from hislo.errors import InputError
from hislo.signals import ForceHistory
from hislo.vibration.models import load_model
from hislo.vibration.response import truck_response
from hislo.vibration.strut import gas_force_N


def test_gas_spring_tangent_and_progressive_stiffening():
    F0, n, k = 3.25e5, 1.3, 2.0e6
    h = 1e-6
    assert (gas_force_N(h, F0, n, k) - gas_force_N(-h, F0, n, k)) / (2 * h) == pytest.approx(k, rel=1e-6)
    h0 = n * F0 / k
    # F_0 (V_0/V)^n: at half the gas column the total force is 2^n F_0
    assert gas_force_N(h0 / 2, F0, n, k) + F0 == pytest.approx(F0 * 2 ** n)
    assert gas_force_N(0.1, F0, n, k) > k * 0.1 > -gas_force_N(-0.1, F0, n, k)


def _pulse(amplitude_N, fs=1000.0, T=4.0):
    t = np.arange(0, T, 1 / fs)
    fz = amplitude_N * np.where((t > 0.2) & (t < 0.3), np.sin(np.pi * (t - 0.2) / 0.1), 0.0)
    return ForceHistory(t, np.zeros_like(t), fz, "pulse")


def test_small_loads_reproduce_the_linear_model():
    model = load_model()
    model = model.with_parameters({f"elements.{e.name}.damping_N_s_m[z]": e.damping_N_s_m[2]
                                   for e in model.elements if e.kind == "strut"})
    f = _pulse(1e3)
    lin = truck_response(f, model, mass_schedule=False).accel_m_s2["seat"]
    nl = truck_response(f, model, strut_model="nonlinear").accel_m_s2["seat"]
    # orifice term ~ c_o v|v| and gas curvature are second order at this amplitude
    assert np.max(np.abs(nl - lin)) < 0.01 * np.max(np.abs(lin))


def test_large_loads_differ_from_the_linear_model():
    model = load_model()
    f = _pulse(2e6)
    lin = truck_response(f, model, mass_schedule=False).rms_m_s2("seat")[2]
    nl = truck_response(f, model, strut_model="nonlinear").rms_m_s2("seat")[2]
    assert np.isfinite(nl) and abs(nl / lin - 1) > 0.01


def test_unknown_strut_model_is_refused():
    with pytest.raises(InputError, match="strut_model"):
        truck_response(_pulse(1e3), strut_model="magic")
