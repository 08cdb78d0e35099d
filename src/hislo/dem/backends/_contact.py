"""Contact force laws and sphere–triangle geometry as small numba functions.

Every function here is pure and works on scalars, so it is inlined into the kernels of
:mod:`hislo.dem.backends.numba_cpu`. The pair-parameter row ``P`` holds, for a pair of
materials, the fields indexed by the ``P_*`` constants below (SI units).
"""

from __future__ import annotations

import math

from numba import njit

# fields of a pair-parameter row
P_KN = 0        # normal stiffness k_n [N/m] (linear)
P_KT = 1        # tangential stiffness k_t [N/m] (linear)
P_ZETA = 2      # normal damping ratio zeta [-] (linear): c_n = 2 zeta sqrt(k_n m_eff)
P_GAMMA = 3     # mass-proportional normal damping gamma_n [1/s] (linear): c_n = gamma_n m_eff
P_MU = 4        # Coulomb friction coefficient [-]
P_MUR = 5       # rolling friction coefficient [-]
P_ESTAR = 6     # effective Young's modulus E* [Pa] (Hertz-Mindlin)
P_GSTAR = 7     # effective shear modulus G* [Pa] (Hertz-Mindlin)
P_BETA = 8      # Hertz-Mindlin damping factor -2 sqrt(5/6) beta, beta = ln e / sqrt(ln^2 e + pi^2)
P_GAMMAT = 9    # mass-proportional tangential damping gamma_t [1/s] (linear)
N_PAIR_FIELDS = 10

MODEL_LINEAR = 0
MODEL_HERTZ_MINDLIN = 1

# closest-point features on a triangle (Ericson 2005, Real-Time Collision Detection, 5.1.5)
FEAT_FACE = 0
FEAT_EDGE_AB = 1
FEAT_EDGE_BC = 2
FEAT_EDGE_CA = 3
FEAT_VERT_A = 4
FEAT_VERT_B = 5
FEAT_VERT_C = 6


@njit(cache=True, inline="always")
def contact_force(model, no_tension, update_hist, nx, ny, nz, delta,
                  vrx, vry, vrz, wsx, wsy, wsz, meff, reff, P, h, k, dt):
    """Force on body i of one contact and the update of its tangential spring.

    Parameters
    ----------
    model : int
        ``MODEL_LINEAR`` (Cundall & Strack 1979; LAMMPS ``gran/hooke/history``) or
        ``MODEL_HERTZ_MINDLIN`` (Di Renzo & Di Maio 2004).
    nx, ny, nz : float
        Unit normal pointing from the partner (j or wall) to body i.
    delta : float
        Overlap [m] (> 0).
    vrx, vry, vrz : float
        Translational velocity of i minus that of the partner at the contact [m/s].
    wsx, wsy, wsz : float
        r_i omega_i + r_j omega_j [m/s] (wall: r_i omega_i).
    meff, reff : float
        Effective mass [kg] and radius [m] of the pair.
    P : 1-D array
        Pair-parameter row (``P_*`` fields).
    h : 2-D array
        Tangential spring displacements [m]; row ``k`` is this contact's history.
    dt : float
        Time step [s].

    Returns
    -------
    fx, fy, fz : float
        Total contact force on i [N].
    tx, ty, tz : float
        Tangential force on i [N] (torque on i is -r_i n x F_t).
    fn : float
        Normal force magnitude [N] (>= 0 when ``no_tension``).
    """
    vn = vrx * nx + vry * ny + vrz * nz
    vtx = vrx - vn * nx
    vty = vry - vn * ny
    vtz = vrz - vn * nz
    # relative tangential velocity at the contact point: v_t + n x (r_i w_i + r_j w_j)
    vtrx = vtx + (ny * wsz - nz * wsy)
    vtry = vty + (nz * wsx - nx * wsz)
    vtrz = vtz + (nx * wsy - ny * wsx)
    if model == MODEL_LINEAR:
        kn = P[P_KN]
        cn = P[P_GAMMA] * meff
        if P[P_ZETA] != 0.0:
            cn += 2.0 * P[P_ZETA] * math.sqrt(kn * meff)
        fn = kn * delta - cn * vn
        kt = P[P_KT]
        ct = P[P_GAMMAT] * meff
    else:
        sq = math.sqrt(reff * delta)
        sn = 2.0 * P[P_ESTAR] * sq
        fn = (2.0 / 3.0) * sn * delta - P[P_BETA] * math.sqrt(sn * meff) * vn
        kt = 8.0 * P[P_GSTAR] * sq
        ct = P[P_BETA] * math.sqrt(kt * meff)
    if no_tension and fn < 0.0:
        fn = 0.0
    hx = h[k, 0]
    hy = h[k, 1]
    hz = h[k, 2]
    if update_hist:
        hx += vtrx * dt
        hy += vtry * dt
        hz += vtrz * dt
    shrmag2 = hx * hx + hy * hy + hz * hz
    # rotate the spring into the current tangent plane
    rsht = hx * nx + hy * ny + hz * nz
    if update_hist:
        hx -= rsht * nx
        hy -= rsht * ny
        hz -= rsht * nz
    fsx = -(kt * hx + ct * vtrx)
    fsy = -(kt * hy + ct * vtry)
    fsz = -(kt * hz + ct * vtrz)
    fsm2 = fsx * fsx + fsy * fsy + fsz * fsz
    fcrit = P[P_MU] * abs(fn)
    if fsm2 > fcrit * fcrit:  # square roots only when sliding
        if shrmag2 != 0.0 and kt > 0.0:
            s = fcrit / math.sqrt(fsm2)
            hx = s * (hx + ct * vtrx / kt) - ct * vtrx / kt
            hy = s * (hy + ct * vtry / kt) - ct * vtry / kt
            hz = s * (hz + ct * vtrz / kt) - ct * vtrz / kt
            fsx *= s
            fsy *= s
            fsz *= s
        else:
            fsx = 0.0
            fsy = 0.0
            fsz = 0.0
    if update_hist:
        h[k, 0] = hx
        h[k, 1] = hy
        h[k, 2] = hz
    return (fn * nx + fsx, fn * ny + fsy, fn * nz + fsz, fsx, fsy, fsz, fn)


