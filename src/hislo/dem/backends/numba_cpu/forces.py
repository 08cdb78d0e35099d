"""Contact forces: the pair pass and the wall contacts of the particle pass.

:func:`pair_pass` evaluates one contact per listed pair. On colour blocks of the
cell-sorted particles (:func:`colour_blocks`: two parallel sweeps, no races) it adds
each force to both particles; where the particles do not split into enough blocks it
stores each pair's force in its own slot (prange over particles), sums every particle's
own row, and the particle pass (:mod:`.integration`) gathers the pairs where a particle
is the second member. The particle pass calls the wall helpers here: plane contacts,
mesh contacts (closest point on each candidate triangle, de-duplicated at shared edges
and vertices), the wall contact forces with their history slots, and the loads on the
tracked walls.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from hislo.dem.backends._contact import closest_point_triangle, contact_force, rolling_torque
from hislo.dem.backends.layout import (
    ERR_OVERLAP_WALL,
    ERR_TOO_MANY_WALL_CONTACTS,
    FP_DT,
    FP_OVERLAP,
    IP_MODEL,
    IP_NO_TENSION,
    IP_ROLLING,
    POSE_C,
    POSE_OMEGA,
    POSE_VC,
)

# Floating-point flags of the force and integration kernels: fused multiply-add
# ("contract"), reciprocal instead of division ("arcp") and sign-of-zero freedom ("nsz").
# Not "nnan"/"ninf": the guards test for NaN. Results stay deterministic and independent of
# the thread count (the flags change the compiled code, not the order of sums).
FAST_MATH = {"contract", "arcp", "nsz"}


@njit(cache=True, inline="always")
def trip(err, c, code, i, aux):
    """Record a guard trip in chunk c unless one is recorded already (code, particle, aux)."""
    if err[c, 0] == 0:
        err[c, 0] = code
        err[c, 1] = i
        err[c, 2] = aux


# --------------------------------------------------------------------------- pairs
# The pair pass adds each contact's force to both particles (scatter) when the cell-sorted
# particles split into at least MIN_BLOCKS colour blocks with none larger than this
# fraction of the particles plus pairs (colour_blocks), else it stores each pair's force
# for the particle pass to gather (the per-pair store): a fixed fraction, so the mode,
# like every sum, does not depend on the thread count.
BLOCK_LIMIT = 0.25
MIN_BLOCKS = 4


@njit(cache=True)
def colour_blocks(pr, n, blk, sweep):
    """Split the cell-sorted particles 0..n-1 into consecutive blocks ``blk[b]:blk[b+1]``
    such that every pair (i, j) of block b has j in block b or b + 1 (the half list has
    j > i). Blocks of one colour (b even, or b odd) then touch disjoint particles, so the
    pair pass can add both particles' forces in two parallel sweeps with no race and in
    an order fixed by the list alone. ``sweep[0]`` = the number of blocks, or 0 when there
    are fewer than ``MIN_BLOCKS`` or one holds more than ``BLOCK_LIMIT`` of the weight
    (particles + pairs): the per-pair store is used then.

    The chain is the shortest one: block b + 2 ends just after the farthest partner of
    blocks 0..b (a block is about one layer of cells of the sort's slowest axis).
    """
    prow = pr.row
    pnbr = pr.partner
    reach = np.empty(max(n, 1), np.int64)  # farthest partner of particles 0..i (or i)
    far = -1
    for i in range(n):
        far = max(far, i)
        for k in range(prow[i], prow[i + 1]):
            if pnbr[k] > far:
                far = pnbr[k]
        reach[i] = far
    blk[0] = 0
    nb = 0
    if n > 0:
        blk[1] = 1
        nb = 1
        while blk[nb] < n:
            nxt = max(blk[nb] + 1, reach[blk[nb] - 1] + 1)
            nb += 1
            blk[nb] = min(nxt, n)
    heavy = 0
    for b in range(nb):
        heavy = max(heavy, _block_weight(blk, prow, b))
    total = n + prow[n]
    sweep[0] = nb if (nb >= MIN_BLOCKS and heavy <= BLOCK_LIMIT * total) else 0


@njit(cache=True, inline="always")
def _block_weight(blk, prow, b):
    """Work of colour block b: its particles plus its listed pairs."""
    return (blk[b + 1] - blk[b]) + (prow[blk[b + 1]] - prow[blk[b]])


@njit(cache=True)
def _colour_groups(blk, prow, nb, colour, ng):
    """Split the blocks of one colour (b = colour, colour + 2, ...) into ``ng`` runs of
    about equal weight (particles + pairs) for the threads: ``out[g]:out[g+1]`` are the
    run's blocks counted within the colour. Any split gives the same sums."""
    m = (nb - colour + 1) // 2
    total = 0
    for q in range(m):
        total += _block_weight(blk, prow, colour + 2 * q)
    out = np.empty(ng + 1, np.int64)
    out[0] = 0
    g = 1
    acc = 0
    for q in range(m):
        acc += _block_weight(blk, prow, colour + 2 * q)
        while g < ng and acc * ng >= g * total:
            out[g] = q + 1
            g += 1
    while g <= ng:
        out[g] = m
        g += 1
    return out


def _make_pair_row(scatter: bool):
    """:func:`_pair_row` with ``scatter`` fixed when it is compiled (a closure constant:
    no branch on it in the loop). Not cached itself: both versions share one name and
    line, and each is inlined into the cached pair pass."""

    @njit(inline="always")
    def _pair_row(i, x, v, w, f, tq, rad, mass, mat, prow, pnbr, phist, pF, pT, pR, pflag,
                  ptab, k6):
        """Every listed pair (i, j) of particle i: its contact force, its spring's update, and
        the sums on i; with ``scatter`` the reaction is added to j at once (colour blocks),
        else the pair's force is stored for the particle pass to gather. ``k6`` = (model,
        no_tension, rolling, update_hist, dt, overlap limit): scalars only (the arrays
        are passed one by one: see integration.particle_pass)."""
        model, no_tension, rolling, update_hist, dt, ovl = k6
        flag = 0
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2]
        ri = rad[i]
        mi = mass[i]
        sfx = 0.0
        sfy = 0.0
        sfz = 0.0
        stx = 0.0
        sty = 0.0
        stz = 0.0
        for k in range(prow[i], prow[i + 1]):
            j = pnbr[k]
            dx = xi0 - x[j, 0]
            dy = xi1 - x[j, 1]
            dz = xi2 - x[j, 2]
            rj = rad[j]
            rsum = ri + rj
            d2 = dx * dx + dy * dy + dz * dz
            if d2 >= rsum * rsum:
                phist[k, 0] = 0.0
                phist[k, 1] = 0.0
                phist[k, 2] = 0.0
                if not scatter:
                    pF[k, 0] = 0.0
                    pF[k, 1] = 0.0
                    pF[k, 2] = 0.0
                    pT[k, 0] = 0.0
                    pT[k, 1] = 0.0
                    pT[k, 2] = 0.0
                    if rolling:
                        pR[k, 0] = 0.0
                        pR[k, 1] = 0.0
                        pR[k, 2] = 0.0
                continue
            d = math.sqrt(d2)
            inv = 1.0 / d
            nx = dx * inv
            ny = dy * inv
            nz = dz * inv
            delta = rsum - d
            if delta > ovl * min(ri, rj):
                flag = k + 1
            mj = mass[j]
            meff = mi * mj / (mi + mj)
            reff = ri * rj / rsum if (model != 0 or rolling) else 0.0  # unused by linear
            P = ptab[mat[i], mat[j]]
            fx, fy, fz, sx, sy, sz, fn = contact_force(
                model, no_tension, update_hist, nx, ny, nz, delta,
                v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2],
                ri * w[i, 0] + rj * w[j, 0], ri * w[i, 1] + rj * w[j, 1],
                ri * w[i, 2] + rj * w[j, 2], meff, reff, P, phist, k, dt)
            qx = ny * sz - nz * sy
            qy = nz * sx - nx * sz
            qz = nx * sy - ny * sx
            if scatter:
                f[j, 0] -= fx
                f[j, 1] -= fy
                f[j, 2] -= fz
                tq[j, 0] -= rj * qx
                tq[j, 1] -= rj * qy
                tq[j, 2] -= rj * qz
            else:
                pF[k, 0] = fx
                pF[k, 1] = fy
                pF[k, 2] = fz
                pT[k, 0] = qx
                pT[k, 1] = qy
                pT[k, 2] = qz
            sfx += fx
            sfy += fy
            sfz += fz
            stx -= ri * qx
            sty -= ri * qy
            stz -= ri * qz
            if rolling:
                mrx, mry, mrz = rolling_torque(P[5], reff, fn, w[i, 0] - w[j, 0],
                                               w[i, 1] - w[j, 1], w[i, 2] - w[j, 2])
                if scatter:
                    tq[j, 0] -= mrx
                    tq[j, 1] -= mry
                    tq[j, 2] -= mrz
                else:
                    pR[k, 0] = mrx
                    pR[k, 1] = mry
                    pR[k, 2] = mrz
                stx += mrx
                sty += mry
                stz += mrz
        if scatter:  # j's of earlier particles of the block (or the one before) are in already
            f[i, 0] += sfx
            f[i, 1] += sfy
            f[i, 2] += sfz
            tq[i, 0] += stx
            tq[i, 1] += sty
            tq[i, 2] += stz
        else:
            f[i, 0] = sfx
            f[i, 1] = sfy
            f[i, 2] = sfz
            tq[i, 0] = stx
            tq[i, 1] = sty
            tq[i, 2] = stz
        pflag[i] = flag

    return _pair_row


