"""Compiled inner loops of :class:`~hislo.vibration.coupled.TruckBody` (numba).

A two-way run exchanges with the truck at every coupling interval, often every DEM step:
the truck's state advance, its recorded response and the mesh's pose rows over the next
interval are a few small matrix-vector products and Rodrigues rotations, which numpy
spent ~35 µs of call overhead on; here they are one compiled call.

The matrices are given transposed and stacked (rows j of ``AT`` multiply the j-th entry
of the concatenated input), so the inner loop runs over contiguous output entries and
every output is summed in the same order, j = 0, 1, ... (no reassociation: the numbers
do not depend on the CPU's vector width, nor, as BLAS's do, on the BLAS library and its
thread count). They differ from numpy's BLAS products in the last bits only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def matvec(AT, a, b, out):
    """out = A [a; b] with AT = Aᵀ ((a.size + b.size), out.size), summed in entry order."""
    m = out.size
    for i in range(m):
        out[i] = 0.0
    for j in range(a.size):
        aj = a[j]
        for i in range(m):
            out[i] += AT[j, i] * aj
    na = a.size
    for j in range(b.size):
        bj = b[j]
        for i in range(m):
            out[i] += AT[na + j, i] * bj


@njit(cache=True)
def advance(GT, CT, PT, ref, x, q0, q1, steps, x_out, y_out, rows_out):
    """The corrected step of the scheme, the recorded outputs and the next path.

    x_out = Φ x + Γ₀' q0 + Γ₁ q1 (``GT`` = [Φ | Γ₀' | Γ₁]ᵀ; x_out = x when ``steps`` is
    0, no time passed), y_out = C_y x_out + D_y q1 (``CT`` = [C_y | D_y]ᵀ) and the pose
    rows of the interval that starts, :func:`path_rows` of (x_out, q1).
    """
    if steps > 0:
        n = x.size
        for i in range(n):
            x_out[i] = 0.0
        for j in range(n):
            xj = x[j]
            for i in range(n):
                x_out[i] += GT[j, i] * xj
        for j in range(q0.size):
            qj = q0[j]
            for i in range(n):
                x_out[i] += GT[n + j, i] * qj
        nq = n + q0.size
        for j in range(q1.size):
            qj = q1[j]
            for i in range(n):
                x_out[i] += GT[nq + j, i] * qj
    else:
        x_out[:] = x
    matvec(CT, x_out, q1, y_out)
    path_rows(PT, x_out, q1, ref, rows_out)


@njit(cache=True)
def path_rows(PT, x, q, ref, out):
    """Pose rows (k + 1, 21) of the mesh (layout.POSE_*) at the steps k = 0 ... of the
    interval, from the state x at its start and the held wrench q.

    y_k = [T_P, S_θ, T_P, S_θ] applied to the state path (``PT[k]``, transposed):
    d = y[0:3] the displacement of the reference point P (``ref``), θ = y[3:6] the
    rotation vector, then their rates. R = I + sin φ K + (1 − cos φ) K² with φ = |θ|
    and K the cross-product matrix of θ/φ (Rodrigues), the translation T = P + d − R P,
    the centre P + d moving at ḋ, spinning at θ̇.
    """
    y = np.empty(12)
    for r in range(PT.shape[0]):
        matvec(PT[r], x, q, y)
        a, b, c = y[3], y[4], y[5]
        ang = math.sqrt(a * a + b * b + c * c)
        d = ang if ang > 0 else 1.0
        u0, u1, u2 = a / d, b / d, c / d
        s = math.sin(ang)
        w = 1.0 - math.cos(ang)
        row = out[r]
        row[0] = 1.0 - w * (u1 * u1 + u2 * u2)
        row[1] = -s * u2 + w * (u0 * u1)
        row[2] = s * u1 + w * (u0 * u2)
        row[3] = s * u2 + w * (u0 * u1)
        row[4] = 1.0 - w * (u0 * u0 + u2 * u2)
        row[5] = -s * u0 + w * (u1 * u2)
        row[6] = -s * u1 + w * (u0 * u2)
        row[7] = s * u0 + w * (u1 * u2)
        row[8] = 1.0 - w * (u0 * u0 + u1 * u1)
        for i in range(3):
            ci = ref[i] + y[i]
            row[9 + i] = ci - (row[3 * i] * ref[0] + row[3 * i + 1] * ref[1]
                               + row[3 * i + 2] * ref[2])
            row[12 + i] = y[9 + i]
            row[15 + i] = ci
            row[18 + i] = y[6 + i]
