"""CPU backend of the DEM engine: a few numba kernels that run many time steps per call.

The time loop is fused: one call of :func:`run_steps` advances ``n_steps`` steps with no
Python in between (neighbour rebuilds, forces, integration, guards and trackers all happen
inside). Kernels:

* :func:`rebuild` — cell list (counting sort, which also re-sorts the particles
  spatially), half pair list with Verlet skin, carry-over of tangential histories, reverse
  pair index, particle–triangle candidate lists (triangles binned into the same cells);
* :func:`pair_pass` — one contact per listed pair (prange over particles, each pair's force
  stored in its own slot: no races);
* :func:`particle_pass` — gathers the pair forces in a fixed order, adds plane and mesh
  contacts (with de-duplication of shared edges/vertices), gravity and local damping,
  integrates (velocity Verlet) and checks the guards; wall forces are summed per chunk of
  particles and reduced in chunk order, so results do not depend on the thread count.

Array layout and the meaning of ``ip``/``fp``/``istat`` are documented in
:mod:`hislo.dem.backends.layout`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from hislo.dem.backends._contact import (
    closest_point_triangle,
    contact_force,
    rolling_torque,
)
from hislo.dem.backends.layout import (
    ERR_DOMAIN,
    ERR_NAN,
    ERR_OVERLAP_PAIR,
    ERR_OVERLAP_WALL,
    ERR_SPEED,
    ERR_TOO_MANY_WALL_CONTACTS,
    FP_DOM_HI,
    FP_DOM_LO,
    FP_DT,
    FP_G,
    FP_LOCAL_DAMPING,
    FP_MATCH,
    FP_OVERLAP,
    FP_SKIN,
    FP_VMAX,
    IP_MAXC,
    IP_MAXW,
    IP_MODEL,
    IP_NO_TENSION,
    IP_RECORD_EVERY,
    IP_ROLLING,
    IS_ERR_AUX,
    IS_ERR_CODE,
    IS_ERR_INDEX,
    IS_NREBUILD,
    IS_REC_COUNT,
    IS_STEP,
    IS_STEPS_DONE,
    POSE_C,
    POSE_OMEGA,
    POSE_R,
    POSE_T,
    POSE_VC,
    STATUS_ERROR,
    STATUS_GROW,
    STATUS_OK,
)


# Floating-point flags of the force and integration kernels: fused multiply-add
# ("contract"), reciprocal instead of division ("arcp") and sign-of-zero freedom ("nsz").
# Not "nnan"/"ninf": the guards test for NaN. Results stay deterministic and independent of
# the thread count (the flags change the compiled code, not the order of sums).
FAST_MATH = {"contract", "arcp", "nsz"}


# --------------------------------------------------------------------------- helpers
@njit(cache=True, parallel=True)
def _permute_rows(a, perm, tmp):
    """a[:] = a[perm] through the scratch ``tmp`` (C-contiguous, same shape as ``a``)."""
    n = perm.shape[0]
    if n == 0:
        return
    a2 = a.reshape((n, a.size // n))
    t2 = tmp.reshape((n, a.size // n))
    m = a2.shape[1]
    for i in prange(n):
        p = perm[i]
        for k in range(m):
            t2[i, k] = a2[p, k]
    for i in prange(n):
        for k in range(m):
            a2[i, k] = t2[i, k]


@njit(cache=True)
def _grid(x, rad, skin):
    """Cell grid over the particles: origin [m], cell size [m] and cell counts."""
    n = x.shape[0]
    lo = np.empty(3)
    hi = np.empty(3)
    for d in range(3):
        lo[d] = x[0, d]
        hi[d] = x[0, d]
    rmax = 0.0
    for i in range(n):
        for d in range(3):
            if x[i, d] < lo[d]:
                lo[d] = x[i, d]
            if x[i, d] > hi[d]:
                hi[d] = x[i, d]
        if rad[i] > rmax:
            rmax = rad[i]
    cs = 2.0 * rmax + skin
    dims = np.empty(3, np.int64)
    while True:
        total = 1
        for d in range(3):
            dims[d] = int((hi[d] - lo[d]) / cs) + 1
            total *= dims[d]
        if total <= 4 * n + 64:
            break
        cs *= 1.25
    return lo, cs, dims, rmax


@njit(cache=True, inline="always")
def _cell_coord(v, lo, cs, dim):
    c = int((v - lo) / cs)
    if c < 0:
        c = 0
    if c >= dim:
        c = dim - 1
    return c


@njit(cache=True)
def _half_stencil():
    """The 13 forward neighbour-cell offsets of a half stencil."""
    out = np.empty((13, 3), np.int64)
    k = 0
    for dz in range(-1, 2):
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                if dz > 0 or (dz == 0 and dy > 0) or (dz == 0 and dy == 0 and dx > 0):
                    out[k, 0] = dx
                    out[k, 1] = dy
                    out[k, 2] = dz
                    k += 1
    return out


@njit(cache=True, parallel=True)
def _scan_pairs(xs, rs, skin, cstart, cell, dims, sten, counts, prow, pnbr, fill):
    """Count (``fill=False``) or write (``fill=True``) the half pair list.

    ``xs``/``rs`` are the centres and radii already in the new (cell-sorted) order, so the
    particles of a cell are contiguous in memory; ``cell[i]`` is the cell of new index i.
    """
    n = xs.shape[0]
    nxy = dims[0] * dims[1]
    for i in prange(n):
        c = cell[i]
        cz = c // nxy
        cy = (c - cz * nxy) // dims[0]
        cx = c - cz * nxy - cy * dims[0]
        cnt = 0
        pos = prow[i] if fill else 0
        xi0 = xs[i, 0]
        xi1 = xs[i, 1]
        xi2 = xs[i, 2]
        ri = rs[i] + skin
        for s in range(14):
            if s == 0:
                nc = c
                j0 = i + 1
            else:
                ax = cx + sten[s - 1, 0]
                ay = cy + sten[s - 1, 1]
                az = cz + sten[s - 1, 2]
                if ax < 0 or ay < 0 or az < 0 or ax >= dims[0] or ay >= dims[1] or az >= dims[2]:
                    continue
                nc = ax + ay * dims[0] + az * nxy
                j0 = cstart[nc]
            for j in range(j0, cstart[nc + 1]):
                dx = xi0 - xs[j, 0]
                dy = xi1 - xs[j, 1]
                dz = xi2 - xs[j, 2]
                cut = ri + rs[j]
                if dx * dx + dy * dy + dz * dz < cut * cut:
                    if fill:
                        pnbr[pos] = j
                        pos += 1
                    cnt += 1
        counts[i] = cnt


@njit(cache=True)
def _bin_triangles(vw, tri_v, lo, cs, dims, pad):
    """Bin triangles into every cell their box (inflated by ``pad`` m) overlaps."""
    nt = tri_v.shape[0]
    ncell = dims[0] * dims[1] * dims[2]
    nxy = dims[0] * dims[1]
    counts = np.zeros(ncell + 1, np.int64)
    rng = np.empty((nt, 6), np.int64)
    for t in range(nt):
        ok = True
        for d in range(3):
            a = vw[tri_v[t, 0], d]
            b = vw[tri_v[t, 1], d]
            e = vw[tri_v[t, 2], d]
            mn = min(a, min(b, e)) - pad
            mx = max(a, max(b, e)) + pad
            c0 = int(math.floor((mn - lo[d]) / cs))
            c1 = int(math.floor((mx - lo[d]) / cs))
            if c1 < 0 or c0 >= dims[d]:
                ok = False
            rng[t, d] = max(c0, 0)
            rng[t, 3 + d] = min(c1, dims[d] - 1)
        if not ok:
            rng[t, 0] = 1
            rng[t, 3] = 0
            continue
        for cz in range(rng[t, 2], rng[t, 5] + 1):
            for cy in range(rng[t, 1], rng[t, 4] + 1):
                for cx in range(rng[t, 0], rng[t, 3] + 1):
                    counts[cx + cy * dims[0] + cz * nxy + 1] += 1
    for c in range(ncell):
        counts[c + 1] += counts[c]
    items = np.empty(counts[ncell], np.int32)
    fillp = counts[:ncell].copy()
    for t in range(nt):
        for cz in range(rng[t, 2], rng[t, 5] + 1):
            for cy in range(rng[t, 1], rng[t, 4] + 1):
                for cx in range(rng[t, 0], rng[t, 3] + 1):
                    c = cx + cy * dims[0] + cz * nxy
                    items[fillp[c]] = t
                    fillp[c] += 1
    return counts, items


@njit(cache=True, parallel=True)
def _scan_candidates(x, rad, skin, order, cell, vw, tri_v, tstart, titems, counts, crow,
                     ctri, fill):
    """Count or write, for every particle, the triangles within r + skin of its centre."""
    n = order.shape[0]
    for i in prange(n):
        oi = order[i]
        c = cell[oi]
        cnt = 0
        pos = crow[i] if fill else 0
        px = x[oi, 0]
        py = x[oi, 1]
        pz = x[oi, 2]
        cut = rad[oi] + skin
        for q in range(tstart[c], tstart[c + 1]):
            t = titems[q]
            a = tri_v[t, 0]
            b = tri_v[t, 1]
            e = tri_v[t, 2]
            qx, qy, qz, feat = closest_point_triangle(
                px, py, pz, vw[a, 0], vw[a, 1], vw[a, 2], vw[b, 0], vw[b, 1], vw[b, 2],
                vw[e, 0], vw[e, 1], vw[e, 2])
            dx = px - qx
            dy = py - qy
            dz = pz - qz
            if dx * dx + dy * dy + dz * dz < cut * cut:
                if fill:
                    ctri[pos] = t
                    pos += 1
                cnt += 1
        counts[i] = cnt


@njit(cache=True, parallel=True)
def _carry_histories(prow, pnbr, phist, orow, onbr, ohist, order):
    """Give every new pair the tangential history it had in the previous list."""
    n = order.shape[0]
    for i in prange(n):
        oi = order[i]
        for k in range(prow[i], prow[i + 1]):
            oj = order[pnbr[k]]
            phist[k, 0] = 0.0
            phist[k, 1] = 0.0
            phist[k, 2] = 0.0
            found = False
            for q in range(orow[oi], orow[oi + 1]):
                if onbr[q] == oj:
                    phist[k, 0] = ohist[q, 0]
                    phist[k, 1] = ohist[q, 1]
                    phist[k, 2] = ohist[q, 2]
                    found = True
                    break
            if not found:
                for q in range(orow[oj], orow[oj + 1]):
                    if onbr[q] == oi:
                        phist[k, 0] = -ohist[q, 0]
                        phist[k, 1] = -ohist[q, 1]
                        phist[k, 2] = -ohist[q, 2]
                        break


@njit(cache=True)
def rebuild(x, v, w, f, tq, rad, mass, invm, invI, mat, pid, xref, ws_wall, ws_cp, ws_h,
            prow, pnbr, phist, rrow, ridx, orow, onbr, ohist, crow, ctri,
            vw, vreb, tri_v, skin):
    """Re-sort the particles by cell and rebuild the pair and candidate lists.

    Returns ``STATUS_OK``, or ``STATUS_GROW`` with nothing modified when the pair list
    (``pnbr``) or the candidate list (``ctri``) is too short; the caller enlarges them
    (at least to the counts written in ``prow[n]`` / ``crow[n]``... see ``need``) and
    calls again.
    """
    n = x.shape[0]
    lo, cs, dims, rmax = _grid(x, rad, skin)
    ncell = dims[0] * dims[1] * dims[2]
    nxy = dims[0] * dims[1]
    cell = np.empty(n, np.int64)
    cstart = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        c = (_cell_coord(x[i, 0], lo[0], cs, dims[0])
             + _cell_coord(x[i, 1], lo[1], cs, dims[1]) * dims[0]
             + _cell_coord(x[i, 2], lo[2], cs, dims[2]) * nxy)
        cell[i] = c
        cstart[c + 1] += 1
    for c in range(ncell):
        cstart[c + 1] += cstart[c]
    order = np.empty(n, np.int64)
    fillp = cstart[:ncell].copy()
    for i in range(n):
        c = cell[i]
        order[fillp[c]] = i
        fillp[c] += 1
    sten = _half_stencil()
    # centres, radii and cells in the new order: the scans read contiguous memory
    xs = np.empty((n, 3))
    rs = np.empty(n)
    scell = np.empty(n, np.int64)
    for i in range(n):
        oi = order[i]
        xs[i, 0] = x[oi, 0]
        xs[i, 1] = x[oi, 1]
        xs[i, 2] = x[oi, 2]
        rs[i] = rad[oi]
        scell[i] = cell[oi]
    counts = np.empty(n, np.int64)
    newrow = np.zeros(n + 1, np.int64)
    _scan_pairs(xs, rs, skin, cstart, scell, dims, sten, counts, newrow, pnbr, False)
    for i in range(n):
        newrow[i + 1] = newrow[i] + counts[i]
    ntri = tri_v.shape[0]
    ccounts = np.zeros(n, np.int64)
    newcrow = np.zeros(n + 1, np.int64)
    if ntri > 0:
        tstart, titems = _bin_triangles(vw, tri_v, lo, cs, dims, rmax + skin)
        _scan_candidates(x, rad, skin, order, cell, vw, tri_v, tstart, titems, ccounts,
                         newcrow, ctri, False)
        for i in range(n):
            newcrow[i + 1] = newcrow[i] + ccounts[i]
    if newrow[n] > pnbr.shape[0] or newcrow[n] > ctri.shape[0]:
        # report the sizes needed through the (untouched) scratch rows of the caller
        orow[0] = newrow[n]
        orow[1] = newcrow[n]
        return STATUS_GROW
    # keep the old list (old indices) for the history carry-over
    mold = prow[n]
    for i in range(n + 1):
        orow[i] = prow[i]
    for k in range(mold):
        onbr[k] = pnbr[k]
        ohist[k, 0] = phist[k, 0]
        ohist[k, 1] = phist[k, 1]
        ohist[k, 2] = phist[k, 2]
    # new pair list (written in new indices; positions read through ``order``)
    for i in range(n + 1):
        prow[i] = newrow[i]
    _scan_pairs(xs, rs, skin, cstart, scell, dims, sten, counts, prow, pnbr, True)
    _carry_histories(prow, pnbr, phist, orow, onbr, ohist, order)
    if ntri > 0:
        for i in range(n + 1):
            crow[i] = newcrow[i]
        _scan_candidates(x, rad, skin, order, cell, vw, tri_v, tstart, titems, ccounts,
                         crow, ctri, True)
    else:
        for i in range(n + 1):
            crow[i] = 0
    # re-sort the particle arrays
    t3 = np.empty_like(x)
    for a in (x, v, w, f, tq):
        _permute_rows(a, order, t3)
    t1 = np.empty_like(rad)
    for a in (rad, mass, invm, invI):
        _permute_rows(a, order, t1)
    _permute_rows(mat, order, np.empty_like(mat))
    _permute_rows(pid, order, np.empty_like(pid))
    _permute_rows(ws_wall, order, np.empty_like(ws_wall))
    tw = np.empty_like(ws_cp)
    _permute_rows(ws_cp, order, tw)
    _permute_rows(ws_h, order, tw)
    for i in range(n):
        xref[i, 0] = x[i, 0]
        xref[i, 1] = x[i, 1]
        xref[i, 2] = x[i, 2]
    for q in range(vw.shape[0]):
        vreb[q, 0] = vw[q, 0]
        vreb[q, 1] = vw[q, 1]
        vreb[q, 2] = vw[q, 2]
    # reverse index: for particle j, the pairs (i, j) with j as second member
    m = prow[n]
    for i in range(n + 1):
        rrow[i] = 0
    for k in range(m):
        rrow[pnbr[k] + 1] += 1
    for i in range(n):
        rrow[i + 1] += rrow[i]
    rfill = rrow[:n].copy()
    for k in range(m):
        j = pnbr[k]
        ridx[rfill[j]] = k
        rfill[j] += 1
    return STATUS_OK


# --------------------------------------------------------------------------- forces
@njit(cache=True, parallel=True, fastmath=FAST_MATH)
def pair_pass(x, v, w, f, tq, rad, mass, mat, prow, pnbr, phist, pF, pT, pR, pflag, ptab,
              ip, fp, update_hist):
    """Contact force of every listed pair (i, j), stored per pair (force on i, n x F_t).

    The sums over each particle's own row (its pairs as i) are written to ``f``/``tq``;
    :func:`particle_pass` adds the pairs where the particle is j.
    """
    n = x.shape[0]
    model = ip[IP_MODEL]
    no_tension = ip[IP_NO_TENSION] != 0
    rolling = ip[IP_ROLLING] != 0
    dt = fp[FP_DT]
    ovl = fp[FP_OVERLAP]
    for i in prange(n):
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
            pF[k, 0] = fx
            pF[k, 1] = fy
            pF[k, 2] = fz
            qx = ny * sz - nz * sy
            qy = nz * sx - nx * sz
            qz = nx * sy - ny * sx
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
                pR[k, 0] = mrx
                pR[k, 1] = mry
                pR[k, 2] = mrz
                stx += mrx
                sty += mry
                stz += mrz
        f[i, 0] = sfx
        f[i, 1] = sfy
        f[i, 2] = sfz
        tq[i, 0] = stx
        tq[i, 1] = sty
        tq[i, 2] = stz
        pflag[i] = flag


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


@njit(cache=True, parallel=True, fastmath=FAST_MATH)
def particle_pass(x, v, w, f, tq, rad, mass, invm, invI, mat, xref, ws_wall, ws_cp, ws_h,
                  prow, pF, pT, pR, rrow, ridx, pflag, crow, ctri,
                  pl_p, pl_n, pl_mat, pl_slot, vw, tri_v, tri_e, e_v, tri_mesh, tri_part,
                  mesh_slot, mesh_mat, mesh_pose, slot_ref, ptab, ip, fp,
                  wbuf, dchunk, echunk, sc_t, sc_feat, sc_key, sc_acc, sc_q, sn_wall, sn_cp,
                  sn_h, wc, wci, do_kick, do_next, write_slots):
    """Total force on every particle, then (optionally) the velocity Verlet update.

    ``do_kick``: finish the step (v += dt/2 F/m) and check the guards; ``do_next``: also
    start the next step (v += dt/2 F/m, x += dt v) and measure displacements.
    """
    n = x.shape[0]
    nchunk = wbuf.shape[0]
    nslot = wbuf.shape[1]
    rolling = ip[IP_ROLLING] != 0
    maxw = ip[IP_MAXW]
    maxc = ip[IP_MAXC]
    dt = fp[FP_DT]
    half = 0.5 * dt
    alpha = fp[FP_LOCAL_DAMPING]
    vmax2 = fp[FP_VMAX] * fp[FP_VMAX]
    ovl = fp[FP_OVERLAP]
    npl = pl_p.shape[0]
    model = ip[IP_MODEL]
    no_tension = ip[IP_NO_TENSION] != 0
    match = fp[FP_MATCH]
    for c in prange(nchunk):
        for s in range(nslot):
            for k in range(6):
                wbuf[c, s, k] = 0.0
        echunk[c, 0] = 0
        echunk[c, 1] = -1
        echunk[c, 2] = 0
        dmax2 = 0.0
        i0 = (c * n) // nchunk
        i1 = ((c + 1) * n) // nchunk
        for i in range(i0, i1):
            ri = rad[i]
            # own state in registers: stores to the (possibly aliasing) arrays below do not
            # force reloads
            xi0 = x[i, 0]
            xi1 = x[i, 1]
            xi2 = x[i, 2]
            vi0 = v[i, 0]
            vi1 = v[i, 1]
            vi2 = v[i, 2]
            wi0 = w[i, 0]
            wi1 = w[i, 1]
            wi2 = w[i, 2]
            lim2 = (match * ri) ** 2
            # own row (pairs as i) summed by pair_pass
            fx = f[i, 0]
            fy = f[i, 1]
            fz = f[i, 2]
            tx = tq[i, 0]
            ty = tq[i, 1]
            tz = tq[i, 2]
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
            if pflag[i] != 0 and echunk[c, 0] == 0:
                echunk[c, 0] = ERR_OVERLAP_PAIR
                echunk[c, 1] = i
                echunk[c, 2] = pflag[i] - 1
            # ---- walls: gather the contacts (planes, then de-duplicated mesh contacts)
            nw = 0
            for p in range(npl):
                dd = ((xi0 - pl_p[p, 0]) * pl_n[p, 0] + (xi1 - pl_p[p, 1]) * pl_n[p, 1]
                      + (xi2 - pl_p[p, 2]) * pl_n[p, 2])
                delta = ri - dd
                if delta <= 0.0:
                    continue
                if nw >= maxw:
                    if echunk[c, 0] == 0:
                        echunk[c, 0] = ERR_TOO_MANY_WALL_CONTACTS
                        echunk[c, 1] = i
                    break
                if delta > ovl * ri and echunk[c, 0] == 0:
                    echunk[c, 0] = ERR_OVERLAP_WALL
                    echunk[c, 1] = i
                    echunk[c, 2] = pl_slot[p]
                for k in range(3):
                    wc[c, nw, k] = x[i, k] - dd * pl_n[p, k]
                    wc[c, nw, 3 + k] = pl_n[p, k]
                    wc[c, nw, 7 + k] = 0.0
                    wc[c, nw, 10 + k] = 0.0
                wc[c, nw, 6] = delta
                wci[c, nw, 0] = pl_slot[p]
                wci[c, nw, 1] = pl_mat[p]
                wci[c, nw, 2] = -1
                nw += 1
            nc = 0
            r2 = ri * ri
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
                    if echunk[c, 0] == 0:
                        echunk[c, 0] = ERR_TOO_MANY_WALL_CONTACTS
                        echunk[c, 1] = i
                    break
                sc_t[c, nc] = t
                sc_feat[c, nc] = feat
                sc_q[c, nc, 0] = qx
                sc_q[c, nc, 1] = qy
                sc_q[c, nc, 2] = qz
                nc += 1
            if nc > 0:
                _dedup_mesh_contacts(c, nc, sc_t, sc_key, sc_acc, sc_q, tri_mesh, xi0,
                                     xi1, xi2, 1e-7 * ri)
            for q in range(nc):
                if sc_acc[c, q] == 0:
                    continue
                if nw >= maxw:
                    if echunk[c, 0] == 0:
                        echunk[c, 0] = ERR_TOO_MANY_WALL_CONTACTS
                        echunk[c, 1] = i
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
                delta = ri - d
                if delta > ovl * ri and echunk[c, 0] == 0:
                    echunk[c, 0] = ERR_OVERLAP_WALL
                    echunk[c, 1] = i
                    echunk[c, 2] = mesh_slot[m]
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
            # ---- wall contact forces; a history slot follows its contact point
            used = 0
            hh = sn_h[c]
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
                P = ptab[mat[i], wci[c, k, 1]]
                gx, gy, gz, sx, sy, sz, fn = contact_force(
                    model, no_tension, write_slots, nx, ny, nz, wc[c, k, 6],
                    vi0 - wc[c, k, 7], vi1 - wc[c, k, 8], vi2 - wc[c, k, 9],
                    ri * wi0, ri * wi1, ri * wi2, mass[i], ri, P, hh, k, dt)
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
            nnew = nw
            if write_slots:
                for s in range(nnew):
                    ws_wall[i, s] = sn_wall[c, s]
                    for k in range(3):
                        ws_cp[i, s, k] = sn_cp[c, s, k]
                        ws_h[i, s, k] = sn_h[c, s, k]
                for s in range(nnew, maxw):
                    if ws_wall[i, s] < 0:
                        break
                    ws_wall[i, s] = -1
            # ---- body force and local damping
            mi = mass[i]
            fx += mi * fp[FP_G]
            fy += mi * fp[FP_G + 1]
            fz += mi * fp[FP_G + 2]
            if alpha > 0.0:
                # PFC-style local damping, F_k (1 - alpha sgn(F_k v_k)) with v_k predicted at
                # the middle of the force's action (Yade NewtonIntegrator formulation)
                im = invm[i]
                iI = invI[i]
                fx *= 1.0 - alpha * np.sign(fx * (vi0 + half * fx * im))
                fy *= 1.0 - alpha * np.sign(fy * (vi1 + half * fy * im))
                fz *= 1.0 - alpha * np.sign(fz * (vi2 + half * fz * im))
                tx *= 1.0 - alpha * np.sign(tx * (wi0 + half * tx * iI))
                ty *= 1.0 - alpha * np.sign(ty * (wi1 + half * ty * iI))
                tz *= 1.0 - alpha * np.sign(tz * (wi2 + half * tz * iI))
            f[i, 0] = fx
            f[i, 1] = fy
            f[i, 2] = fz
            tq[i, 0] = tx
            tq[i, 1] = ty
            tq[i, 2] = tz
            if not do_kick:
                continue
            # ---- finish the step: v(t+dt) = v(t+dt/2) + dt/2 F/m
            im = invm[i]
            iI = invI[i]
            vi0 += half * fx * im
            vi1 += half * fy * im
            vi2 += half * fz * im
            wi0 += half * tx * iI
            wi1 += half * ty * iI
            wi2 += half * tz * iI
            sp2 = vi0 * vi0 + vi1 * vi1 + vi2 * vi2
            if echunk[c, 0] == 0:
                if not (sp2 == sp2) or not (xi0 + xi1 + xi2 == xi0 + xi1 + xi2):
                    echunk[c, 0] = ERR_NAN
                    echunk[c, 1] = i
                elif sp2 > vmax2:
                    echunk[c, 0] = ERR_SPEED
                    echunk[c, 1] = i
                else:
                    for k in range(3):
                        if x[i, k] < fp[FP_DOM_LO + k] or x[i, k] > fp[FP_DOM_HI + k]:
                            echunk[c, 0] = ERR_DOMAIN
                            echunk[c, 1] = i
                            echunk[c, 2] = k
                            break
            if do_next:
                # ---- start the next step: v(t+3dt/2), x(t+2dt)
                vi0 += half * fx * im
                vi1 += half * fy * im
                vi2 += half * fz * im
                wi0 += half * tx * iI
                wi1 += half * ty * iI
                wi2 += half * tz * iI
                xi0 += dt * vi0
                xi1 += dt * vi1
                xi2 += dt * vi2
                x[i, 0] = xi0
                x[i, 1] = xi1
                x[i, 2] = xi2
                d0 = xi0 - xref[i, 0]
                d1 = xi1 - xref[i, 1]
                d2 = xi2 - xref[i, 2]
                dd2 = d0 * d0 + d1 * d1 + d2 * d2
                if dd2 > dmax2:
                    dmax2 = dd2
            v[i, 0] = vi0
            v[i, 1] = vi1
            v[i, 2] = vi2
            w[i, 0] = wi0
            w[i, 1] = wi1
            w[i, 2] = wi2
        dchunk[c] = dmax2


@njit(cache=True, parallel=True, fastmath=FAST_MATH)
def kick_drift(x, v, w, f, tq, invm, invI, xref, fp, dchunk):
    """Start a step: v += dt/2 F/m, omega += dt/2 T/I, x += dt v; chunk max displacement²."""
    n = x.shape[0]
    nchunk = dchunk.shape[0]
    dt = fp[FP_DT]
    half = 0.5 * dt
    for c in prange(nchunk):
        dmax2 = 0.0
        for i in range((c * n) // nchunk, ((c + 1) * n) // nchunk):
            dd2 = 0.0
            for k in range(3):
                v[i, k] += half * f[i, k] * invm[i]
                w[i, k] += half * tq[i, k] * invI[i]
                x[i, k] += dt * v[i, k]
                ddk = x[i, k] - xref[i, k]
                dd2 += ddk * ddk
            if dd2 > dmax2:
                dmax2 = dd2
        dchunk[c] = dmax2


@njit(cache=True)
def apply_poses(pose_row, vref, vw, vmesh, mesh_pose, mesh_moving, mesh_ref, mesh_slot,
                slot_ref, slot_mesh):
    """Place the moving meshes at the pose ``pose_row`` (n_mesh, 21) of this step.

    Returns the largest displacement [m] of a mesh vertex since the last rebuild is NOT
    computed here; see :func:`mesh_displacement`.
    """
    nm = mesh_pose.shape[0]
    for m in range(nm):
        if mesh_moving[m] == 0:
            continue
        for k in range(21):
            mesh_pose[m, k] = pose_row[m, k]
    for q in range(vref.shape[0]):
        m = vmesh[q]
        if mesh_moving[m] == 0:
            continue
        for d in range(3):
            vw[q, d] = (mesh_pose[m, POSE_R + 3 * d] * vref[q, 0]
                        + mesh_pose[m, POSE_R + 3 * d + 1] * vref[q, 1]
                        + mesh_pose[m, POSE_R + 3 * d + 2] * vref[q, 2]
                        + mesh_pose[m, POSE_T + d])
    for s in range(slot_ref.shape[0]):
        m = slot_mesh[s]
        if m < 0 or mesh_moving[m] == 0:
            continue
        for d in range(3):
            slot_ref[s, d] = (mesh_pose[m, POSE_R + 3 * d] * mesh_ref[m, 0]
                              + mesh_pose[m, POSE_R + 3 * d + 1] * mesh_ref[m, 1]
                              + mesh_pose[m, POSE_R + 3 * d + 2] * mesh_ref[m, 2]
                              + mesh_pose[m, POSE_T + d])


@njit(cache=True)
def mesh_displacement(vw, vreb, vmesh, mesh_moving):
    """Largest displacement [m] of a moving-mesh vertex since the last rebuild."""
    dm = 0.0
    for q in range(vw.shape[0]):
        if mesh_moving[vmesh[q]] == 0:
            continue
        dx = vw[q, 0] - vreb[q, 0]
        dy = vw[q, 1] - vreb[q, 1]
        dz = vw[q, 2] - vreb[q, 2]
        d2 = dx * dx + dy * dy + dz * dz
        if d2 > dm:
            dm = d2
    return math.sqrt(dm)


@njit(cache=True)
def _reduce_walls(wbuf, wsum):
    nchunk = wbuf.shape[0]
    for s in range(wsum.shape[0]):
        for k in range(6):
            acc = 0.0
            for c in range(nchunk):
                acc += wbuf[c, s, k]
            wsum[s, k] = acc


@njit(cache=True)
def _record(wsum, run_maxabs, run_maxmag, rec_f, rec_maxabs, rec_maxmag, rec_step, istat,
            record_every):
    """Update the interval maxima; store a sample every ``record_every`` steps."""
    for s in range(wsum.shape[0]):
        mag = math.sqrt(wsum[s, 0] ** 2 + wsum[s, 1] ** 2 + wsum[s, 2] ** 2)
        if mag > run_maxmag[s]:
            run_maxmag[s] = mag
        for k in range(3):
            if abs(wsum[s, k]) > run_maxabs[s, k]:
                run_maxabs[s, k] = abs(wsum[s, k])
    if istat[IS_STEP] % record_every != 0:
        return
    r = istat[IS_REC_COUNT]
    if r >= rec_f.shape[0]:
        return
    for s in range(wsum.shape[0]):
        for k in range(6):
            rec_f[r, s, k] = wsum[s, k]
        for k in range(3):
            rec_maxabs[r, s, k] = run_maxabs[s, k]
            run_maxabs[s, k] = 0.0
        rec_maxmag[r, s] = run_maxmag[s]
        run_maxmag[s] = 0.0
    rec_step[r] = istat[IS_STEP]
    istat[IS_REC_COUNT] = r + 1


@njit(cache=True)
def _first_error(echunk, istat):
    for c in range(echunk.shape[0]):
        if echunk[c, 0] != 0:
            istat[IS_ERR_CODE] = echunk[c, 0]
            istat[IS_ERR_INDEX] = echunk[c, 1]
            istat[IS_ERR_AUX] = echunk[c, 2]
            return True
    return False


# --------------------------------------------------------------------------- driver
MODE_SETUP = 0
MODE_RUN = 1
MODE_RESUME = 2


@njit(cache=True)
def run_steps(x, v, w, f, tq, rad, mass, invm, invI, mat, pid, xref, ws_wall, ws_cp, ws_h,
              prow, pnbr, phist, pF, pT, pR, rrow, ridx, pflag, orow, onbr, ohist, crow, ctri,
              pl_p, pl_n, pl_mat, pl_slot, vref, vw, vreb, vmesh, tri_v, tri_e, e_v,
              tri_mesh, tri_part, mesh_slot, mesh_mat, mesh_moving, mesh_ref, mesh_pose,
              slot_ref, slot_mesh, poses, ptab, ip, fp, wbuf, dchunk, echunk, sc_t, sc_feat,
              sc_key, sc_acc, sc_q, sn_wall, sn_cp, sn_h, wc, wci, wsum, run_maxabs, run_maxmag,
              rec_f, rec_maxabs, rec_maxmag, rec_step, istat, n_steps, mode):
    """Advance ``n_steps`` velocity-Verlet steps (or only evaluate forces: ``MODE_SETUP``).

    On entry in ``MODE_RUN`` the state is (x_n, v_n, F_n); on return it is (x_{n+k},
    v_{n+k}, F_{n+k}) with k = ``istat[IS_STEPS_DONE]``. ``poses[s]`` is the pose of
    every mesh at the end of step s of this call. Returns ``STATUS_OK``, ``STATUS_GROW``
    (lists too short: enlarge and call again with ``MODE_RESUME`` for the remaining
    steps) or ``STATUS_ERROR`` (a guard tripped: ``istat[IS_ERR_*]``).
    """
    skin = fp[FP_SKIN]
    istat[IS_STEPS_DONE] = 0
    istat[IS_REC_COUNT] = 0
    if mode == MODE_SETUP:
        st = rebuild(x, v, w, f, tq, rad, mass, invm, invI, mat, pid, xref, ws_wall, ws_cp,
                     ws_h, prow, pnbr, phist, rrow, ridx, orow, onbr, ohist, crow, ctri,
                     vw, vreb, tri_v, skin)
        if st != STATUS_OK:
            return st
        istat[IS_NREBUILD] += 1
        pair_pass(x, v, w, f, tq, rad, mass, mat, prow, pnbr, phist, pF, pT, pR, pflag, ptab,
                  ip, fp, False)
        particle_pass(x, v, w, f, tq, rad, mass, invm, invI, mat, xref, ws_wall, ws_cp, ws_h,
                      prow, pF, pT, pR, rrow, ridx, pflag, crow, ctri, pl_p, pl_n, pl_mat,
                      pl_slot, vw, tri_v, tri_e, e_v, tri_mesh, tri_part, mesh_slot, mesh_mat,
                      mesh_pose, slot_ref, ptab, ip, fp, wbuf, dchunk, echunk, sc_t, sc_feat,
                      sc_key, sc_acc, sc_q, sn_wall, sn_cp, sn_h, wc, wci, False, False,
                      False)
        _reduce_walls(wbuf, wsum)
        if _first_error(echunk, istat):
            return STATUS_ERROR
        return STATUS_OK
    if mode == MODE_RUN:
        kick_drift(x, v, w, f, tq, invm, invI, xref, fp, dchunk)
    for s in range(n_steps):
        apply_poses(poses[s], vref, vw, vmesh, mesh_pose, mesh_moving, mesh_ref, mesh_slot,
                    slot_ref, slot_mesh)
        dp = 0.0
        for c in range(dchunk.shape[0]):
            if dchunk[c] > dp:
                dp = dchunk[c]
        dp = math.sqrt(dp)
        dm = mesh_displacement(vw, vreb, vmesh, mesh_moving)
        if 2.0 * dp > skin or dp + dm > skin or (mode == MODE_RESUME and s == 0):
            st = rebuild(x, v, w, f, tq, rad, mass, invm, invI, mat, pid, xref, ws_wall,
                         ws_cp, ws_h, prow, pnbr, phist, rrow, ridx, orow, onbr, ohist, crow,
                         ctri, vw, vreb, tri_v, skin)
            if st != STATUS_OK:
                istat[IS_STEPS_DONE] = s
                return st
            istat[IS_NREBUILD] += 1
            for c in range(dchunk.shape[0]):
                dchunk[c] = 0.0
        pair_pass(x, v, w, f, tq, rad, mass, mat, prow, pnbr, phist, pF, pT, pR, pflag, ptab,
                  ip, fp, True)
        particle_pass(x, v, w, f, tq, rad, mass, invm, invI, mat, xref, ws_wall, ws_cp, ws_h,
                      prow, pF, pT, pR, rrow, ridx, pflag, crow, ctri, pl_p, pl_n, pl_mat,
                      pl_slot, vw, tri_v, tri_e, e_v, tri_mesh, tri_part, mesh_slot, mesh_mat,
                      mesh_pose, slot_ref, ptab, ip, fp, wbuf, dchunk, echunk, sc_t, sc_feat,
                      sc_key, sc_acc, sc_q, sn_wall, sn_cp, sn_h, wc, wci, True,
                      s < n_steps - 1, True)
        _reduce_walls(wbuf, wsum)
        istat[IS_STEP] += 1
        istat[IS_STEPS_DONE] = s + 1
        _record(wsum, run_maxabs, run_maxmag, rec_f, rec_maxabs, rec_maxmag, rec_step, istat,
                ip[IP_RECORD_EVERY])
        if _first_error(echunk, istat):
            return STATUS_ERROR
    return STATUS_OK
