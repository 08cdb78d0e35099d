"""NVIDIA Warp kernels of the DEM engine (imported only by :class:`.backend.WarpBackend`).

One kernel per pass of a time step, each mirroring the numba backend's pass in its order
of operations (so float64 results agree to rounding): :func:`pair_pass` (one thread per
particle over its row of the half pair list), :func:`particle_pass` (reverse pairs, planes
and de-duplicated mesh contacts with history slots, gravity, local damping, the
velocity-Verlet kick and the next kick-drift, guards), :func:`set_poses` and
:func:`move_vertices` (moving meshes), :func:`kick_drift`, :func:`chunk_walls` and
:func:`reduce_walls` (tracker loads summed in the numba backend's chunk order) and
:func:`finish_step` (step counter, interval maxima, samples). Contact law: linear
spring-dashpot with tangential history and Coulomb cap (Cundall & Strack 1979; the LAMMPS
``gran/hooke/history`` form) or Hertz–Mindlin (Di Renzo & Di Maio 2004), constant-torque
rolling resistance, as :func:`hislo.dem.backends._contact.contact_force` and
``rolling_torque``.

Warp's float literals are float32: every constant below is a ``wp.constant`` of the float
type ``REAL`` of the module: float64 here; :func:`hislo.dem.backends.warp.modules.load`
executes this file a second time as the module ``kernels_float32`` with ``REAL_NAME =
"float32"`` (``DemSettings.precision = "float32"``: every float array in float32).
"""

from __future__ import annotations

import warp as wp

from hislo.dem.backends import layout as L
from hislo.dem.backends._contact import (
    P_BETA,
    P_ESTAR,
    P_GAMMA,
    P_GAMMAT,
    P_GSTAR,
    P_KN,
    P_KT,
    P_MU,
    P_MUR,
    P_ZETA,
)

#: the float type of every float array and constant of the kernels
REAL = getattr(wp, globals().get("REAL_NAME", "float64"))
VEC3 = wp.vec3d if REAL is wp.float64 else wp.vec3f

ZERO = wp.constant(REAL(0.0))
HALF = wp.constant(REAL(0.5))
ONE = wp.constant(REAL(1.0))
TWO = wp.constant(REAL(2.0))

IKN = wp.constant(P_KN)
IKT = wp.constant(P_KT)
IZETA = wp.constant(P_ZETA)
IGAMMA = wp.constant(P_GAMMA)
IGAMMAT = wp.constant(P_GAMMAT)
IMU = wp.constant(P_MU)
IMUR = wp.constant(P_MUR)
IESTAR = wp.constant(P_ESTAR)
IGSTAR = wp.constant(P_GSTAR)
IBETA = wp.constant(P_BETA)
TWO_THIRDS = wp.constant(REAL(2.0 / 3.0))
EIGHT = wp.constant(REAL(8.0))
W_SMALL = wp.constant(REAL(1e-12))
IP_MODEL = wp.constant(L.IP_MODEL)
IP_ROLLING = wp.constant(L.IP_ROLLING)

FP_DT = wp.constant(L.FP_DT)
FP_G = wp.constant(L.FP_G)
FP_VMAX = wp.constant(L.FP_VMAX)
FP_OVERLAP = wp.constant(L.FP_OVERLAP)
FP_DOM_LO = wp.constant(L.FP_DOM_LO)
FP_DOM_HI = wp.constant(L.FP_DOM_HI)
FP_LOCAL_DAMPING = wp.constant(L.FP_LOCAL_DAMPING)
FP_MATCH = wp.constant(L.FP_MATCH)
IP_NO_TENSION = wp.constant(L.IP_NO_TENSION)
IP_MAXW = wp.constant(L.IP_MAXW)
IP_MAXC = wp.constant(L.IP_MAXC)
POSE_R = wp.constant(L.POSE_R)
POSE_T = wp.constant(L.POSE_T)
POSE_OMEGA = wp.constant(L.POSE_OMEGA)
POSE_C = wp.constant(L.POSE_C)
POSE_VC = wp.constant(L.POSE_VC)
N_POSE = wp.constant(L.N_POSE)
DEDUP_EPS = wp.constant(REAL(1e-7))
IP_RECORD_EVERY = wp.constant(L.IP_RECORD_EVERY)
IS_STEP = wp.constant(L.IS_STEP)
IS_STEPS_DONE = wp.constant(L.IS_STEPS_DONE)
IS_REC_COUNT = wp.constant(L.IS_REC_COUNT)
ERR_NAN = wp.constant(L.ERR_NAN)
ERR_SPEED = wp.constant(L.ERR_SPEED)
ERR_OVERLAP_PAIR = wp.constant(L.ERR_OVERLAP_PAIR)
ERR_OVERLAP_WALL = wp.constant(L.ERR_OVERLAP_WALL)
ERR_DOMAIN = wp.constant(L.ERR_DOMAIN)
ERR_TOO_MANY = wp.constant(L.ERR_TOO_MANY_WALL_CONTACTS)



@wp.struct
class ParticleGroup:
    """The ``particles`` group of :mod:`hislo.dem.backends.arrays` (device views)."""

    pos: wp.array2d(dtype=REAL)
    vel: wp.array2d(dtype=REAL)
    omega: wp.array2d(dtype=REAL)
    force: wp.array2d(dtype=REAL)
    torque: wp.array2d(dtype=REAL)
    radius: wp.array(dtype=REAL)
    mass: wp.array(dtype=REAL)
    inv_mass: wp.array(dtype=REAL)
    inv_inertia: wp.array(dtype=REAL)
    material: wp.array(dtype=wp.int32)
    pos_at_rebuild: wp.array2d(dtype=REAL)


@wp.struct
class PairGroup:
    """The ``pairs`` group: half list (CSR), springs, per-pair forces, reverse index."""

    row: wp.array(dtype=wp.int64)
    partner: wp.array(dtype=wp.int32)
    spring: wp.array2d(dtype=REAL)
    force: wp.array2d(dtype=REAL)
    tangential: wp.array2d(dtype=REAL)
    rolling: wp.array2d(dtype=REAL)
    rev_row: wp.array(dtype=wp.int64)
    rev_index: wp.array(dtype=wp.int64)
    overlap_flag: wp.array(dtype=wp.int64)


