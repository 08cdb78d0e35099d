"""Prescribed rigid motions of meshes (the "families" of Chrono DEM-Engine).

A motion maps times t [s] to the pose of the mesh: x_world = R(t) x_ref + T(t), and the
velocity of any mesh point v = v_c(t) + ω(t) × (x − c(t)). :meth:`Motion.poses` returns
these as rows of 21 numbers (layout in :mod:`hislo.dem.backends.layout`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hislo.dem.backends.layout import N_POSE, POSE_C, POSE_OMEGA, POSE_R, POSE_T, POSE_VC
from hislo.errors import InputError

Law = Callable[[np.ndarray], np.ndarray] | tuple


def law_values(law, t: np.ndarray, field: str, ncomp: int) -> tuple[np.ndarray, np.ndarray]:
    """Values and time derivatives of a law (callable of t, or (t_s, values) table)."""
    if callable(law):
        val = np.asarray(law(t), dtype=float)
        h = 1e-6 * np.maximum(1.0, np.abs(t))
        rate = (np.asarray(law(t + h), float) - np.asarray(law(t - h), float)) / (2 * h)
    else:
        try:
            tt, vv = (np.asarray(a, float) for a in law)
        except (TypeError, ValueError) as exc:
            raise InputError(field, law, "a callable of t [s] or a (t_s, values) table") from exc
        if tt.ndim != 1 or tt.size < 2 or np.any(np.diff(tt) <= 0):
            raise InputError(f"{field}[0]", tt, "at least 2 strictly increasing times [s]")
        vv = vv.reshape(tt.size, -1) if ncomp > 1 else vv.reshape(tt.size)
        idx = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, tt.size - 2)
        slope = (vv[idx + 1] - vv[idx]) / (tt[idx + 1] - tt[idx]).reshape(
            (-1,) + (1,) * (vv.ndim - 1))
        inside = ((t >= tt[0]) & (t <= tt[-1])).reshape((-1,) + (1,) * (vv.ndim - 1))
        if ncomp > 1:
            val = np.stack([np.interp(t, tt, vv[:, k]) for k in range(ncomp)], axis=1)
        else:
            val = np.interp(t, tt, vv)
        rate = np.where(inside, slope, 0.0)
    shape = (t.size, ncomp) if ncomp > 1 else (t.size,)
    if val.shape != shape and val.size == 1:
        val = np.broadcast_to(val, shape).copy()
        rate = np.broadcast_to(rate, shape).copy()
    if val.shape != shape or not np.all(np.isfinite(val)):
        raise InputError(field, f"array of shape {val.shape}",
                         f"finite values of shape {shape} for {t.size} times")
    return val, rate


def rotation_matrices(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues rotation matrices (n, 3, 3) about the unit ``axis`` by ``angle`` [rad]."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s = np.sin(angle)[:, None, None]
    c = np.cos(angle)[:, None, None]
    return np.eye(3)[None] + s * k[None] + (1 - c) * (k @ k)[None]


def pose_rows(R, T, omega, c, vc) -> np.ndarray:
    """Pose rows (n, 21) of a rigid motion, the form :meth:`Motion.poses` returns.

    Parameters
    ----------
    R : (n, 3, 3)
        Rotation from the reference position.
    T : (n, 3)
        Translation after the rotation [m] (x = R x_ref + T).
    omega : (n, 3)
        Angular velocity [rad/s].
    c, vc : (n, 3)
        A point moving with the body (the centre of rotation) [m] and its velocity [m/s];
        a wall point q moves at vc + omega x (q - c).
    """
    n = R.shape[0]
    out = np.zeros((n, N_POSE))
    out[:, POSE_R:POSE_R + 9] = R.reshape(n, 9)
    out[:, POSE_T:POSE_T + 3] = T
    out[:, POSE_OMEGA:POSE_OMEGA + 3] = omega
    out[:, POSE_C:POSE_C + 3] = c
    out[:, POSE_VC:POSE_VC + 3] = vc
    return out


class Motion:
    """Base class: a rigid motion prescribed as a function of time."""

    moving = True

    def poses(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        """Pose rows (n, 21) at the times ``t`` [s]."""
        raise NotImplementedError


@dataclass(frozen=True)
class Fixed(Motion):
    """The mesh does not move."""

    moving = False

    def poses(self, t: np.ndarray) -> np.ndarray:
        n = np.size(t)
        z = np.zeros((n, 3))
        return pose_rows(np.broadcast_to(np.eye(3), (n, 3, 3)), z, z, z, z)


@dataclass(frozen=True)
class Translation(Motion):
    """Rigid translation: constant ``velocity_m_s`` or ``displacement_m`` law.

    Parameters
    ----------
    velocity_m_s : 3 floats, optional
        Constant velocity [m/s], displacement = v (t − start_s) after ``start_s``.
    displacement_m : callable or (t_s, (n,3) m) table, optional
        Displacement from the reference position as a function of time.
    start_s : float
        Time the motion starts [s].
    """

    velocity_m_s: tuple | None = None
    displacement_m: Law | None = None
    start_s: float = 0.0

    def __post_init__(self):
        if (self.velocity_m_s is None) == (self.displacement_m is None):
            raise InputError("Translation", "velocity_m_s/displacement_m",
                             "exactly one of velocity_m_s or displacement_m")

    def poses(self, t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        tau = np.maximum(t - self.start_s, 0.0)
        if self.velocity_m_s is not None:
            vel = np.asarray(self.velocity_m_s, float).reshape(1, 3)
            d = tau[:, None] * vel
            vd = np.where((t > self.start_s)[:, None], vel, 0.0)
        else:
            d, vd = law_values(self.displacement_m, tau, "Translation.displacement_m", 3)
            vd = np.where((t > self.start_s)[:, None], vd, 0.0)
        n = t.size
        R = np.broadcast_to(np.eye(3), (n, 3, 3))
        return pose_rows(R, d, np.zeros((n, 3)), d, vd)


@dataclass(frozen=True)
class Rotation(Motion):
    """Rotation about a fixed axis through ``point_m`` by a prescribed angle law.

    Parameters
    ----------
    axis : 3 floats
        Rotation axis (normalised here); the angle is positive counter-clockwise about it.
    point_m : 3 floats
        A point on the axis [m] (the hinge).
    angle_rad : callable, optional
        θ(τ) [rad] as a function of τ = t − start_s [s] (numpy array in, array out).
    angle_table : (t_s, angle_rad) arrays, optional
        Alternative: θ linear between table points (τ = t − start_s), constant outside.
    start_s : float
        Time [s] at which τ = 0; before it the mesh is at θ(0).
    """

    axis: tuple = (0.0, 1.0, 0.0)
    point_m: tuple = (0.0, 0.0, 0.0)
    angle_rad: Callable | None = None
    angle_table: tuple | None = None
    start_s: float = 0.0

    def __post_init__(self):
        if (self.angle_rad is None) == (self.angle_table is None):
            raise InputError("Rotation", "angle_rad/angle_table",
                             "exactly one of angle_rad (callable) or angle_table")
        a = np.asarray(self.axis, float)
        if a.shape != (3,) or not np.linalg.norm(a) > 0:
            raise InputError("Rotation.axis", self.axis, "a non-zero 3-vector")

    def poses(self, t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        tau = np.maximum(t - self.start_s, 0.0)
        law = self.angle_rad if self.angle_rad is not None else self.angle_table
        ang, rate = law_values(law, tau, "Rotation.angle", 1)
        rate = np.where(t > self.start_s, rate, 0.0)
        u = np.asarray(self.axis, float)
        u = u / np.linalg.norm(u)
        p = np.asarray(self.point_m, float)
        R = rotation_matrices(u, ang)
        T = p[None] - R @ p
        n = t.size
        return pose_rows(R, T, rate[:, None] * u[None], np.broadcast_to(p, (n, 3)),
                          np.zeros((n, 3)))
