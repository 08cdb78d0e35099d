"""Bodies whose motion the engine integrates: two-way coupling of a mesh (co-simulation).

A :class:`CoupledMotion` is given as the ``motion`` of :meth:`DemSystem.add_mesh
<hislo.dem.system.DemSystem.add_mesh>`. The system runs a serial staggered scheme
(Lommen, Lodewijks & Schott 2018, *Engineering Computations* 35(3), the "serial
staggered" co-simulation of DEM and multibody dynamics):

1. at the start of a coupling interval [t_n, t_n + h] the motion predicts its path
   (:meth:`CoupledMotion.poses`, pose and velocity at any time of the interval);
2. the DEM engine advances ``h / dt`` steps with the mesh on that path (the wall
   velocity enters contact damping and friction, as for a prescribed motion);
3. the contact force and torque of the particles on the mesh at t_n + h (the tracker
   load, torque about the mesh's reference point) go to :meth:`CoupledMotion.update`,
   which advances the body's own state to t_n + h.

The interval is ``coupling_steps(dt)`` DEM steps. With one step per interval
(:class:`SpringMountedBody`) the scheme is velocity Verlet for particles and body
together: positions of both are advanced with the forces of step n, the forces of
step n + 1 are evaluated at the new positions, then both velocities are finished.

The motion holds state; :meth:`CoupledMotion.state` and
:meth:`CoupledMotion.set_state` save and restore it (checkpoints, bit for bit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hislo.dem.motion import Motion, pose_rows
from hislo.errors import InputError


@dataclass(frozen=True)
class RestingLoad:
    """Rock at rest on the dump body as one rigid load (truck-body axes of the DEM).

    Attributes
    ----------
    mass_kg : float
        m [kg].
    centroid_m : (3,) array
        c, its centre of mass [m] (body axes: origin at mid floor, floor height).
    inertia_kg_m2 : (3, 3) array
        J_c, its inertia tensor about c [kg m²].
    gravity_m_s2 : 3 floats
        g, the gravity the load is at rest under [m/s²] (the DEM's).
    """

    mass_kg: float
    centroid_m: np.ndarray
    inertia_kg_m2: np.ndarray
    gravity_m_s2: tuple = (0.0, 0.0, -9.81)

    @property
    def weight_N(self) -> np.ndarray:
        """m g [N]."""
        return self.mass_kg * np.asarray(self.gravity_m_s2, float)

    @classmethod
    def of_spheres(cls, positions_m, masses_kg, radii_m,
                   gravity_m_s2=(0.0, 0.0, -9.81)) -> RestingLoad:
        """The load of solid spheres: Σm, the mass centroid, and
        J_c = Σ m_i (|r_i|² I − r_i r_iᵀ) + Σ (2/5) m_i a_i² I, r_i = x_i − c."""
        x = np.asarray(positions_m, float).reshape(-1, 3)
        m = np.asarray(masses_kg, float).reshape(-1)
        a = np.asarray(radii_m, float).reshape(-1)
        if not (x.shape[0] == m.size == a.size) or m.size == 0 or not np.all(m > 0):
            raise InputError("RestingLoad.of_spheres", (x.shape, m.size, a.size),
                             "at least one sphere: positions (n, 3), masses (n,) > 0, radii (n,)")
        mass = float(m.sum())
        c = (m[:, None] * x).sum(axis=0) / mass
        r = x - c
        r2 = np.einsum("ij,ij->i", r, r)
        J = np.eye(3) * float((m * r2).sum() + 0.4 * (m * a * a).sum()) \
            - np.einsum("i,ij,ik->jk", m, r, r)
        return cls(mass, c, J, tuple(float(g) for g in gravity_m_s2))

    def wrench_about(self, point_m) -> np.ndarray:
        """(F, τ) of the load's weight about ``point_m`` (body axes) [N, N m]: what the
        spheres at rest exert on the body."""
        F = self.weight_N
        return np.concatenate([F, np.cross(self.centroid_m - np.asarray(point_m, float), F)])


class CoupledMotion(Motion):
    """Protocol of a mesh motion driven by the contact loads (two-way coupling).

    Subclasses implement :meth:`start`, :meth:`coupling_steps`, :meth:`poses`,
    :meth:`update`, :meth:`state` and :meth:`set_state`. Forces are those the particles
    exert ON the mesh [N], torques about the mesh's reference point (it moves with the
    mesh) [N m], both in world axes.
    """

    moving = True
    coupled = True

    def start(self, t_s: float, reference_point_m: np.ndarray, dt_s: float) -> None:
        """Bind to a system at time ``t_s`` [s]: the mesh's torque reference point in its
        reference pose [m] and the DEM step [s]; the body starts where it was added."""
        raise NotImplementedError

    def coupling_steps(self, dt_s: float) -> int:
        """DEM steps per coupling interval (>= 1)."""
        raise NotImplementedError

    def update(self, t_s: float, force_N: np.ndarray, torque_N_m: np.ndarray) -> None:
        """The contact load at ``t_s`` [s] (end of the interval, or the start time for
        the initial load): advance the body's state to ``t_s``."""
        raise NotImplementedError

    def carry_at_rest(self, load: RestingLoad, duration_s: float):
        """Optional: advance the body for ``duration_s`` [s] outside the DEM with ``load``
        rigid on it (the spheres at rest on the body; no DEM time passes; afterwards
        :meth:`hislo.dem.DemSystem.carry_with_mesh` moves them with it). Returns what the
        body records over that time (its own type), or raises NotImplementedError."""
        raise NotImplementedError(f"{type(self).__name__} cannot carry a load at rest")

    def state(self) -> np.ndarray:
        """The body's state as a float array (for checkpoints)."""
        raise NotImplementedError

    def set_state(self, values: np.ndarray) -> None:
        """Restore a state written by :meth:`state`."""
        raise NotImplementedError