@wp.struct
class WallGroup:
    """Planes, the per-particle wall-contact slots and the tracker reference points."""

    point: wp.array2d(dtype=REAL)
    normal: wp.array2d(dtype=REAL)
    material: wp.array(dtype=wp.int32)
    slot: wp.array(dtype=wp.int32)
    ws_wall: wp.array2d(dtype=wp.int32)
    ws_point: wp.array3d(dtype=REAL)
    ws_spring: wp.array3d(dtype=REAL)
    ref_point: wp.array2d(dtype=REAL)


@wp.struct
class MeshGroup:
    """The ``meshes`` and ``candidates`` groups (triangles within reach of each particle)."""

    vert_ref: wp.array2d(dtype=REAL)
    vert: wp.array2d(dtype=REAL)
    vert_at_rebuild: wp.array2d(dtype=REAL)
    vert_mesh: wp.array(dtype=wp.int32)
    tri_vert: wp.array2d(dtype=wp.int32)
    tri_mesh: wp.array(dtype=wp.int32)
    tri_part: wp.array(dtype=wp.int32)
    slot: wp.array(dtype=wp.int32)
    material: wp.array(dtype=wp.int32)
    moving: wp.array(dtype=wp.int32)
    torque_ref: wp.array2d(dtype=REAL)
    pose: wp.array2d(dtype=REAL)
    cand_row: wp.array(dtype=wp.int64)
    cand_tri: wp.array(dtype=wp.int32)


@wp.struct
class ParamGroup:
    """The ``params`` group: pair table and the ``ip``/``fp`` vectors."""

    pair_table: wp.array3d(dtype=REAL)
    ints: wp.array(dtype=wp.int64)
    floats: wp.array(dtype=REAL)


@wp.struct
class WorkGroup:
    """The backend's own per-particle work space (never saved)."""

    disp2: wp.array(dtype=REAL)        # squared displacement since rebuild [m^2]
    err: wp.array2d(dtype=wp.int64)          # first guard trip: code, particle, aux
    new_wall: wp.array2d(dtype=wp.int32)     # wall slot of contact k, -1 none
    new_point: wp.array3d(dtype=REAL)  # contact point [m]
    new_spring: wp.array3d(dtype=REAL)  # tangential spring [m]
    load: wp.array3d(dtype=REAL)       # contact force F and (q - ref) x F [N, N m]
    wall_load: wp.array3d(dtype=REAL)  # per chunk and tracker slot: -(F, M) [N, N m]
    new_part: wp.array2d(dtype=wp.int32)     # part slot of contact k, -1 none
    sc_t: wp.array2d(dtype=wp.int32)         # touching triangles of particle i
    sc_key: wp.array2d(dtype=wp.int32)       # their order by distance
    sc_acc: wp.array2d(dtype=wp.int32)       # 1 kept after de-duplication
    sc_q: wp.array3d(dtype=REAL)       # closest points [m]
    vdisp2: wp.array(dtype=REAL)       # squared vertex move since rebuild [m^2]
    dmax: wp.array(dtype=REAL)         # [0]: largest disp2 of the last drift [m^2]
    vmax: wp.array(dtype=REAL)         # [0]: largest vdisp2 of this step [m^2]
    tripped: wp.array(dtype=wp.int32)        # [0]: 1 if a guard tripped this step


@wp.func
def trip(wk: WorkGroup, i: int, code: int, aux: wp.int64):
    """Record a guard trip of particle i unless one is recorded already; raise the flag
    the host reads after every step."""
    if wk.err[i, 0] == wp.int64(0):
        wk.err[i, 0] = wp.int64(code)
        wk.err[i, 1] = wp.int64(i)
        wk.err[i, 2] = aux
        wk.tripped[0] = 1


@wp.func
def running_max(acc: wp.array(dtype=REAL), v: REAL):
    """acc[0] = max(acc[0], v), the atomic only where v exceeds the value read (on a GPU
    a million threads' atomics on one address would queue; the maximum is exact in any
    order)."""
    if v > acc[0]:
        wp.atomic_max(acc, 0, v)


@wp.func
def sgn(x: REAL):
    """np.sign for a float: -1, 0 or 1 (NaN stays NaN)."""
    if x > ZERO:
        return ONE
    if x < ZERO:
        return -ONE
    return x * ZERO


@wp.func
def normal_law(P: wp.array3d(dtype=REAL), a: int, b: int, model: int,
               delta: REAL, vn: REAL, meff: REAL, reff: REAL,
               no_tension: int):
    """Normal force magnitude f_n [N] (clipped at 0 if no_tension) and the tangential
    stiffness k_t [N/m] and damping c_t [kg/s]: linear (f_n = k_n delta - c_n v_n) or
    Hertz–Mindlin (Di Renzo & Di Maio 2004), as ``_contact.contact_force``."""
    fn = ZERO
    kt = ZERO
    ct = ZERO
    if model == 0:
        kn = P[a, b, IKN]
        cn = P[a, b, IGAMMA] * meff
        if P[a, b, IZETA] != ZERO:
            cn += TWO * P[a, b, IZETA] * wp.sqrt(kn * meff)
        fn = kn * delta - cn * vn
        kt = P[a, b, IKT]
        ct = P[a, b, IGAMMAT] * meff
    else:
        sq = wp.sqrt(reff * delta)
        sn = TWO * P[a, b, IESTAR] * sq
        fn = TWO_THIRDS * sn * delta - P[a, b, IBETA] * wp.sqrt(sn * meff) * vn
        kt = EIGHT * P[a, b, IGSTAR] * sq
        ct = P[a, b, IBETA] * wp.sqrt(kt * meff)
    if no_tension != 0 and fn < ZERO:
        fn = ZERO
    return fn, kt, ct


@wp.func
def rolling_torque(mur: REAL, reff: REAL, fn: REAL, wr: VEC3):
    """Constant-torque rolling resistance on i: M_r = -mu_r R* |F_n| w_rel/|w_rel| [N m]."""
    wm = wp.sqrt(wr[0] * wr[0] + wr[1] * wr[1] + wr[2] * wr[2])
    if wm < W_SMALL or mur == ZERO:
        return VEC3(ZERO, ZERO, ZERO)
    s = -mur * reff * wp.abs(fn) / wm
    return VEC3(s * wr[0], s * wr[1], s * wr[2])


