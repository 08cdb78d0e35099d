"""The truck as a coupled body of the DEM (two-way co-simulation, issue 17.2).

:class:`TruckBody` is a :class:`~hislo.dem.coupled.CoupledMotion`: given as the motion
of the DEM's dump-body mesh, it carries the truck's linear multibody model
(:class:`~hislo.vibration.multibody.MultibodyModel`; the calibrated CAT 793D or any
truck of :func:`~hislo.vibration.parametric.truck_model_for`) through the dumping under
the contact force and torque of the rock on the body, and moves the mesh with the load
body's rigid motion (three translations, three small rotations).

Frames. The DEM works in truck-body axes (x forward, y left, z up, origin on the body
centreline at mid floor length at floor height, :mod:`hislo.dumping.geometry`); the
model's axes are parallel to them and the body-axes origin sits at
``model.load_origin_m``. A point p of the mesh (body axes) is the model point
``load_origin_m + p``.

Scheme (serial staggered, Lommen et al. 2018). State x = (q, q̇) of
M q̈ + C q̇ + K q = T_Pᵀ F + S_θᵀ τ, loaded by the wrench w = (F, τ) at the mesh's
reference point P (T_P: displacement of P, S_θ: rotations of the load body);
ẋ = A x + B w.

1. Predict: over the coupling interval [t_n, t_n + h] the mesh follows the path of the
   wrench held at w_n (zero-order hold), x(t_n + τ) = e^{Aτ} x_n + Γ₀(τ) w_n, evaluated
   at every DEM step (pose and wall velocity), Γ₀(τ) = ∫₀^τ e^{A(τ−s)} B ds.
2. The DEM advances h / dt steps with the mesh on that path and returns w_{n+1}.
3. Correct: the truck's state is advanced exactly for a wrench linear between w_n and
   w_{n+1} (first-order hold), x_{n+1} = e^{Ah} x_n + (Γ₀(h) − Γ₁(h)) w_n + Γ₁(h) w_{n+1},
   Γ₁(h) = ∫₀^h e^{A(h−s)} B s/h ds (one augmented matrix exponential, Van Loan 1978).

The mesh's path within an interval is first order in h, the truck's state second
order; the step from the predicted to the corrected pose at t_n + h is O(h² Δw / M).
A test halves h and checks the seat r.m.s.

Stability rule (:func:`coupling_interval_s`). Held over h, the contact force acts on the
body like an explicit step of the contact stiffness k_c against the body's apparent
mass M_a at P (vertical): stable for ω_c h < 2 with ω_c = √(k_c/M_a); the truck's own
modes are integrated exactly, and resolved by the load sampling for ω_max h ≤ 0.25
(ω_max: the model's highest undamped natural frequency). The rule takes

    h = min(0.2 / ω_c, 0.25 / ω_max),

rounded down to a whole number of DEM steps (at least one). With the CAT 793D
(M_a = 26.9 t, ω_max = 2π · 53.1 Hz) and a floor covered by 1000 contacts of
5e7 N/m, h = min(1.5e-4, 7.5e-4) s.

The accelerations at the output points (seat, lumbar, cervical ...) are recorded at
every coupling step, y = C_y x + D_y w (:meth:`TruckBody.response`).

Cost. The exchange happens every interval, often every DEM step: the corrected step,
the recorded outputs and the pose rows of the next interval's steps are one compiled
call (:mod:`hislo.vibration.coupled_kernels`), :meth:`TruckBody.poses` reads those rows.
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

from hislo.dem.backends import layout as L
from hislo.dem.coupled import CoupledMotion
from hislo.errors import InputError

DEFAULT_POINTS = ("seat", "lumbar", "cervical")

# the pose row's fields in memory order, as coupled_kernels.path_rows writes them
_POSE_ORDER = (L.POSE_R, L.POSE_T, L.POSE_OMEGA, L.POSE_C, L.POSE_VC, L.N_POSE)
if _POSE_ORDER != (0, 9, 12, 15, 18, 21):  # pragma: no cover - a layout change
    raise RuntimeError("coupled_kernels.path_rows writes the pose fields in the old order")


def highest_frequency_rad_s(model) -> float:
    """ω_max: the highest undamped natural frequency of K φ = ω² M φ [rad/s]."""
    from scipy.linalg import eigh

    w2 = eigh(model.stiffness_matrix(), model.mass_matrix(), eigvals_only=True)
    return float(math.sqrt(max(w2.max(), 0.0)))


def apparent_mass_kg(model, point_body_axes_m=(0.0, 0.0, 0.0)) -> float:
    """M_a = 1 / (T M⁻¹ Tᵀ)_zz: the mass a vertical force at the point moves at first [kg]."""
    T = model.point_matrix(model.load_body, np.asarray(model.load_origin_m)
                           + np.asarray(point_body_axes_m, float))
    return float(1.0 / (T @ np.linalg.solve(model.mass_matrix(), T.T))[2, 2])


def coupling_interval_s(model, dt_s: float, contact_stiffness_N_m: float,
                        point_body_axes_m=(0.0, 0.0, 0.0)) -> float:
    """The coupling interval h [s] of the stability rule (module docstring).

    Parameters
    ----------
    model : MultibodyModel
    dt_s : float
        DEM time step [s]; h is a whole number of steps, at least one.
    contact_stiffness_N_m : float
        k_c: the summed normal stiffness of the rock's contacts on the body [N/m] (an
        upper estimate: the contacts of one layer of rock covering the floor).
    point_body_axes_m : 3 floats
        The mesh's reference point (body axes) [m].
    """
    if not (dt_s > 0 and contact_stiffness_N_m > 0):
        raise InputError("coupling_interval_s", (dt_s, contact_stiffness_N_m),
                         "dt_s > 0 and contact_stiffness_N_m > 0")
    omega_c = math.sqrt(contact_stiffness_N_m / apparent_mass_kg(model, point_body_axes_m))
    h = min(0.2 / omega_c, 0.25 / highest_frequency_rad_s(model))
    return max(1, int(math.floor(h / dt_s * (1 + 1e-12)))) * dt_s


def _one_blas_thread():
    """A context with BLAS on one thread (threadpoolctl; nothing without it)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a declared dependency
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _transition(A: np.ndarray, B: np.ndarray, tau: float):
    """(e^{Aτ}, Γ₀ = ∫₀^τ e^{A(τ−s)} B ds, Γ₁ = ∫₀^τ e^{A(τ−s)} B s/τ ds) from one
    exponential of [[A, B, 0], [0, 0, I/τ], [0, 0, 0]] τ (Van Loan 1978)."""
    from scipy.linalg import expm

    n, m = A.shape[0], B.shape[1]
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = A
    big[:n, n:n + m] = B
    big[n:n + m, n + m:] = np.eye(m) / tau
    E = expm(big * tau)
    return E[:n, :n], E[:n, n:n + m], E[:n, n + m:]