def _positive(name: str, value: float, allow_zero: bool = False) -> float:
    v = float(value)
    ok = v >= 0.0 if allow_zero else v > 0.0
    if not (ok and math.isfinite(v)):
        raise InputError(name, value, ">= 0" if allow_zero else "> 0")
    return v


class SpringMountedBody(CoupledMotion):
    """A mesh as a rigid mass on a linear spring and dashpot along ``axis``.

    The body translates along the unit vector e = ``axis`` only; its displacement u [m]
    from where it was added obeys

        M u'' = F_c · e − K u − C u',

    with F_c the contact force of the particles on the mesh. The body's own weight is
    balanced by the spring's preload at u = 0 (so gravity does not appear); the rock's
    weight reaches it through the contacts.

    Integration over a coupling interval h (one DEM step by default, ``coupling_steps``
    steps if given): velocity Verlet, semi-implicit in the dashpot (symplectic for
    C = 0):

        v_{n+½} = v_n + h/2 a_n,         u_{n+1} = u_n + h v_{n+½},
        v_{n+1} = (v_{n+½} + h/2 (F_{n+1} − K u_{n+1}) / M) / (1 + C h / (2 M)),
        a_{n+1} = (F_{n+1} − K u_{n+1} − C v_{n+1}) / M,

    with F_{n+1} the contact force evaluated with the mesh at u_{n+1}. Within an interval
    the mesh follows u_n + v_n τ + a_n τ²/2 and its wall velocity is v_n + a_n τ. With
    h = dt this is the velocity Verlet step of the engine applied to particles and body
    together. Stable for ω h < 2 with ω = √(K/M) (plus the contact stiffness the body
    sees); :meth:`start` refuses ω h > 0.5.

    ``stiffness_N_m``, ``damping_N_s_m`` and ``mass_kg`` are plain attributes: they may
    be changed between runs (a heavily damped mount while a bed settles, say).

    Parameters
    ----------
    mass_kg : float
        Mass M of the body [kg] (> 0).
    stiffness_N_m : float
        Spring stiffness K [N/m] (>= 0).
    damping_N_s_m : float
        Dashpot coefficient C [N s/m] (>= 0).
    axis : 3 floats
        Direction of the motion (normalised here).
    record : bool
        Keep the history (t, u, v, F·e) of every coupling step (:meth:`history`).
    coupling_steps : int
        DEM steps per coupling interval (default 1: the engine's own step).
    """

    def __init__(self, mass_kg: float, stiffness_N_m: float, damping_N_s_m: float = 0.0,
                 axis=(0.0, 0.0, 1.0), record: bool = False, coupling_steps: int = 1):
        self.mass_kg = _positive("SpringMountedBody.mass_kg", mass_kg)
        self.stiffness_N_m = _positive("SpringMountedBody.stiffness_N_m", stiffness_N_m, True)
        self.damping_N_s_m = _positive("SpringMountedBody.damping_N_s_m", damping_N_s_m, True)
        a = np.asarray(axis, float).reshape(-1)
        if a.shape != (3,) or not np.linalg.norm(a) > 0 or not np.all(np.isfinite(a)):
            raise InputError("SpringMountedBody.axis", axis, "a non-zero 3-vector")
        self.axis = a / np.linalg.norm(a)
        self.record = bool(record)
        if int(coupling_steps) != coupling_steps or coupling_steps < 1:
            raise InputError("SpringMountedBody.coupling_steps", coupling_steps, "an integer >= 1")
        self.n_steps = int(coupling_steps)
        # t [s], u [m], v [m/s], a [m/s^2], F.e [N]
        self._s = np.zeros(5)
        self._started = False
        self._hist: list[tuple[float, float, float, float]] = []

    @property
    def natural_frequency_Hz(self) -> float:
        """f = √(K/M) / 2π of the body on its mount [Hz]."""
        return math.sqrt(self.stiffness_N_m / self.mass_kg) / (2 * math.pi)

    def start(self, t_s, reference_point_m, dt_s) -> None:
        h = dt_s * self.n_steps
        if math.sqrt(self.stiffness_N_m / self.mass_kg) * h > 0.5:
            raise InputError("SpringMountedBody.stiffness_N_m", self.stiffness_N_m,
                             f"<= {(0.5 / h) ** 2 * self.mass_kg:.4g} N/m for a coupling "
                             f"interval of {h:.3g} s (omega h <= 0.5)",
                             hint="the mount's period must span >= 12 coupling intervals")
        if not self._started:
            self._s[:] = (t_s, 0.0, 0.0, 0.0, 0.0)
            self._started = True
            self._hist = []

    def coupling_steps(self, dt_s: float) -> int:
        return self.n_steps

    def set_velocity(self, velocity_m_s: float) -> None:
        """Give the body the velocity u' [m/s] along its axis now (an impulse that starts a
        free oscillation); its acceleration follows from the last contact force."""
        t0, u, _v, _a, f = self._s
        v = float(velocity_m_s)
        self._s[:] = (t0, u, v, (f - self.stiffness_N_m * u - self.damping_N_s_m * v)
                      / self.mass_kg, f)

    @property
    def displacement_m(self) -> float:
        """u: displacement along the axis from where the body was added [m]."""
        return float(self._s[1])

    @property
    def velocity_m_s(self) -> float:
        """u': velocity along the axis [m/s]."""
        return float(self._s[2])

    def poses(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        t0, u, v, a = self._s[:4]
        tau = t - t0
        d = (u + v * tau + 0.5 * a * tau * tau)[:, None] * self.axis[None]
        vel = (v + a * tau)[:, None] * self.axis[None]
        n = t.size
        return pose_rows(np.broadcast_to(np.eye(3), (n, 3, 3)), d, np.zeros((n, 3)), d, vel)

    def update(self, t_s, force_N, torque_N_m) -> None:
        f = float(np.dot(np.asarray(force_N, float), self.axis))
        t0, u, v, a = self._s[:4]
        m, k, c = self.mass_kg, self.stiffness_N_m, self.damping_N_s_m
        h = float(t_s) - t0
        if h > 0.0:
            vh = v + 0.5 * h * a
            u = u + h * vh
            v = (vh + 0.5 * h * (f - k * u) / m) / (1.0 + 0.5 * c * h / m)
        a = (f - k * u - c * v) / m
        self._s[:] = (float(t_s), u, v, a, f)
        if self.record:
            self._hist.append((float(t_s), u, v, f))

    def history(self) -> dict[str, np.ndarray]:
        """Every coupling step since the start (``record=True``): ``time_s``,
        ``displacement_m``, ``velocity_m_s``, ``force_N`` (contact force along the axis)."""
        h = np.array(self._hist, float).reshape(-1, 4)
        return {"time_s": h[:, 0], "displacement_m": h[:, 1], "velocity_m_s": h[:, 2],
                "force_N": h[:, 3]}

    def state(self) -> np.ndarray:
        return np.concatenate([self._s, [1.0 if self._started else 0.0]])

    def set_state(self, values) -> None:
        vals = np.asarray(values, float).reshape(-1)
        self._s[:] = vals[:5]
        self._started = bool(vals[5])

    def __repr__(self) -> str:
        return (f"SpringMountedBody(mass_kg={self.mass_kg:g}, stiffness_N_m="
                f"{self.stiffness_N_m:g}, damping_N_s_m={self.damping_N_s_m:g}, "
                f"axis={tuple(self.axis.tolist())})")


def is_coupled(motion) -> bool:
    """True for a :class:`CoupledMotion` (the system runs the coupling loop for it)."""
    return bool(getattr(motion, "coupled", False))