@wp.func
def contact(P: wp.array3d(dtype=REAL), a: int, b: int, mode: wp.vec3i,
            n: VEC3, delta: REAL, vr: VEC3, wsum: VEC3,
            meff: REAL, reff: REAL, h: VEC3, dt: REAL):
    """One contact with tangential history (``_contact.contact_force``); ``mode`` =
    (model, no_tension, update the spring), ``meff``/``reff`` effective mass and radius.

    ``n`` unit normal towards i, ``vr`` v_i - v_partner [m/s], ``wsum`` r_i w_i + r_j w_j
    [m/s], ``h`` the spring [m]. Returns (total force on i [N], tangential force [N],
    f_n [N], updated spring [m]); components are computed one by one in the numba
    backend's order.
    """
    nx = n[0]
    ny = n[1]
    nz = n[2]
    vn = vr[0] * nx + vr[1] * ny + vr[2] * nz
    vtx = vr[0] - vn * nx
    vty = vr[1] - vn * ny
    vtz = vr[2] - vn * nz
    vtrx = vtx + (ny * wsum[2] - nz * wsum[1])
    vtry = vty + (nz * wsum[0] - nx * wsum[2])
    vtrz = vtz + (nx * wsum[1] - ny * wsum[0])
    fn, kt, ct = normal_law(P, a, b, mode[0], delta, vn, meff, reff, mode[1])
    upd = mode[2]
    hx = h[0]
    hy = h[1]
    hz = h[2]
    if upd != 0:
        hx += vtrx * dt
        hy += vtry * dt
        hz += vtrz * dt
    shrmag2 = hx * hx + hy * hy + hz * hz
    rsht = hx * nx + hy * ny + hz * nz
    if upd != 0:
        hx -= rsht * nx
        hy -= rsht * ny
        hz -= rsht * nz
    fsx = -(kt * hx + ct * vtrx)
    fsy = -(kt * hy + ct * vtry)
    fsz = -(kt * hz + ct * vtrz)
    fsm2 = fsx * fsx + fsy * fsy + fsz * fsz
    fcrit = P[a, b, IMU] * wp.abs(fn)
    if fsm2 > fcrit * fcrit:
        if shrmag2 != ZERO and kt > ZERO:
            s = fcrit / wp.sqrt(fsm2)
            hx = s * (hx + ct * vtrx / kt) - ct * vtrx / kt
            hy = s * (hy + ct * vtry / kt) - ct * vtry / kt
            hz = s * (hz + ct * vtrz / kt) - ct * vtrz / kt
            fsx *= s
            fsy *= s
            fsz *= s
        else:
            fsx = ZERO
            fsy = ZERO
            fsz = ZERO
    f = VEC3(fn * nx + fsx, fn * ny + fsy, fn * nz + fsz)
    return f, VEC3(fsx, fsy, fsz), fn, VEC3(hx, hy, hz)


@wp.func
def cross_n(n: VEC3, s: VEC3):
    """n x s, component by component."""
    return VEC3(n[1] * s[2] - n[2] * s[1], n[2] * s[0] - n[0] * s[2],
                    n[0] * s[1] - n[1] * s[0])


@wp.kernel
def pair_pass(p: ParticleGroup, pr: PairGroup, prm: ParamGroup, upd: int):
    """Force of every listed pair (force on i, n x F_t per pair); row sums to force/torque."""
    i = wp.tid()
    dt = prm.floats[FP_DT]
    ovl = prm.floats[FP_OVERLAP]
    model = int(prm.ints[IP_MODEL])
    rolling = int(prm.ints[IP_ROLLING])
    mode = wp.vec3i(model, int(prm.ints[IP_NO_TENSION]), upd)
    flag = int(0)
    xi0 = p.pos[i, 0]
    xi1 = p.pos[i, 1]
    xi2 = p.pos[i, 2]
    ri = p.radius[i]
    mi = p.mass[i]
    sf = VEC3(ZERO, ZERO, ZERO)
    st = VEC3(ZERO, ZERO, ZERO)
    for k in range(int(pr.row[i]), int(pr.row[i + 1])):
        j = pr.partner[k]
        dx = xi0 - p.pos[j, 0]
        dy = xi1 - p.pos[j, 1]
        dz = xi2 - p.pos[j, 2]
        rj = p.radius[j]
        rsum = ri + rj
        d2 = dx * dx + dy * dy + dz * dz
        if d2 >= rsum * rsum:
            for c in range(3):
                pr.spring[k, c] = ZERO
                pr.force[k, c] = ZERO
                pr.tangential[k, c] = ZERO
                if rolling != 0:
                    pr.rolling[k, c] = ZERO
            continue
        d = wp.sqrt(d2)
        inv = ONE / d
        n = VEC3(dx * inv, dy * inv, dz * inv)
        delta = rsum - d
        if delta > ovl * wp.min(ri, rj):
            flag = k + 1
        mj = p.mass[j]
        meff = mi * mj / (mi + mj)
        vr = VEC3(p.vel[i, 0] - p.vel[j, 0], p.vel[i, 1] - p.vel[j, 1],
                      p.vel[i, 2] - p.vel[j, 2])
        ws = VEC3(ri * p.omega[i, 0] + rj * p.omega[j, 0],
                      ri * p.omega[i, 1] + rj * p.omega[j, 1],
                      ri * p.omega[i, 2] + rj * p.omega[j, 2])
        reff = ZERO  # unused by the linear law without rolling
        if model != 0 or rolling != 0:
            reff = ri * rj / rsum
        h = VEC3(pr.spring[k, 0], pr.spring[k, 1], pr.spring[k, 2])
        f, fs, fn, h = contact(prm.pair_table, p.material[i], p.material[j], mode, n,
                               delta, vr, ws, meff, reff, h, dt)
        if upd != 0:
            for c in range(3):
                pr.spring[k, c] = h[c]
        q = cross_n(n, fs)
        for c in range(3):
            pr.force[k, c] = f[c]
            pr.tangential[k, c] = q[c]
        sf = VEC3(sf[0] + f[0], sf[1] + f[1], sf[2] + f[2])
        st = VEC3(st[0] - ri * q[0], st[1] - ri * q[1], st[2] - ri * q[2])
        if rolling != 0:
            mr = rolling_torque(prm.pair_table[p.material[i], p.material[j], IMUR], reff, fn,
                                VEC3(p.omega[i, 0] - p.omega[j, 0],
                                         p.omega[i, 1] - p.omega[j, 1],
                                         p.omega[i, 2] - p.omega[j, 2]))
            for c in range(3):
                pr.rolling[k, c] = mr[c]
            st = VEC3(st[0] + mr[0], st[1] + mr[1], st[2] + mr[2])
    for c in range(3):
        p.force[i, c] = sf[c]
        p.torque[i, c] = st[c]
    pr.overlap_flag[i] = wp.int64(flag)