class TruckBody(CoupledMotion):
    """A DEM mesh carried by the truck's multibody model (see the module docstring).

    Parameters
    ----------
    model : MultibodyModel
        The truck (``truck_model_for(truck)[0]``, or ``load_model("cat-793d")``).
    coupling_dt_s : float, optional
        Coupling interval h [s] (rounded down to whole DEM steps). None: the stability
        rule :func:`coupling_interval_s` with ``contact_stiffness_N_m``.
    contact_stiffness_N_m : float, optional
        k_c for the rule [N/m] (needed when ``coupling_dt_s`` is None).
    points : sequence of str
        Output points whose accelerations are recorded.
    """

    def __init__(self, model, coupling_dt_s: float | None = None,
                 contact_stiffness_N_m: float | None = None, points=DEFAULT_POINTS):
        if coupling_dt_s is None and not (contact_stiffness_N_m or 0) > 0:
            raise InputError("TruckBody", "coupling_dt_s=None",
                             "a coupling_dt_s [s] or a contact_stiffness_N_m > 0 for the rule")
        if coupling_dt_s is not None and not coupling_dt_s > 0:
            raise InputError("TruckBody.coupling_dt_s", coupling_dt_s, "> 0 s")
        self.model = model
        self.points = tuple(points)
        for p in self.points:
            model.point(p)
        self.coupling_dt_s = coupling_dt_s
        self.contact_stiffness_N_m = contact_stiffness_N_m
        self.model_note: dict = {}
        self._n = 0          # DEM steps per interval
        self._dt = 0.0
        self._t = 0.0
        self._x = np.zeros(2 * model.n_dof)
        self._Q = np.zeros(6)  # the wrench (F [N], tau [N m]) at the interval's start
        self._ref = np.zeros(3)
        self._mats = None
        self._rows = None  # pose rows of the current interval's steps 0..n (cached)
        self._rec_t: list[float] = []
        self._rec_y: list[np.ndarray] = []

    # ---------------------------------------------------------------- set-up
    def start(self, t_s, reference_point_m, dt_s) -> None:
        self._ref = np.asarray(reference_point_m, float).reshape(3)
        if self.coupling_dt_s is None:
            with _one_blas_thread():  # (see _matrices)
                h = coupling_interval_s(self.model, dt_s, self.contact_stiffness_N_m,
                                        self._ref)
        else:
            h = self.coupling_dt_s
        self._n = max(1, int(math.floor(h / dt_s * (1 + 1e-12))))
        self._dt = float(dt_s)
        if self._mats is None:  # a fresh body: at rest where the mesh was added
            self._x[:] = 0.0
            self._Q[:] = 0.0
        # bound again (a new system for the next pass): the state carries over, the
        # time is the new system's
        self._t = float(t_s)
        self._rows = None
        key = (self._ref.tobytes(), self._dt, self._n)
        if self._mats is None or self._mats["key"] != key:  # (the same for every pass)
            self._mats = self._matrices()

    def _matrices(self) -> dict:
        """The scheme's matrices for the bound reference point, step and interval, with
        BLAS on one thread: the exponentials of ~100 x 100 matrices took 30 times longer
        on the two threads of the 2-vCPU machine of BENCHMARKS.md (0.23 s against 8 ms),
        and their last bits then do not depend on the machine's BLAS thread count."""
        with _one_blas_thread():
            return self._matrices_now()

    def _matrices_now(self) -> dict:
        from hislo.vibration.solve import state_space

        m = self.model
        P = np.asarray(m.load_origin_m) + self._ref
        TP = m.point_matrix(m.load_body, P)
        Sr = m.selection(m.load_body)[3:]
        maps = [m.point_matrix(m.point(p).body, m.point(p).position_m) for p in self.points]
        # inputs: the wrench (F, tau) at P; generalised load Q = TP^T F + Sr^T tau
        ss = state_space(m.mass_matrix(), m.stiffness_matrix(), m.damping_matrix(),
                         np.vstack([TP, Sr]).T, maps)
        n = m.n_dof
        Cp = np.zeros((12, 2 * n))  # displacement of P, rotation, their rates
        Cp[0:3, :n], Cp[3:6, :n], Cp[6:9, n:], Cp[9:12, n:] = TP, Sr, TP, Sr
        phi1, gam1_zoh, gam1_foh = _transition(ss.A, ss.B, self._dt)
        Phi, Gam = np.eye(2 * n), np.zeros_like(ss.B)
        path_x, path_q = [Cp], [np.zeros((12, 6))]
        for _k in range(self._n):  # e^{A k dt} and its ZOH integral, step by step
            Phi, Gam = phi1 @ Phi, phi1 @ Gam + gam1_zoh
            path_x.append(Cp @ Phi)
            path_q.append(Cp @ Gam)
        Phi, Gam, Gam1 = (phi1, gam1_zoh, gam1_foh) if self._n == 1 else \
            _transition(ss.A, ss.B, self._n * self._dt)
        mats = {"Phi": Phi, "Gam0": Gam - Gam1, "Gam1": Gam1, "path_x": np.array(path_x),
                "path_q": np.array(path_q), "C_acc": ss.C_acc, "D_acc": ss.D_acc,
                "key": (self._ref.tobytes(), self._dt, self._n)}
        # the same, transposed and stacked for the compiled loops (poses, update)
        from hislo.vibration import coupled_kernels as ck

        mats.update(path_rows=ck.path_rows, advance=ck.advance)
        mats["GT"] = np.ascontiguousarray(np.hstack([Phi, mats["Gam0"], Gam1]).T)
        mats["CT"] = np.ascontiguousarray(np.hstack([ss.C_acc, ss.D_acc]).T)
        mats["PT"] = np.ascontiguousarray(
            np.concatenate([mats["path_x"], mats["path_q"]], axis=2).transpose(0, 2, 1))
        return mats

    def coupling_steps(self, dt_s: float) -> int:
        return self._n

    @property
    def interval_s(self) -> float:
        """The coupling interval h in use [s] (after :meth:`start`)."""
        return self._n * self._dt

    @property
    def reference_point_m(self) -> np.ndarray:
        """P, the mesh's reference point in body axes [m] (after :meth:`start`): the
        point the wrench's torque is taken about."""
        return self._ref.copy()

    def carry_at_rest(self, load, duration_s: float):
        """The truck carried on for ``duration_s`` [s] with ``load`` (a
        :class:`~hislo.dem.coupled.RestingLoad`) rigid on the load body: see
        :func:`hislo.vibration.carry.carry_at_rest` (returns the response recorded)."""
        from hislo.vibration.carry import carry_at_rest

        return carry_at_rest(self, load, duration_s)

    # ---------------------------------------------------------------- stepping
    def poses(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        rows = self._rows
        if rows is None:  # the path of the interval from the current state
            rows = self._rows = np.empty((self._n + 1, L.N_POSE))
            self._mats["path_rows"](self._mats["PT"], self._x, self._Q, self._ref, rows)
        if t.size == 1:  # the coupled run's call: one time
            k = min(max(round((float(t[0]) - self._t) / self._dt), 0), self._n)
            return rows[k:k + 1].copy()
        return rows[np.clip(np.rint((t - self._t) / self._dt).astype(int), 0, self._n)]

    def update(self, t_s, force_N, torque_N_m) -> None:
        mats = self._mats
        steps = int(round((float(t_s) - self._t) / self._dt))
        if steps not in (0, self._n):
            raise InputError("TruckBody.update", f"after {steps} DEM steps",
                             f"the coupling interval of {self._n} steps")
        Q = np.concatenate((force_N, torque_N_m), dtype=float)
        if Q.shape != (6,):
            raise InputError("TruckBody.update(force_N, torque_N_m)", Q.shape,
                             "3 force components [N] and 3 torque components [N m]")
        x, y = np.empty_like(self._x), np.empty(mats["CT"].shape[1])
        rows = np.empty((self._n + 1, L.N_POSE))
        mats["advance"](mats["GT"], mats["CT"], mats["PT"], self._ref, self._x, self._Q, Q,
                        steps, x, y, rows)
        self._x, self._t, self._Q, self._rows = x, float(t_s), Q, rows
        self._rec_t.append(self._t)
        self._rec_y.append(y)

    # ---------------------------------------------------------------- results
    def displacement(self) -> dict[str, np.ndarray]:
        """Current rigid motion of the load body at the reference point: ``offset_m`` (3,)
        [m] and ``rotation_rad`` (3,) [rad]."""
        y = self._mats["path_x"][0] @ self._x
        return {"offset_m": y[0:3].copy(), "rotation_rad": y[3:6].copy()}

    def response(self):
        """The accelerations at the output points recorded at every coupling step, as a
        :class:`~hislo.signals.Response` (model axes, m/s²)."""
        from hislo.signals import Response

        t = np.array(self._rec_t, float)
        y = np.array(self._rec_y, float).reshape(t.size, 3 * len(self.points))
        return Response(t, {p: y[:, 3 * i:3 * i + 3] for i, p in enumerate(self.points)},
                        self.model.name, self.model.dof_labels, None,
                        {"coupling": "two-way", "coupling_dt_s": self.interval_s})

    def state(self) -> np.ndarray:
        return np.concatenate([[self._t], self._x, self._Q])

    def set_state(self, values) -> None:
        v = np.asarray(values, float).reshape(-1)
        n = self.model.n_dof
        self._t = float(v[0])
        self._x = v[1:1 + 2 * n].copy()
        self._Q = v[1 + 2 * n:7 + 2 * n].copy()
        self._rows = None

    def __getstate__(self):
        st = self.__dict__.copy()
        st["_mats"] = st["_rows"] = None  # rebuilt by start() / poses()
        if self._rec_y:  # one array, not one pickled array per coupling step
            st["_rec_y"] = np.array(self._rec_y, float)
        return st

    def __setstate__(self, st):
        if isinstance(st.get("_rec_y"), np.ndarray):
            st = {**st, "_rec_y": list(st["_rec_y"])}
        self.__dict__.update(st)
        self._rows = None
        if self._n:
            self._mats = self._matrices()


def floor_contact_stiffness_N_m(scenario, settings) -> float:
    """k_c of the rule for a dumping run: one layer of the run's mean-size spheres
    covering the body floor, each on one rock-steel contact of the material's k_n,
    k_c = k_n L W / (2 r̄)² [N/m] (an upper estimate: the load of the first pass lands on
    a part of the floor)."""
    tr = scenario.truck
    r_lo, r_hi = settings.scaled_radii_m(scenario.material)
    d = r_lo + r_hi
    n = tr.body_inside_length_m * tr.body_inside_width_m / (d * d)
    return float(scenario.material.normal_stiffness_N_m * max(n, 1.0))


def truck_body_for(scenario, settings, calibrated: bool = True,
                   points=DEFAULT_POINTS) -> TruckBody:
    """The coupled body of a dumping run (``DumpSettings.coupling = "two-way"``): the
    scenario's truck model (:func:`~hislo.vibration.parametric.truck_model_for`), the
    interval ``settings.coupling_dt_s`` or the stability rule with
    :func:`floor_contact_stiffness_N_m`."""
    from hislo.vibration.parametric import truck_model_for

    model, info = truck_model_for(scenario.truck, calibrated=calibrated)
    body = TruckBody(model, coupling_dt_s=settings.coupling_dt_s,
                     contact_stiffness_N_m=floor_contact_stiffness_N_m(scenario, settings),
                     points=points)
    body.model_note = {"truck_model": info.model_name, "truck_model_calibrated": info.calibrated,
                       "truck_model_source": info.built_from}
    return body
