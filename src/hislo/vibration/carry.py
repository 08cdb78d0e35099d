"""The coupled truck carried on with the load at rest on it (two-way co-simulation).

A two-way pass (:mod:`hislo.vibration.coupled`, docs/cosimulation.md) ends when the rock
is at rest *on the body*: every sphere slow relative to the body's rigid motion, the
body carrying the rock's weight and inertia. The body itself may still be swinging on
its suspension and tyres. From then until the next pass's door opens (the swing of the
dipper) and after the last pass (the record's decay tail) the rock moves with the body
as one rigid load, and nothing is gained by integrating its spheres: the truck's linear
model is carried on with the load's mass, centroid and inertia added to the load body
and its weight as the load,

    (M + m T_cᵀ T_c + S_θᵀ J_c S_θ) q̈ + C q̇ + K q = T_cᵀ (0, 0, −m g),

exactly (matrix exponential of the state space, the input constant), from the state the
DEM left (q, q̇ continuous; the contact wrench's inertial part is now the load's mass).
T_c maps the generalised coordinates to the displacement of the load's centroid c, S_θ
to the load body's rotations, J_c is the load's inertia about c (the spheres' parallel-
axis sum). This is the one-way chain's mass schedule (:mod:`hislo.vibration.response`)
applied only where its assumption holds, the rock at rest on the body, with the rock's
own centroid and inertia instead of the model's payload box.

After a carry the coupled body's wrench is the load's weight about the mesh's reference
point, the wrench the spheres exert when at rest: the next DEM interval starts from it,
with the spheres moved with the body (:meth:`hislo.dem.DemSystem.carry_with_mesh`).
"""

from __future__ import annotations

import copy
import math

import numpy as np

from hislo.dem.coupled import RestingLoad
from hislo.errors import InputError


def _carried_system(body, load: RestingLoad):
    """(Φ, Γ, C_acc, D_acc, F_g) of the truck with the load rigid on its load body,
    advanced one coupling interval h of ``body`` under the constant weight F_g."""
    from hislo.vibration.coupled import _transition
    from hislo.vibration.solve import state_space

    m = body.model
    at = np.asarray(m.load_origin_m, float) + load.centroid_m
    Tc = m.point_matrix(m.load_body, at)
    Sr = m.selection(m.load_body)[3:]
    M = m.mass_matrix() + load.mass_kg * Tc.T @ Tc + Sr.T @ load.inertia_kg_m2 @ Sr
    maps = [m.point_matrix(m.point(p).body, m.point(p).position_m) for p in body.points]
    ss = state_space(M, m.stiffness_matrix(), m.damping_matrix(), Tc.T, maps)
    Phi, Gam, _ = _transition(ss.A, ss.B, body.interval_s)
    Fg = load.weight_N
    return Phi, Gam, ss.C_acc, ss.D_acc, Fg


def carry_at_rest(body, load: RestingLoad, duration_s: float):
    """Advance the coupled truck ``body`` with ``load`` at rest on it for ``duration_s``.

    Parameters
    ----------
    body : TruckBody
        The coupled body as the DEM left it (bound: :meth:`TruckBody.start` ran). Its
        state (q, q̇) is advanced in place; its time stays that of its DEM system (no
        DEM time passes) and its wrench becomes the load's weight about the mesh's
        reference point.
    load : RestingLoad
    duration_s : float
        How long [s] (>= 0), in whole coupling intervals (rounded to the nearest).

    Returns
    -------
    Response
        The accelerations at the body's output points after each interval, time from
        the carry's start (h, 2h, ...) [s]; empty for less than half an interval.
    """
    from hislo.signals import Response

    if not (math.isfinite(duration_s) and duration_s >= 0):
        raise InputError("carry_at_rest.duration_s", duration_s, ">= 0 s")
    h = body.interval_s
    n = int(round(duration_s / h))
    Phi, Gam, C_acc, D_acc, Fg = _carried_system(body, load)
    state = np.asarray(body.state(), float)
    nx = Phi.shape[0]
    x = state[1:1 + nx].copy()
    ys = np.empty((n, C_acc.shape[0]))
    gF, dF = Gam @ Fg, D_acc @ Fg
    for k in range(n):
        x = Phi @ x + gF
        ys[k] = C_acc @ x + dF
    body.set_state(np.concatenate([state[:1], x, load.wrench_about(body.reference_point_m)]))
    t = h * np.arange(1, n + 1)
    acc = {p: ys[:, 3 * i:3 * i + 3] for i, p in enumerate(body.points)}
    return Response(t, acc, body.model.name, body.model.dof_labels, None,
                    {"coupling": "two-way", "carried_at_rest": True,
                     "carried_mass_kg": load.mass_kg, "coupling_dt_s": h})


class CarriedTail:
    """The coupled truck after the DEM's last sample, carried on with the load at rest
    (a copy of the body; advanced as far as a longer record asks)."""

    def __init__(self, body, load: RestingLoad, t_end_s: float):
        self.body = copy.deepcopy(body)
        self.load = load
        self.t_end_s = float(t_end_s)  # global time of the DEM's last sample [s]
        self._t: list[np.ndarray] = []
        self._acc: dict[str, list[np.ndarray]] = {p: [] for p in body.points}
        self.carried_s = 0.0

    def extend(self, response, time_s: np.ndarray):
        """``response`` (on a grid that ``time_s`` extends) continued on ``time_s``."""
        need = float(time_s[-1]) - self.t_end_s - self.carried_s
        if need > 0:
            h = self.body.interval_s
            part = carry_at_rest(self.body, self.load, math.ceil(need / h) * h)
            self._t.append(self.t_end_s + self.carried_s + part.time_s)
            for p in self._acc:
                self._acc[p].append(part.accel_m_s2[p])
            self.carried_s += float(part.time_s[-1]) if part.time_s.size else 0.0
        tail_acc = {p: np.vstack([np.empty((0, 3)), *self._acc[p]]) for p in response.points}
        return response.continued(time_s, np.concatenate([np.empty(0), *self._t]), tail_acc,
                                  {**response.meta, "tail_carried_at_rest": True})