@wp.func
def match_slot(wl: WallGroup, i: int, maxw: int, wall: int, q: VEC3, lim2: REAL,
               used: int):
    """Previous wall-contact slot of particle i on ``wall`` nearest to q within sqrt(lim2)."""
    best = int(-1)
    bd = lim2
    for s in range(maxw):
        if wl.ws_wall[i, s] != wall or ((used >> s) & 1) != 0:
            continue
        dx = wl.ws_point[i, s, 0] - q[0]
        dy = wl.ws_point[i, s, 1] - q[1]
        dz = wl.ws_point[i, s, 2] - q[2]
        dd = dx * dx + dy * dy + dz * dz
        if dd < bd:
            bd = dd
            best = s
    return best


@wp.func
def plane_contacts(p: ParticleGroup, wl: WallGroup, prm: ParamGroup, wk: WorkGroup, i: int,
                   upd: int, f0: VEC3, t0: VEC3):
    """Forces of particle i's plane contacts added to (f0, t0); history slots of the next
    step in ``wk``; each contact's load for the trackers. Returns (force, torque, count,
    bit mask of the previous slots taken)."""
    maxw = int(prm.ints[IP_MAXW])
    ovl = prm.floats[FP_OVERLAP]
    dt = prm.floats[FP_DT]
    mode = wp.vec3i(int(prm.ints[IP_MODEL]), int(prm.ints[IP_NO_TENSION]), upd)
    rolling = int(prm.ints[IP_ROLLING])
    ri = p.radius[i]
    mi = p.mass[i]
    lm = prm.floats[FP_MATCH] * ri
    lim2 = lm * lm
    x = VEC3(p.pos[i, 0], p.pos[i, 1], p.pos[i, 2])
    v = VEC3(p.vel[i, 0], p.vel[i, 1], p.vel[i, 2])
    ws = VEC3(ri * p.omega[i, 0], ri * p.omega[i, 1], ri * p.omega[i, 2])
    fx = f0[0]
    fy = f0[1]
    fz = f0[2]
    tx = t0[0]
    ty = t0[1]
    tz = t0[2]
    nw = int(0)
    used = int(0)
    for q in range(wl.point.shape[0]):
        dd = ((x[0] - wl.point[q, 0]) * wl.normal[q, 0] + (x[1] - wl.point[q, 1])
              * wl.normal[q, 1] + (x[2] - wl.point[q, 2]) * wl.normal[q, 2])
        delta = ri - dd
        if delta <= ZERO:
            continue
        if nw >= maxw:
            trip(wk, i, ERR_TOO_MANY, wp.int64(0))
            break
        wall = wl.slot[q]
        if delta > ovl * ri:
            trip(wk, i, ERR_OVERLAP_WALL, wp.int64(wall))
        n = VEC3(wl.normal[q, 0], wl.normal[q, 1], wl.normal[q, 2])
        cp = VEC3(x[0] - dd * n[0], x[1] - dd * n[1], x[2] - dd * n[2])
        s = match_slot(wl, i, maxw, wall, cp, lim2, used)
        h = VEC3(ZERO, ZERO, ZERO)
        if s >= 0:
            used = used | (1 << s)
            h = VEC3(wl.ws_spring[i, s, 0], wl.ws_spring[i, s, 1], wl.ws_spring[i, s, 2])
        g, gs, fn, h = contact(prm.pair_table, p.material[i], wl.material[q], mode, n,
                               delta, v, ws, mi, ri, h, dt)
        fx += g[0]
        fy += g[1]
        fz += g[2]
        qt = cross_n(n, gs)
        tx -= ri * qt[0]
        ty -= ri * qt[1]
        tz -= ri * qt[2]
        if rolling != 0:
            mr = rolling_torque(prm.pair_table[p.material[i], wl.material[q], IMUR], ri, fn,
                                VEC3(p.omega[i, 0] - ZERO, p.omega[i, 1] - ZERO,
                                         p.omega[i, 2] - ZERO))
            tx += mr[0]
            ty += mr[1]
            tz += mr[2]
        store_load(wl, wk, i, nw, wall, cp, g, h)
        wk.new_part[i, nw] = -1
        nw += 1
    return VEC3(fx, fy, fz), VEC3(tx, ty, tz), nw, used


@wp.func
def closest_point_triangle(p: VEC3, a: VEC3, b: VEC3, c: VEC3):
    """Closest point of triangle abc to p (Ericson 2005, Real-Time Collision Detection,
    5.1.5; ``_contact.closest_point_triangle``, same operations)."""
    abx = b[0] - a[0]
    aby = b[1] - a[1]
    abz = b[2] - a[2]
    acx = c[0] - a[0]
    acy = c[1] - a[1]
    acz = c[2] - a[2]
    apx = p[0] - a[0]
    apy = p[1] - a[1]
    apz = p[2] - a[2]
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= ZERO and d2 <= ZERO:
        return a
    bpx = p[0] - b[0]
    bpy = p[1] - b[1]
    bpz = p[2] - b[2]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= ZERO and d4 <= d3:
        return b
    vc = d1 * d4 - d3 * d2
    if vc <= ZERO and d1 >= ZERO and d3 <= ZERO:
        t = d1 / (d1 - d3)
        return VEC3(a[0] + t * abx, a[1] + t * aby, a[2] + t * abz)
    cpx = p[0] - c[0]
    cpy = p[1] - c[1]
    cpz = p[2] - c[2]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= ZERO and d5 <= d6:
        return c
    vb = d5 * d2 - d1 * d6
    if vb <= ZERO and d2 >= ZERO and d6 <= ZERO:
        t = d2 / (d2 - d6)
        return VEC3(a[0] + t * acx, a[1] + t * acy, a[2] + t * acz)
    va = d3 * d6 - d5 * d4
    if va <= ZERO and (d4 - d3) >= ZERO and (d5 - d6) >= ZERO:
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return VEC3(b[0] + t * (c[0] - b[0]), b[1] + t * (c[1] - b[1]),
                        b[2] + t * (c[2] - b[2]))
    denom = ONE / (va + vb + vc)
    vv = vb * denom
    ww = vc * denom
    return VEC3(a[0] + abx * vv + acx * ww, a[1] + aby * vv + acy * ww,
                    a[2] + abz * vv + acz * ww)