_pair_row_store = _make_pair_row(False)
_pair_row_scatter = _make_pair_row(True)


@njit(cache=True, parallel=True, fastmath=FAST_MATH)
def pair_pass(p, pr, prm, blk, sweep, update_hist):
    """Contact force of every listed pair (i, j) into ``particles.force``/``torque``.

    With colour blocks (``sweep[0] > 0``, :func:`colour_blocks`): the even blocks in
    parallel (split over the ``sweep[1]`` threads the backend runs), then the odd ones,
    each block in order, adding each pair's force to i and its reaction to j (the even block b first clears blocks b and b + 1, which only it
    writes in that sweep); the totals of the pairs are then complete. Without: each pair's
    force is stored (force on i, n x F_t, rolling torque), the sums over each particle's
    own row are written, and the particle pass adds the pairs where it is j.
    """
    x = p.pos
    v = p.vel
    w = p.omega
    f = p.force
    tq = p.torque
    rad = p.radius
    mass = p.mass
    mat = p.material
    prow = pr.row
    pnbr = pr.partner
    phist = pr.spring
    pF = pr.force
    pT = pr.tangential
    pR = pr.rolling
    pflag = pr.overlap_flag
    ptab = prm.pair_table
    ip = prm.ints
    fp = prm.floats
    n = x.shape[0]
    model = ip[IP_MODEL]
    no_tension = ip[IP_NO_TENSION] != 0
    rolling = ip[IP_ROLLING] != 0
    dt = fp[FP_DT]
    ovl = fp[FP_OVERLAP]
    k6 = (model, no_tension, rolling, update_hist, dt, ovl)
    nb = sweep[0]
    if nb == 0:
        for i in prange(n):
            _pair_row_store(i, x, v, w, f, tq, rad, mass, mat, prow, pnbr, phist, pF, pT,
                            pR, pflag, ptab, k6)
        return
    ng = max(1, min(sweep[1], (nb + 1) // 2))
    for colour in range(2):
        runs = _colour_groups(blk, prow, nb, colour, ng)
        for g in prange(ng):
            for q in range(runs[g], runs[g + 1]):
                b = colour + 2 * q
                if colour == 0:
                    for i in range(blk[b], blk[min(b + 2, nb)]):
                        f[i, 0] = 0.0
                        f[i, 1] = 0.0
                        f[i, 2] = 0.0
                        tq[i, 0] = 0.0
                        tq[i, 1] = 0.0
                        tq[i, 2] = 0.0
                for i in range(blk[b], blk[b + 1]):
                    _pair_row_scatter(i, x, v, w, f, tq, rad, mass, mat, prow, pnbr, phist,
                                      pF, pT, pR, pflag, ptab, k6)


@njit(cache=True, inline="always")
def reverse_pairs(rrow, ridx, pF, pT, pR, i, ri, rolling, fx, fy, fz, tx, ty, tz):
    """Add the pairs where particle i is the second member (reaction of the stored force)."""
    for kk in range(rrow[i], rrow[i + 1]):
        k = ridx[kk]
        fx -= pF[k, 0]
        fy -= pF[k, 1]
        fz -= pF[k, 2]
        tx -= ri * pT[k, 0]
        ty -= ri * pT[k, 1]
        tz -= ri * pT[k, 2]
        if rolling:
            tx -= pR[k, 0]
            ty -= pR[k, 1]
            tz -= pR[k, 2]
    return fx, fy, fz, tx, ty, tz


# --------------------------------------------------------------------------- walls
@njit(cache=True, inline="always")
def plane_contacts(pl_p, pl_n, pl_mat, pl_slot, wc, wci, err, c, i, x, ri, xi0, xi1, xi2,
                   maxw, ovl):
    """Contacts of particle i with the planes, written to the chunk's contact rows."""
    nw = 0
    for q in range(pl_p.shape[0]):
        dd = ((xi0 - pl_p[q, 0]) * pl_n[q, 0] + (xi1 - pl_p[q, 1]) * pl_n[q, 1]
              + (xi2 - pl_p[q, 2]) * pl_n[q, 2])
        delta = ri - dd
        if delta <= 0.0:
            continue
        if nw >= maxw:
            trip(err, c, ERR_TOO_MANY_WALL_CONTACTS, i, 0)
            break
        if delta > ovl * ri:
            trip(err, c, ERR_OVERLAP_WALL, i, pl_slot[q])
        for k in range(3):
            wc[c, nw, k] = x[i, k] - dd * pl_n[q, k]
            wc[c, nw, 3 + k] = pl_n[q, k]
            wc[c, nw, 7 + k] = 0.0
            wc[c, nw, 10 + k] = 0.0
        wc[c, nw, 6] = delta
        wci[c, nw, 0] = pl_slot[q]
        wci[c, nw, 1] = pl_mat[q]
        wci[c, nw, 2] = -1
        nw += 1
    return nw


@njit(cache=True, inline="always")
def touching_triangles(crow, ctri, vw, tri_v, sc_t, sc_feat, sc_q, err, c, i, xi0, xi1, xi2,
                       r2, maxc):
    """Candidate triangles of particle i closer than its radius: closest point, feature."""
    nc = 0
    for q in range(crow[i], crow[i + 1]):
        t = ctri[q]
        a = tri_v[t, 0]
        b = tri_v[t, 1]
        e = tri_v[t, 2]
        qx, qy, qz, feat = closest_point_triangle(
            xi0, xi1, xi2, vw[a, 0], vw[a, 1], vw[a, 2], vw[b, 0],
            vw[b, 1], vw[b, 2], vw[e, 0], vw[e, 1], vw[e, 2])
        dx = xi0 - qx
        dy = xi1 - qy
        dz = xi2 - qz
        if dx * dx + dy * dy + dz * dz >= r2:
            continue
        if nc >= maxc:
            trip(err, c, ERR_TOO_MANY_WALL_CONTACTS, i, 0)
            break
        sc_t[c, nc] = t
        sc_feat[c, nc] = feat
        sc_q[c, nc, 0] = qx
        sc_q[c, nc, 1] = qy
        sc_q[c, nc, 2] = qz
        nc += 1
    return nc


@njit(cache=True)
def _dedup_mesh_contacts(c, nc, sc_t, sc_key, sc_acc, sc_q, tri_mesh, px, py, pz, eps):
    """Keep the contacts that are not shadowed: no double counting at shared features.

    Contacts are taken closest first; a contact at point q is dropped when q lies on or
    behind (within ``eps`` m) the tangent plane of an already accepted contact of the same
    mesh (the plane through its point, normal to its contact normal). On a flat mesh this
    keeps exactly one contact whatever face, edge or vertex the closest point falls on; on
    a convex edge one; in a concave corner (floor and wall) both.
    """
    # order by distance (insertion sort; ties keep index order)
    for q in range(nc):
        sc_key[c, q] = q
    for q in range(1, nc):
        k = sc_key[c, q]
        dk = (px - sc_q[c, k, 0]) ** 2 + (py - sc_q[c, k, 1]) ** 2 + (pz - sc_q[c, k, 2]) ** 2
        j = q - 1
        while j >= 0:
            kj = sc_key[c, j]
            dj = ((px - sc_q[c, kj, 0]) ** 2 + (py - sc_q[c, kj, 1]) ** 2
                  + (pz - sc_q[c, kj, 2]) ** 2)
            if dj <= dk:
                break
            sc_key[c, j + 1] = kj
            j -= 1
        sc_key[c, j + 1] = k
    for q in range(nc):
        sc_acc[c, q] = 0
    for oq in range(nc):
        q = sc_key[c, oq]
        m = tri_mesh[sc_t[c, q]]
        ok = True
        for op in range(oq):
            p = sc_key[c, op]
            if sc_acc[c, p] == 0 or tri_mesh[sc_t[c, p]] != m:
                continue
            nx = px - sc_q[c, p, 0]
            ny = py - sc_q[c, p, 1]
            nz = pz - sc_q[c, p, 2]
            nn = math.sqrt(nx * nx + ny * ny + nz * nz)
            side = ((sc_q[c, q, 0] - sc_q[c, p, 0]) * nx + (sc_q[c, q, 1] - sc_q[c, p, 1]) * ny
                    + (sc_q[c, q, 2] - sc_q[c, p, 2]) * nz)
            if side <= eps * nn:
                ok = False
                break
        if ok:
            sc_acc[c, q] = 1


@njit(cache=True, inline="always")
def _face_normal(vw, tri_v, t):
    """Unit normal of triangle t (for a centre lying on the triangle)."""
    a = tri_v[t, 0]
    b = tri_v[t, 1]
    e = tri_v[t, 2]
    e1x = vw[b, 0] - vw[a, 0]
    e1y = vw[b, 1] - vw[a, 1]
    e1z = vw[b, 2] - vw[a, 2]
    e2x = vw[e, 0] - vw[a, 0]
    e2y = vw[e, 1] - vw[a, 1]
    e2z = vw[e, 2] - vw[a, 2]
    nx = e1y * e2z - e1z * e2y
    ny = e1z * e2x - e1x * e2z
    nz = e1x * e2y - e1y * e2x
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    nx /= nn
    ny /= nn
    nz /= nn
    return nx, ny, nz


@njit(cache=True, inline="always")
def mesh_contacts(vw, tri_v, tri_mesh, tri_part, mesh_slot, mesh_mat, mesh_pose, sc_t, sc_key,
                  sc_acc, sc_q, wc, wci, err, pt, nc, nw, maxw, ovl):
    """Append the kept (de-duplicated) mesh contacts of particle i to the contact rows
    (``pt`` = chunk, particle, radius, centre)."""
    c, i, ri, xi0, xi1, xi2 = pt
    if nc > 0:
        _dedup_mesh_contacts(c, nc, sc_t, sc_key, sc_acc, sc_q, tri_mesh, xi0, xi1, xi2,
                             1e-7 * ri)
    for q in range(nc):
        if sc_acc[c, q] == 0:
            continue
        if nw >= maxw:
            trip(err, c, ERR_TOO_MANY_WALL_CONTACTS, i, 0)
            break
        t = sc_t[c, q]
        m = tri_mesh[t]
        qx = sc_q[c, q, 0]
        qy = sc_q[c, q, 1]
        qz = sc_q[c, q, 2]
        dx = xi0 - qx
        dy = xi1 - qy
        dz = xi2 - qz
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        if d > 0.0:
            nx = dx / d
            ny = dy / d
            nz = dz / d
        else:  # centre on the triangle: use the face normal
            nx, ny, nz = _face_normal(vw, tri_v, t)
        delta = ri - d
        if delta > ovl * ri:
            trip(err, c, ERR_OVERLAP_WALL, i, mesh_slot[m])
        # velocity of the wall at the contact point: v_c + omega x (q - c)
        ox = mesh_pose[m, POSE_OMEGA]
        oy = mesh_pose[m, POSE_OMEGA + 1]
        oz = mesh_pose[m, POSE_OMEGA + 2]
        rx = qx - mesh_pose[m, POSE_C]
        ry = qy - mesh_pose[m, POSE_C + 1]
        rz = qz - mesh_pose[m, POSE_C + 2]
        wc[c, nw, 0] = qx
        wc[c, nw, 1] = qy
        wc[c, nw, 2] = qz
        wc[c, nw, 3] = nx
        wc[c, nw, 4] = ny
        wc[c, nw, 5] = nz
        wc[c, nw, 6] = delta
        wc[c, nw, 7] = mesh_pose[m, POSE_VC] + oy * rz - oz * ry
        wc[c, nw, 8] = mesh_pose[m, POSE_VC + 1] + oz * rx - ox * rz
        wc[c, nw, 9] = mesh_pose[m, POSE_VC + 2] + ox * ry - oy * rx
        wc[c, nw, 10] = ox
        wc[c, nw, 11] = oy
        wc[c, nw, 12] = oz
        wci[c, nw, 0] = mesh_slot[m]
        wci[c, nw, 1] = mesh_mat[m]
        wci[c, nw, 2] = tri_part[t]
        nw += 1
    return nw


@njit(cache=True, inline="always")
def _add_wall_load(wbuf, c, slot, ref, fx, fy, fz, qx, qy, qz):
    """Add the reaction (-F) of a contact at point q to tracker ``slot`` of chunk c."""
    wbuf[c, slot, 0] -= fx
    wbuf[c, slot, 1] -= fy
    wbuf[c, slot, 2] -= fz
    rx = qx - ref[slot, 0]
    ry = qy - ref[slot, 1]
    rz = qz - ref[slot, 2]
    wbuf[c, slot, 3] -= ry * fz - rz * fy
    wbuf[c, slot, 4] -= rz * fx - rx * fz
    wbuf[c, slot, 5] -= rx * fy - ry * fx


@njit(cache=True, inline="always")
def _match_slot(ws_wall, ws_cp, i, maxw, wall, qx, qy, qz, lim2, used):
    """Index of the previous wall-contact slot of particle i continued by this contact."""
    best = -1
    bd = lim2
    for s in range(maxw):
        if ws_wall[i, s] != wall or (used >> s) & 1:
            continue
        dx = ws_cp[i, s, 0] - qx
        dy = ws_cp[i, s, 1] - qy
        dz = ws_cp[i, s, 2] - qz
        dd = dx * dx + dy * dy + dz * dz
        if dd < bd:
            bd = dd
            best = s
    return best


@njit(cache=True, inline="always")
def wall_forces(ptab, slot_ref, ws_wall, ws_cp, ws_h, sn_wall, sn_cp, hh, wbuf, wc, wci, k5,
                who, vw6, ft, lim2, write_slots):
    """Add the forces of the ``nw`` wall contacts of particle i to ``ft``; loads on the
    tracked walls (``wbuf``); the wall-contact slots of the next step.

    ``k5`` = (model, no_tension, rolling, dt, maxw); ``who`` = (chunk, particle, number of
    contacts, radius, mass, material); ``vw6`` the particle's velocity and
    angular velocity, ``ft`` its force and torque so far (6-tuples); ``hh`` the chunk's
    row of new springs. Returns ``ft`` with the wall contacts added (in contact order,
    after the pair forces).
    A wall contact takes the history slot of the previous step whose contact point on
    the same wall lies within ``sqrt(lim2)`` (closest first).
    """
    model, no_tension, rolling, dt, maxw = k5
    c, i, nw, ri, mi, mati = who
    vi0, vi1, vi2, wi0, wi1, wi2 = vw6
    fx, fy, fz, tx, ty, tz = ft
    used = 0
    for k in range(nw):
        wall = wci[c, k, 0]
        qx = wc[c, k, 0]
        qy = wc[c, k, 1]
        qz = wc[c, k, 2]
        nx = wc[c, k, 3]
        ny = wc[c, k, 4]
        nz = wc[c, k, 5]
        s = _match_slot(ws_wall, ws_cp, i, maxw, wall, qx, qy, qz, lim2, used)
        if s >= 0:
            used |= 1 << s
            hh[k, 0] = ws_h[i, s, 0]
            hh[k, 1] = ws_h[i, s, 1]
            hh[k, 2] = ws_h[i, s, 2]
        else:
            hh[k, 0] = 0.0
            hh[k, 1] = 0.0
            hh[k, 2] = 0.0
        sn_wall[c, k] = wall
        sn_cp[c, k, 0] = qx
        sn_cp[c, k, 1] = qy
        sn_cp[c, k, 2] = qz
        P = ptab[mati, wci[c, k, 1]]
        gx, gy, gz, sx, sy, sz, fn = contact_force(
            model, no_tension, write_slots, nx, ny, nz, wc[c, k, 6],
            vi0 - wc[c, k, 7], vi1 - wc[c, k, 8], vi2 - wc[c, k, 9],
            ri * wi0, ri * wi1, ri * wi2, mi, ri, P, hh, k, dt)
        fx += gx
        fy += gy
        fz += gz
        tx -= ri * (ny * sz - nz * sy)
        ty -= ri * (nz * sx - nx * sz)
        tz -= ri * (nx * sy - ny * sx)
        if rolling:
            mrx, mry, mrz = rolling_torque(P[5], ri, fn, wi0 - wc[c, k, 10],
                                           wi1 - wc[c, k, 11],
                                           wi2 - wc[c, k, 12])
            tx += mrx
            ty += mry
            tz += mrz
        _add_wall_load(wbuf, c, wall, slot_ref, gx, gy, gz, qx, qy, qz)
        if wci[c, k, 2] >= 0:
            _add_wall_load(wbuf, c, wci[c, k, 2], slot_ref, gx, gy, gz, qx, qy, qz)
    if write_slots:
        for s in range(nw):
            ws_wall[i, s] = sn_wall[c, s]
            for k in range(3):
                ws_cp[i, s, k] = sn_cp[c, s, k]
                ws_h[i, s, k] = hh[s, k]
        for s in range(nw, maxw):
            if ws_wall[i, s] < 0:
                break
            ws_wall[i, s] = -1
    return fx, fy, fz, tx, ty, tz