@njit(cache=True, inline="always")
def rolling_torque(mur, reff, fn, wrx, wry, wrz):
    """Constant-torque rolling resistance on i: M_r = -mu_r R* |F_n| w_rel/|w_rel| [N m]."""
    wm = math.sqrt(wrx * wrx + wry * wry + wrz * wrz)
    if wm < 1e-12 or mur == 0.0:
        return 0.0, 0.0, 0.0
    s = -mur * reff * abs(fn) / wm
    return s * wrx, s * wry, s * wrz


@njit(cache=True, inline="always")
def closest_point_triangle(px, py, pz, ax, ay, az, bx, by, bz, cx, cy, cz):
    """Closest point of triangle ABC to P and the feature it lies on (Ericson 2005, 5.1.5).

    Returns
    -------
    qx, qy, qz : float
        Closest point [m].
    feature : int
        ``FEAT_FACE``, ``FEAT_EDGE_AB/BC/CA`` or ``FEAT_VERT_A/B/C``.
    """
    abx = bx - ax
    aby = by - ay
    abz = bz - az
    acx = cx - ax
    acy = cy - ay
    acz = cz - az
    apx = px - ax
    apy = py - ay
    apz = pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az, FEAT_VERT_A
    bpx = px - bx
    bpy = py - by
    bpz = pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz, FEAT_VERT_B
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        t = d1 / (d1 - d3)
        return ax + t * abx, ay + t * aby, az + t * abz, FEAT_EDGE_AB
    cpx = px - cx
    cpy = py - cy
    cpz = pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz, FEAT_VERT_C
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        t = d2 / (d2 - d6)
        return ax + t * acx, ay + t * acy, az + t * acz, FEAT_EDGE_CA
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + t * (cx - bx), by + t * (cy - by), bz + t * (cz - bz), FEAT_EDGE_BC
    denom = 1.0 / (va + vb + vc)
    vv = vb * denom
    ww = vc * denom
    return (ax + abx * vv + acx * ww, ay + aby * vv + acy * ww, az + abz * vv + acz * ww,
            FEAT_FACE)