@wp.func
def vert(me: MeshGroup, t: int, corner: int):
    q = me.tri_vert[t, corner]
    return VEC3(me.vert[q, 0], me.vert[q, 1], me.vert[q, 2])


@wp.func
def touching_triangles(me: MeshGroup, wk: WorkGroup, i: int, x: VEC3, r2: REAL,
                       maxc: int):
    """Candidate triangles of particle i closer than its radius, with their closest points
    (``numba_cpu.forces.touching_triangles``). Returns their number."""
    nc = int(0)
    for qq in range(int(me.cand_row[i]), int(me.cand_row[i + 1])):
        t = me.cand_tri[qq]
        q = closest_point_triangle(x, vert(me, t, 0), vert(me, t, 1), vert(me, t, 2))
        dx = x[0] - q[0]
        dy = x[1] - q[1]
        dz = x[2] - q[2]
        if dx * dx + dy * dy + dz * dz >= r2:
            continue
        if nc >= maxc:
            trip(wk, i, ERR_TOO_MANY, wp.int64(0))
            break
        wk.sc_t[i, nc] = t
        for c in range(3):
            wk.sc_q[i, nc, c] = q[c]
        nc += 1
    return nc


@wp.func
def dist2(wk: WorkGroup, i: int, k: int, x: VEC3):
    dx = x[0] - wk.sc_q[i, k, 0]
    dy = x[1] - wk.sc_q[i, k, 1]
    dz = x[2] - wk.sc_q[i, k, 2]
    return dx * dx + dy * dy + dz * dz


@wp.func
def dedup_mesh_contacts(me: MeshGroup, wk: WorkGroup, i: int, nc: int, x: VEC3,
                        eps: REAL):
    """Keep the contacts not shadowed by a closer accepted one of the same mesh (closest
    first; ``numba_cpu.forces._dedup_mesh_contacts``): no double count at shared edges."""
    for q in range(nc):
        wk.sc_key[i, q] = q
    for q in range(1, nc):
        k = wk.sc_key[i, q]
        dk = dist2(wk, i, k, x)
        j = q - 1
        while j >= 0:
            kj = wk.sc_key[i, j]
            if dist2(wk, i, kj, x) <= dk:
                break
            wk.sc_key[i, j + 1] = kj
            j -= 1
        wk.sc_key[i, j + 1] = k
    for q in range(nc):
        wk.sc_acc[i, q] = 0
    for oq in range(nc):
        q = wk.sc_key[i, oq]
        m = me.tri_mesh[wk.sc_t[i, q]]
        ok = int(1)
        for op in range(oq):
            p = wk.sc_key[i, op]
            if wk.sc_acc[i, p] == 0 or me.tri_mesh[wk.sc_t[i, p]] != m:
                continue
            nx = x[0] - wk.sc_q[i, p, 0]
            ny = x[1] - wk.sc_q[i, p, 1]
            nz = x[2] - wk.sc_q[i, p, 2]
            nn = wp.sqrt(nx * nx + ny * ny + nz * nz)
            side = ((wk.sc_q[i, q, 0] - wk.sc_q[i, p, 0]) * nx
                    + (wk.sc_q[i, q, 1] - wk.sc_q[i, p, 1]) * ny
                    + (wk.sc_q[i, q, 2] - wk.sc_q[i, p, 2]) * nz)
            if side <= eps * nn:
                ok = 0
                break
        if ok != 0:
            wk.sc_acc[i, q] = 1


@wp.func
def face_normal(me: MeshGroup, t: int):
    """Unit normal of triangle t (for a centre lying on the triangle)."""
    a = vert(me, t, 0)
    b = vert(me, t, 1)
    e = vert(me, t, 2)
    e1x = b[0] - a[0]
    e1y = b[1] - a[1]
    e1z = b[2] - a[2]
    e2x = e[0] - a[0]
    e2y = e[1] - a[1]
    e2z = e[2] - a[2]
    nx = e1y * e2z - e1z * e2y
    ny = e1z * e2x - e1x * e2z
    nz = e1x * e2y - e1y * e2x
    nn = wp.sqrt(nx * nx + ny * ny + nz * nz)
    return VEC3(nx / nn, ny / nn, nz / nn)


@wp.func
def store_load(wl: WallGroup, wk: WorkGroup, i: int, k: int, wall: int, cp: VEC3,
               g: VEC3, h: VEC3):
    """Contact k of particle i: its slot, point, spring and load (F, (q - ref) x F)."""
    wk.new_wall[i, k] = wall
    rx = cp[0] - wl.ref_point[wall, 0]
    ry = cp[1] - wl.ref_point[wall, 1]
    rz = cp[2] - wl.ref_point[wall, 2]
    for c in range(3):
        wk.new_point[i, k, c] = cp[c]
        wk.new_spring[i, k, c] = h[c]
        wk.load[i, k, c] = g[c]
    wk.load[i, k, 3] = ry * g[2] - rz * g[1]
    wk.load[i, k, 4] = rz * g[0] - rx * g[2]
    wk.load[i, k, 5] = rx * g[1] - ry * g[0]


