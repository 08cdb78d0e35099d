"""Prescribed motion of the dipper: hoisted while it dumps, door rotating about its hinge."""

from __future__ import annotations

import numpy as np

from hislo.dem.motion import Motion, law_values, pose_rows, rotation_matrices


class DipperMotion(Motion):
    """Rigid motion of the dipper shell or door: hoisted by a lift z(t) and (door) rotated
    about the hinge by θ(t). Pose: x = R(θ)(x_ref − p) + p + (0, 0, z); velocity
    (0, 0, ż) + θ̇ a × (x − p − z e_z), with p the hinge point and a its axis.

    ``angle_table`` (τ_s, θ_rad) with τ = t − ``start_s`` (None: no rotation, the shell);
    ``lift_table`` (t_s, z_m) in system time, linear between points, constant outside.
    An instance of :class:`hislo.dem.motion.Motion` (``poses``) and picklable, so it goes
    into checkpoints.
    """

    moving = True

    def __init__(self, hinge_point_m, axis, angle_table=None, start_s: float = 0.0,
                 lift_table=None):
        self.hinge_point_m = np.asarray(hinge_point_m, float)
        self.axis = np.asarray(axis, float) / np.linalg.norm(axis)
        self.angle_table = None if angle_table is None else tuple(np.asarray(a, float)
                                                                   for a in angle_table)
        self.start_s = float(start_s)
        self.lift_table = (np.array([0.0, 1.0]), np.zeros(2)) if lift_table is None else \
            tuple(np.asarray(a, float) for a in lift_table)

    def lift_m(self, t_s: float) -> float:
        """Hoist of the dipper above its dumping position at system time ``t_s`` [m]."""
        return float(np.interp(t_s, *self.lift_table))

    def poses(self, t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        if self.angle_table is not None:
            tau = np.maximum(t - self.start_s, 0.0)
            ang, rate = law_values(self.angle_table, tau, "DipperMotion.angle", 1)
            rate = np.where(t > self.start_s, rate, 0.0)
        else:
            ang, rate = np.zeros(t.size), np.zeros(t.size)
        z, zrate = law_values(self.lift_table, t, "DipperMotion.lift", 1)
        p = self.hinge_point_m
        c = p[None] + z[:, None] * np.array([0.0, 0.0, 1.0])[None]
        R = rotation_matrices(self.axis, ang)
        T = c - R @ p
        vc = zrate[:, None] * np.array([0.0, 0.0, 1.0])[None]
        return pose_rows(R, T, rate[:, None] * self.axis[None], c, vc)
