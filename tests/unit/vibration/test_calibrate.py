"""Calibration machinery and the shipped calibrated set."""

import numpy as np
import pytest

from hislo.vibration import calibrate as C
from hislo.vibration.models import calibration_info, load_model


def _value(model, key):
    base, comp = key[:-1].split("[")
    return model.parameters()[base]["xyz".index(comp)]


def test_shipped_calibration_stays_within_its_bounds():
    model = load_model()
    prior = load_model(calibrated=False)
    info = calibration_info()
    for p in C.AOUAD_PARAMETERS:
        for k in p.keys:
            v = info["pulse_width_s"] if k.startswith("force.") else _value(model, k)
            assert p.lower <= v <= p.upper, (k, v)
    assert _value(model, "elements.seat_suspension.stiffness_N_m[z]") != \
        _value(prior, "elements.seat_suspension.stiffness_N_m[z]")
    assert info["rms_window_s"] == C.RMS_WINDOW_S and info["load"] == C.LOAD


def test_calibrate_recovers_a_known_parameter():
    """Targets made with the seat stiffness x 1.8: the fit finds it again within 1 %."""
    model = load_model()
    force = C.aouad_force(500.0)
    key = "elements.seat_suspension.stiffness_N_m[z]"
    k0 = _value(model, key)
    truth = model.with_parameters({key: 1.8 * k0})
    made = C.evaluate(truth, force, tuple(C.Target(p, "z", 1, 1.0) for p in
                                          ("seat", "lumbar", "cervical")))
    targets = tuple(C.Target(t.point, "z", 1, a) for t, a in made)
    fit = C.calibrate(model, force, targets,
                      (C.FitParameter("seat_kz", (key,), 0.3 * k0, 5 * k0),),
                      max_evaluations=30)
    assert fit.values["seat_kz"] == pytest.approx(1.8 * k0, rel=0.01)
    assert fit.cost < 1e-6
    assert np.allclose(fit.relative_errors(), 0, atol=1e-3)