@wp.func
def mesh_contacts(p: ParticleGroup, me: MeshGroup, wl: WallGroup, prm: ParamGroup,
                  wk: WorkGroup, i: int, upd: int, nc: int, nw0: int, used0: int,
                  f0: VEC3, t0: VEC3):
    """Forces of the kept mesh contacts of particle i added to (f0, t0), after its
    ``nw0`` plane contacts (``numba_cpu.forces.mesh_contacts`` and ``wall_forces``).
    Returns (force, torque, contact count)."""
    maxw = int(prm.ints[IP_MAXW])
    ovl = prm.floats[FP_OVERLAP]
    dt = prm.floats[FP_DT]
    mode = wp.vec3i(int(prm.ints[IP_MODEL]), int(prm.ints[IP_NO_TENSION]), upd)
    rolling = int(prm.ints[IP_ROLLING])
    ri = p.radius[i]
    mi = p.mass[i]
    lm = prm.floats[FP_MATCH] * ri
    lim2 = lm * lm
    x = VEC3(p.pos[i, 0], p.pos[i, 1], p.pos[i, 2])
    ws = VEC3(ri * p.omega[i, 0], ri * p.omega[i, 1], ri * p.omega[i, 2])
    fx = f0[0]
    fy = f0[1]
    fz = f0[2]
    tx = t0[0]
    ty = t0[1]
    tz = t0[2]
    nw = nw0
    used = used0
    if nc > 0:
        dedup_mesh_contacts(me, wk, i, nc, x, DEDUP_EPS * ri)
    for q in range(nc):
        if wk.sc_acc[i, q] == 0:
            continue
        if nw >= maxw:
            trip(wk, i, ERR_TOO_MANY, wp.int64(0))
            break
        t = wk.sc_t[i, q]
        m = me.tri_mesh[t]
        cp = VEC3(wk.sc_q[i, q, 0], wk.sc_q[i, q, 1], wk.sc_q[i, q, 2])
        dx = x[0] - cp[0]
        dy = x[1] - cp[1]
        dz = x[2] - cp[2]
        d = wp.sqrt(dx * dx + dy * dy + dz * dz)
        n = VEC3(ZERO, ZERO, ZERO)
        if d > ZERO:
            n = VEC3(dx / d, dy / d, dz / d)
        else:
            n = face_normal(me, t)
        delta = ri - d
        wall = me.slot[m]
        if delta > ovl * ri:
            trip(wk, i, ERR_OVERLAP_WALL, wp.int64(wall))
        ox = me.pose[m, POSE_OMEGA]
        oy = me.pose[m, POSE_OMEGA + 1]
        oz = me.pose[m, POSE_OMEGA + 2]
        rx = cp[0] - me.pose[m, POSE_C]
        ry = cp[1] - me.pose[m, POSE_C + 1]
        rz = cp[2] - me.pose[m, POSE_C + 2]
        vr = VEC3(p.vel[i, 0] - (me.pose[m, POSE_VC] + oy * rz - oz * ry),
                      p.vel[i, 1] - (me.pose[m, POSE_VC + 1] + oz * rx - ox * rz),
                      p.vel[i, 2] - (me.pose[m, POSE_VC + 2] + ox * ry - oy * rx))
        s = match_slot(wl, i, maxw, wall, cp, lim2, used)
        h = VEC3(ZERO, ZERO, ZERO)
        if s >= 0:
            used = used | (1 << s)
            h = VEC3(wl.ws_spring[i, s, 0], wl.ws_spring[i, s, 1], wl.ws_spring[i, s, 2])
        g, gs, fn, h = contact(prm.pair_table, p.material[i], me.material[m], mode, n,
                               delta, vr, ws, mi, ri, h, dt)
        fx += g[0]
        fy += g[1]
        fz += g[2]
        qt = cross_n(n, gs)
        tx -= ri * qt[0]
        ty -= ri * qt[1]
        tz -= ri * qt[2]
        if rolling != 0:
            mr = rolling_torque(prm.pair_table[p.material[i], me.material[m], IMUR], ri, fn,
                                VEC3(p.omega[i, 0] - ox, p.omega[i, 1] - oy,
                                         p.omega[i, 2] - oz))
            tx += mr[0]
            ty += mr[1]
            tz += mr[2]
        store_load(wl, wk, i, nw, wall, cp, g, h)
        wk.new_part[i, nw] = me.tri_part[t]
        nw += 1
    return VEC3(fx, fy, fz), VEC3(tx, ty, tz), nw


@wp.kernel
def set_poses(me: MeshGroup, poses: wp.array3d(dtype=REAL), s: int,
              ref_point: wp.array2d(dtype=REAL), slot_mesh: wp.array(dtype=wp.int32)):
    """Poses of the moving meshes at step s of the call and the torque points of their
    tracker slots (one thread; ``numba_cpu.integration.apply_poses``)."""
    for m in range(me.pose.shape[0]):
        if me.moving[m] == 0:
            continue
        for k in range(N_POSE):
            me.pose[m, k] = poses[s, m, k]
    for sl in range(ref_point.shape[0]):
        m = slot_mesh[sl]
        if m < 0:
            continue
        if me.moving[m] == 0:
            continue
        for d in range(3):
            ref_point[sl, d] = (me.pose[m, POSE_R + 3 * d] * me.torque_ref[m, 0]
                                + me.pose[m, POSE_R + 3 * d + 1] * me.torque_ref[m, 1]
                                + me.pose[m, POSE_R + 3 * d + 2] * me.torque_ref[m, 2]
                                + me.pose[m, POSE_T + d])


@wp.kernel
def move_vertices(me: MeshGroup, wk: WorkGroup):
    """Vertices of the moving meshes at their pose; squared move since the rebuild."""
    q = wp.tid()
    m = me.vert_mesh[q]
    wk.vdisp2[q] = ZERO
    if me.moving[m] == 0:
        return
    for d in range(3):
        me.vert[q, d] = (me.pose[m, POSE_R + 3 * d] * me.vert_ref[q, 0]
                         + me.pose[m, POSE_R + 3 * d + 1] * me.vert_ref[q, 1]
                         + me.pose[m, POSE_R + 3 * d + 2] * me.vert_ref[q, 2]
                         + me.pose[m, POSE_T + d])
    dx = me.vert[q, 0] - me.vert_at_rebuild[q, 0]
    dy = me.vert[q, 1] - me.vert_at_rebuild[q, 1]
    dz = me.vert[q, 2] - me.vert_at_rebuild[q, 2]
    wk.vdisp2[q] = dx * dx + dy * dy + dz * dz
    running_max(wk.vmax, wk.vdisp2[q])


