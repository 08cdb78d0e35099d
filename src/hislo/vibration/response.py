"""Truck and operator response to a force history: :func:`truck_response`."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from hislo.errors import InputError
from hislo.signals import ForceHistory, Response
from hislo.vibration.multibody import GRAVITY_M_S2, MultibodyModel
from hislo.vibration.solve import ModalDiscretisation, StateSpace, modal_discretisation, \
    simulate, state_space

DEFAULT_POINTS = ("seat", "lumbar", "cervical")


@lru_cache(maxsize=32)
def _system(model: MultibodyModel, points: tuple[str, ...], payload_kg: float,
            load_point: tuple[float, float, float]) -> tuple[StateSpace, ModalDiscretisation]:
    maps = [model.point_matrix(model.point(p).body, model.point(p).position_m) for p in points]
    ss = state_space(model.mass_matrix(payload_kg), model.stiffness_matrix(),
                     model.damping_matrix(), model.load_matrix(load_point), maps)
    return ss, modal_discretisation(ss)


def _segments(force: ForceHistory, mass_schedule: bool) -> list[tuple[int, int, float]]:
    """(start index, end index inclusive, payload at rest [kg]) per pass segment."""
    t = force.time_s
    starts = [0]
    if mass_schedule:
        for p in force.passes:
            i = int(np.searchsorted(t, p.start_s))
            if 0 < i < t.size - 1 and i not in starts:
                starts.append(i)
    starts.sort()
    out = []
    for k, i0 in enumerate(starts):
        i1 = starts[k + 1] if k + 1 < len(starts) else t.size - 1
        before = max(i0 - 1, 0)                       # material at rest before the pass
        payload = max(0.0, float(force.static_N[before, 2] - force.static_N[0, 2])) / GRAVITY_M_S2
        out.append((i0, i1, payload if mass_schedule else 0.0))
    return out


def truck_response(force: ForceHistory, model: MultibodyModel | str | None = None,
                   points=DEFAULT_POINTS, sample_rate_hz: float | None = None,
                   mass_schedule: bool = True, strut_model: str = "linear",
                   load: str = "total") -> Response:
    """Accelerations at named points of the truck and operator under a force history.

    Parameters
    ----------
    force : ForceHistory
        Load of the rock on the body (static + dynamic, downward positive; applied at
        ``force.point_m`` in truck-body axes, origin at the body floor centre). The load
        relative to its first sample is applied (the truck is at rest under it at t = 0).
        A moving point (shape (n, 3)) is replaced by its load-weighted mean.
    model : MultibodyModel, str or None
        A loaded model, a shipped name / model-file path, or None for the calibrated CAT 793D.
    points : sequence of str
        Named points of the model (``seat``, ``lumbar``, ``cervical``, ``cab_floor``,
        ``chassis`` ... for the CAT 793D).
    sample_rate_hz : float, optional
        Resample the force to this rate first [Hz]; default: the force's own grid.
    mass_schedule : bool
        Add the material at rest to the body mass pass by pass: from the start of each
        pass (``force.passes``) the mass is the static load at that instant over g.
        The response is linear time-invariant within each pass and the state is carried
        across (velocities continuous).
    load : str
        ``"total"`` (static + dynamic, the physical load) or ``"dynamic"`` (the impact part
        only, as the thesis's eq. 1.1 and eq. 3.32 and the ADAMS runs of Tables 5.4-6.9 use
        it: those models have no weight term).
    strut_model : str
        ``"linear"`` or ``"nonlinear"`` (polytropic gas spring and orifice damping for the
        elements of kind ``strut``; see :mod:`hislo.vibration.strut`).

    Returns
    -------
    Response
        ``accel_m_s2[point]`` (n, 3) in model axes (x forward, y left, z up) [m/s²].
    """
    from hislo.vibration.models import load_model

    if model is None or isinstance(model, str):
        model = load_model(model or "cat-793d")
    points = tuple(points)
    for p in points:
        model.point(p)
    if sample_rate_hz is not None:
        if not np.isfinite(sample_rate_hz) or not 10 <= sample_rate_hz <= 1e6:
            raise InputError("sample_rate_hz", sample_rate_hz, "10 to 1e6 Hz")
        force = force.resample(sample_rate_hz)
    t = force.time_s
    dt = np.diff(t)
    if np.ptp(dt) > 1e-6 * dt.mean():
        force = force.resample(force.sample_rate_hz)
        t = force.time_s
    h = float(t[1] - t[0])
    pt = np.asarray(force.point_m, float)
    if pt.ndim == 2 and pt.shape == (t.size, 3):
        # a moving point (DEM): the load-weighted mean position (the network is linear
        # time-invariant; the moment of a moving point is not tracked)
        w = np.abs(force.total_N[:, 2])
        pt = (pt * w[:, None]).sum(axis=0) / w.sum() if w.sum() > 0 else pt.mean(axis=0)
    if pt.shape != (3,) or not np.all(np.isfinite(pt)):
        raise InputError("force.point_m", pt.shape, "a point of shape (3,) or (n, 3) [m]")
    if load not in ("total", "dynamic"):
        raise InputError("load", load, "'total' or 'dynamic'")
    series = force.total_N if load == "total" else force.dynamic_N
    load_vec = -(series - series[0])                   # downward-positive -> force vector
    if strut_model == "nonlinear":
        from hislo.vibration.strut import nonlinear_response

        acc = nonlinear_response(model, points, load_vec, h, tuple(pt))
        return _pack(force, acc, model, points, {"strut_model": "nonlinear"})
    if strut_model != "linear":
        raise InputError("strut_model", strut_model, "'linear' or 'nonlinear'")
    acc = np.zeros((t.size, 3 * len(points)))
    x0 = None
    segs = _segments(force, mass_schedule)
    for i0, i1, payload in segs:
        ss, md = _system(model, points, round(payload, 3), tuple(pt))
        a, _, x_end, _ = simulate(md, ss, load_vec[i0:i1 + 1], h, x0)
        acc[i0:i1 + 1] = a
        x0 = x_end
    return _pack(force, acc, model, points,
                 {"strut_model": "linear", "mass_schedule": mass_schedule, "load": load,
                  "segments": [(float(t[i0]), float(t[i1]), p) for i0, i1, p in segs]})


def _pack(force, acc, model, points, meta) -> Response:
    from hislo.provenance import Provenance, input_hash

    prov = Provenance(model=f"vibration:{model.name}",
                      inputs_hash=input_hash({"force": force.provenance.inputs_hash
                                              if force.provenance else force.model,
                                              "points": points}))
    return Response(force.time_s, {p: acc[:, 3 * i:3 * i + 3] for i, p in enumerate(points)},
                    model.name, model.dof_labels, prov,
                    {"force_model": force.model, **meta})