@wp.func
def write_slots(wl: WallGroup, wk: WorkGroup, i: int, nw: int, maxw: int):
    """The wall-contact slots of the next step (history follows the contact point)."""
    for s in range(nw):
        wl.ws_wall[i, s] = wk.new_wall[i, s]
        for c in range(3):
            wl.ws_point[i, s, c] = wk.new_point[i, s, c]
            wl.ws_spring[i, s, c] = wk.new_spring[i, s, c]
    for s in range(nw, maxw):
        if wl.ws_wall[i, s] < 0:
            break
        wl.ws_wall[i, s] = -1


@wp.func
def damp(alpha: REAL, half: REAL, f: REAL, v: REAL, im: REAL):
    """PFC local damping of one component: F (1 - alpha sgn(F (v + dt/2 F/m)))."""
    return f * (ONE - alpha * sgn(f * (v + half * f * im)))


@wp.func
def check_state(p: ParticleGroup, prm: ParamGroup, wk: WorkGroup, i: int, sp2: REAL,
                xsum: REAL):
    """Guards after the kick: NaN, runaway speed, particle outside the domain."""
    if wk.err[i, 0] != wp.int64(0):
        return
    vmax = prm.floats[FP_VMAX]
    if wp.isnan(sp2) or wp.isnan(xsum):
        trip(wk, i, ERR_NAN, wp.int64(0))
    elif sp2 > vmax * vmax:
        trip(wk, i, ERR_SPEED, wp.int64(0))
    else:
        for k in range(3):
            if p.pos[i, k] < prm.floats[FP_DOM_LO + k] or p.pos[i, k] > prm.floats[FP_DOM_HI + k]:
                trip(wk, i, ERR_DOMAIN, wp.int64(k))
                break


@wp.kernel
def particle_pass(p: ParticleGroup, pr: PairGroup, wl: WallGroup, me: MeshGroup,
                  prm: ParamGroup, wk: WorkGroup, do_kick: int, do_next: int, upd: int):
    """Total force of particle i (own pair row, reverse pairs, planes, gravity, local
    damping), then optionally finish the step and start the next (velocity Verlet)."""
    i = wp.tid()
    wk.err[i, 0] = wp.int64(0)
    wk.err[i, 1] = wp.int64(-1)
    wk.err[i, 2] = wp.int64(0)
    wk.disp2[i] = ZERO
    ri = p.radius[i]
    fx = p.force[i, 0]
    fy = p.force[i, 1]
    fz = p.force[i, 2]
    tx = p.torque[i, 0]
    ty = p.torque[i, 1]
    tz = p.torque[i, 2]
    for kk in range(int(pr.rev_row[i]), int(pr.rev_row[i + 1])):
        k = int(pr.rev_index[kk])
        fx -= pr.force[k, 0]
        fy -= pr.force[k, 1]
        fz -= pr.force[k, 2]
        tx -= ri * pr.tangential[k, 0]
        ty -= ri * pr.tangential[k, 1]
        tz -= ri * pr.tangential[k, 2]
        if prm.ints[IP_ROLLING] != wp.int64(0):
            tx -= pr.rolling[k, 0]
            ty -= pr.rolling[k, 1]
            tz -= pr.rolling[k, 2]
    if pr.overlap_flag[i] != wp.int64(0):
        trip(wk, i, ERR_OVERLAP_PAIR, pr.overlap_flag[i] - wp.int64(1))
    f, t, nw, used = plane_contacts(p, wl, prm, wk, i, upd, VEC3(fx, fy, fz),
                                    VEC3(tx, ty, tz))
    xi = VEC3(p.pos[i, 0], p.pos[i, 1], p.pos[i, 2])
    nc = touching_triangles(me, wk, i, xi, ri * ri, int(prm.ints[IP_MAXC]))
    f, t, nw = mesh_contacts(p, me, wl, prm, wk, i, upd, nc, nw, used, f, t)
    maxw = int(prm.ints[IP_MAXW])
    for k in range(nw, maxw):
        wk.new_wall[i, k] = -1
        wk.new_part[i, k] = -1
    if upd != 0:
        write_slots(wl, wk, i, nw, maxw)
    mi = p.mass[i]
    fx = f[0] + mi * prm.floats[FP_G]
    fy = f[1] + mi * prm.floats[FP_G + 1]
    fz = f[2] + mi * prm.floats[FP_G + 2]
    tx = t[0]
    ty = t[1]
    tz = t[2]
    im = p.inv_mass[i]
    iI = p.inv_inertia[i]
    dt = prm.floats[FP_DT]
    half = HALF * dt
    alpha = prm.floats[FP_LOCAL_DAMPING]
    vi0 = p.vel[i, 0]
    vi1 = p.vel[i, 1]
    vi2 = p.vel[i, 2]
    wi0 = p.omega[i, 0]
    wi1 = p.omega[i, 1]
    wi2 = p.omega[i, 2]
    if alpha > ZERO:
        fx = damp(alpha, half, fx, vi0, im)
        fy = damp(alpha, half, fy, vi1, im)
        fz = damp(alpha, half, fz, vi2, im)
        tx = damp(alpha, half, tx, wi0, iI)
        ty = damp(alpha, half, ty, wi1, iI)
        tz = damp(alpha, half, tz, wi2, iI)
    p.force[i, 0] = fx
    p.force[i, 1] = fy
    p.force[i, 2] = fz
    p.torque[i, 0] = tx
    p.torque[i, 1] = ty
    p.torque[i, 2] = tz
    if do_kick == 0:
        return
    vi0 = vi0 + half * fx * im
    vi1 = vi1 + half * fy * im
    vi2 = vi2 + half * fz * im
    wi0 = wi0 + half * tx * iI
    wi1 = wi1 + half * ty * iI
    wi2 = wi2 + half * tz * iI
    sp2 = vi0 * vi0 + vi1 * vi1 + vi2 * vi2
    check_state(p, prm, wk, i, sp2, p.pos[i, 0] + p.pos[i, 1] + p.pos[i, 2])
    if do_next != 0:
        vi0 = vi0 + half * fx * im
        vi1 = vi1 + half * fy * im
        vi2 = vi2 + half * fz * im
        wi0 = wi0 + half * tx * iI
        wi1 = wi1 + half * ty * iI
        wi2 = wi2 + half * tz * iI
        xi0 = p.pos[i, 0] + dt * vi0
        xi1 = p.pos[i, 1] + dt * vi1
        xi2 = p.pos[i, 2] + dt * vi2
        p.pos[i, 0] = xi0
        p.pos[i, 1] = xi1
        p.pos[i, 2] = xi2
        d0 = xi0 - p.pos_at_rebuild[i, 0]
        d1 = xi1 - p.pos_at_rebuild[i, 1]
        d2 = xi2 - p.pos_at_rebuild[i, 2]
        wk.disp2[i] = d0 * d0 + d1 * d1 + d2 * d2
        running_max(wk.dmax, wk.disp2[i])
    p.vel[i, 0] = vi0
    p.vel[i, 1] = vi1
    p.vel[i, 2] = vi2
    p.omega[i, 0] = wi0
    p.omega[i, 1] = wi1
    p.omega[i, 2] = wi2


@wp.kernel
def kick_drift(p: ParticleGroup, prm: ParamGroup, wk: WorkGroup):
    """Start a step: v += dt/2 F/m, omega += dt/2 T/I, x += dt v; squared displacement."""
    i = wp.tid()
    dt = prm.floats[FP_DT]
    half = HALF * dt
    dd2 = ZERO
    for k in range(3):
        p.vel[i, k] = p.vel[i, k] + half * p.force[i, k] * p.inv_mass[i]
        p.omega[i, k] = p.omega[i, k] + half * p.torque[i, k] * p.inv_inertia[i]
        p.pos[i, k] = p.pos[i, k] + dt * p.vel[i, k]
        ddk = p.pos[i, k] - p.pos_at_rebuild[i, k]
        dd2 += ddk * ddk
    wk.disp2[i] = dd2
    running_max(wk.dmax, dd2)


@wp.kernel
def step_flags(wk: WorkGroup, out: wp.array(dtype=REAL)):
    """out = (largest squared move since the rebuild [m^2], 1 if a guard tripped): what
    the host reads after a step, in one copy."""
    out[0] = wk.dmax[0]
    out[1] = REAL(wk.tripped[0])


@wp.kernel
def chunk_walls(wk: WorkGroup):
    """Per particle chunk c, wall_load[c, s] = -(sum of its contact loads on slot s), in
    particle then contact order (the numba backend's chunk buffers; one thread a chunk)."""
    c = wp.tid()
    n = wk.disp2.shape[0]
    nchunk = wk.wall_load.shape[0]
    maxw = wk.new_wall.shape[1]
    for s in range(wk.wall_load.shape[1]):
        for k in range(6):
            wk.wall_load[c, s, k] = ZERO
    i0 = int((wp.int64(c) * wp.int64(n)) // wp.int64(nchunk))
    i1 = int((wp.int64(c + 1) * wp.int64(n)) // wp.int64(nchunk))
    for i in range(i0, i1):
        for q in range(maxw):
            s = wk.new_wall[i, q]
            if s < 0:
                break
            sp = wk.new_part[i, q]
            for k in range(6):
                wk.wall_load[c, s, k] = wk.wall_load[c, s, k] - wk.load[i, q, k]
                if sp >= 0:
                    wk.wall_load[c, sp, k] = wk.wall_load[c, sp, k] - wk.load[i, q, k]


@wp.kernel
def reduce_walls(wk: WorkGroup, wsum: wp.array2d(dtype=REAL)):
    """wsum[s, k] = sum over chunks of wall_load[c, s, k], in chunk order (one thread per
    (s, k); ``numba_cpu.trackers.reduce_walls``)."""
    t = wp.tid()
    s = t // 6
    k = t - 6 * s
    acc = ZERO
    for c in range(wk.wall_load.shape[0]):
        acc += wk.wall_load[c, s, k]
    wsum[s, k] = acc


@wp.kernel
def finish_step(wsum: wp.array2d(dtype=REAL), maxabs: wp.array2d(dtype=REAL),
                maxmag: wp.array(dtype=REAL), istat: wp.array(dtype=wp.int64),
                every: wp.int64, s_done: int, rec_step: wp.array(dtype=wp.int64),
                rec_f: wp.array3d(dtype=REAL), rec_maxabs: wp.array3d(dtype=REAL),
                rec_maxmag: wp.array2d(dtype=REAL)):
    """Step counter, interval maxima of the tracker loads and a sample every ``every``
    steps (one thread; :func:`hislo.dem.backends.numba_cpu.trackers.record`)."""
    istat[IS_STEP] = istat[IS_STEP] + wp.int64(1)
    istat[IS_STEPS_DONE] = wp.int64(s_done)
    nslot = wsum.shape[0]
    for s in range(nslot):
        mag = wp.sqrt(wsum[s, 0] * wsum[s, 0] + wsum[s, 1] * wsum[s, 1]
                      + wsum[s, 2] * wsum[s, 2])
        if mag > maxmag[s]:
            maxmag[s] = mag
        for k in range(3):
            if wp.abs(wsum[s, k]) > maxabs[s, k]:
                maxabs[s, k] = wp.abs(wsum[s, k])
    if istat[IS_STEP] % every != wp.int64(0):
        return
    r = int(istat[IS_REC_COUNT])
    if r >= rec_f.shape[0]:
        return
    for s in range(nslot):
        for k in range(6):
            rec_f[r, s, k] = wsum[s, k]
        for k in range(3):
            rec_maxabs[r, s, k] = maxabs[s, k]
            maxabs[s, k] = ZERO
        rec_maxmag[r, s] = maxmag[s]
        maxmag[s] = ZERO
    rec_step[r] = istat[IS_STEP]
    istat[IS_REC_COUNT] = wp.int64(r + 1)
