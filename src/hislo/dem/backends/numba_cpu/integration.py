"""Total force, velocity Verlet and guards (the particle pass); mesh poses.

:func:`particle_pass` runs over fixed chunks of particles (results do not depend on the
thread count): it gathers the pair forces in a fixed order, adds the plane and mesh
contacts (:mod:`.forces`), gravity and local damping, finishes the step
(v += dt/2 F/m), checks the guards and starts the next step (v += dt/2 F/m, x += dt v).
:func:`kick_drift` starts a step on its own (the first step of a call).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from hislo.dem.backends.layout import (
    ERR_DOMAIN,
    ERR_NAN,
    ERR_OVERLAP_PAIR,
    ERR_SPEED,
    FP_DOM_HI,
    FP_DOM_LO,
    FP_DT,
    FP_G,
    FP_LOCAL_DAMPING,
    FP_MATCH,
    FP_OVERLAP,
    FP_VMAX,
    IP_MAXC,
    IP_MAXW,
    IP_MODEL,
    IP_NO_TENSION,
    IP_ROLLING,
    POSE_R,
    POSE_T,
)
from hislo.dem.backends.numba_cpu.forces import (
    FAST_MATH,
    mesh_contacts,
    plane_contacts,
    reverse_pairs,
    touching_triangles,
    trip,
    wall_forces,
)


@njit(cache=True, inline="always")
def half_kick(v0, v1, v2, w0, w1, w2, fx, fy, fz, tx, ty, tz, half, im, iI):
    """Half a velocity-Verlet kick: v + dt/2 F/m, omega + dt/2 T/I (``half`` = dt/2)."""
    return (v0 + half * fx * im, v1 + half * fy * im, v2 + half * fz * im,
            w0 + half * tx * iI, w1 + half * ty * iI, w2 + half * tz * iI)


@njit(cache=True, inline="always")
def _local_damping(alpha, half, f6, v6, im, iI):
    """PFC-style local damping, F_k (1 - alpha sgn(F_k v_k)) with v_k predicted at the
    middle of the force's action (Yade NewtonIntegrator formulation)."""
    fx, fy, fz, tx, ty, tz = f6
    vi0, vi1, vi2, wi0, wi1, wi2 = v6
    fx *= 1.0 - alpha * np.sign(fx * (vi0 + half * fx * im))
    fy *= 1.0 - alpha * np.sign(fy * (vi1 + half * fy * im))
    fz *= 1.0 - alpha * np.sign(fz * (vi2 + half * fz * im))
    tx *= 1.0 - alpha * np.sign(tx * (wi0 + half * tx * iI))
    ty *= 1.0 - alpha * np.sign(ty * (wi1 + half * ty * iI))
    tz *= 1.0 - alpha * np.sign(tz * (wi2 + half * tz * iI))
    return fx, fy, fz, tx, ty, tz


@njit(cache=True, inline="always")
def _check_state(err, c, i, x, fp, sp2, vmax2, xsum):
    """Guards after the kick: NaN, runaway speed, particle outside the domain."""
    if err[c, 0] != 0:
        return
    if not (sp2 == sp2) or not (xsum == xsum):
        trip(err, c, ERR_NAN, i, 0)
    elif sp2 > vmax2:
        trip(err, c, ERR_SPEED, i, 0)
    else:
        for k in range(3):
            if x[i, k] < fp[FP_DOM_LO + k] or x[i, k] > fp[FP_DOM_HI + k]:
                trip(err, c, ERR_DOMAIN, i, k)
                break


@njit(cache=True, parallel=True, fastmath=FAST_MATH)
def particle_pass(p, ws, pr, cd, pl, me, tr, prm, scr, do_kick, do_next, write_slots):
    """Total force on every particle, then (optionally) the velocity Verlet update.

    ``do_kick``: finish the step (v += dt/2 F/m) and check the guards; ``do_next``: also
    start the next step (v += dt/2 F/m, x += dt v) and measure displacements.

    Every array is taken out of its group here, before the parallel loop, and passed to
    the inline helpers as an array: numba 0.68 drops stores made inside a ``prange`` body
    through an array read from a tuple there, and an array read from a tuple inside the
    loop costs a reference count per particle.
    """
    x = p.pos
    v = p.vel
    w = p.omega
    f = p.force
    tq = p.torque
    invm = p.inv_mass
    invI = p.inv_inertia
    xref = p.pos_at_rebuild
    rad = p.radius
    mass = p.mass
    ws_wall = ws.wall
    ws_cp = ws.point
    ws_h = ws.spring
    wbuf = scr.wall_load
    dchunk = scr.disp2
    echunk = scr.error
    sc_t = scr.cand_tri
    sc_feat = scr.cand_feat
    sc_key = scr.cand_order
    sc_acc = scr.cand_keep
    sc_q = scr.cand_point
    sn_wall = scr.new_wall
    sn_cp = scr.new_point
    sn_h = scr.new_spring
    wc = scr.contact
    wci = scr.contact_ids
    ptab = prm.pair_table
    ip = prm.ints
    fp = prm.floats
    slot_ref = tr.ref_point
    pflag = pr.overlap_flag
    rrow = pr.rev_row
    ridx = pr.rev_index
    pF = pr.force
    pT = pr.tangential
    pR = pr.rolling
    mat = p.material
    pl_p = pl.point
    pl_n = pl.normal
    pl_mat = pl.material
    pl_slot = pl.slot
    crow = cd.row
    ctri = cd.tri
    vw = me.vert
    tri_v = me.tri_vert
    tri_mesh = me.tri_mesh
    tri_part = me.tri_part
    mesh_slot = me.slot
    mesh_mat = me.material
    mesh_pose = me.pose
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
    match = fp[FP_MATCH]
    k5 = (ip[IP_MODEL], ip[IP_NO_TENSION] != 0, rolling, dt, maxw)
    gather = scr.pair_sweep[0] == 0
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
            # the pair forces: complete (colour blocks), or the own row (pairs as i) summed
            # by pair_pass and the pairs as j gathered here
            fx, fy, fz, tx, ty, tz = f[i, 0], f[i, 1], f[i, 2], tq[i, 0], tq[i, 1], tq[i, 2]
            if gather:  # the pairs' forces were stored, not added to j (forces.pair_pass)
                fx, fy, fz, tx, ty, tz = reverse_pairs(rrow, ridx, pF, pT, pR, i, ri, rolling,
                                                       fx, fy, fz, tx, ty, tz)
            if pflag[i] != 0:
                trip(echunk, c, ERR_OVERLAP_PAIR, i, pflag[i] - 1)
            # ---- walls: gather the contacts (planes, then de-duplicated mesh contacts)
            nw = plane_contacts(pl_p, pl_n, pl_mat, pl_slot, wc, wci, echunk, c, i, x, ri,
                                xi0, xi1, xi2, maxw, ovl)
            nc = touching_triangles(crow, ctri, vw, tri_v, sc_t, sc_feat, sc_q, echunk, c, i,
                                    xi0, xi1, xi2, ri * ri, maxc)
            nw = mesh_contacts(vw, tri_v, tri_mesh, tri_part, mesh_slot, mesh_mat, mesh_pose,
                               sc_t, sc_key, sc_acc, sc_q, wc, wci, echunk,
                               (c, i, ri, xi0, xi1, xi2), nc, nw, maxw, ovl)
            # ---- wall contact forces; a history slot follows its contact point
            fx, fy, fz, tx, ty, tz = wall_forces(
                ptab, slot_ref, ws_wall, ws_cp, ws_h, sn_wall, sn_cp, sn_h[c], wbuf, wc, wci,
                k5, (c, i, nw, ri, mass[i], mat[i]), (vi0, vi1, vi2, wi0, wi1, wi2),
                (fx, fy, fz, tx, ty, tz), lim2, write_slots)
            # ---- body force and local damping
            mi = mass[i]
            fx += mi * fp[FP_G]
            fy += mi * fp[FP_G + 1]
            fz += mi * fp[FP_G + 2]
            im = invm[i]
            iI = invI[i]
            if alpha > 0.0:
                fx, fy, fz, tx, ty, tz = _local_damping(
                    alpha, half, (fx, fy, fz, tx, ty, tz), (vi0, vi1, vi2, wi0, wi1, wi2),
                    im, iI)
            f[i, 0] = fx
            f[i, 1] = fy
            f[i, 2] = fz
            tq[i, 0] = tx
            tq[i, 1] = ty
            tq[i, 2] = tz
            if not do_kick:
                continue
            # ---- finish the step: v(t+dt) = v(t+dt/2) + dt/2 F/m
            vi0, vi1, vi2, wi0, wi1, wi2 = half_kick(vi0, vi1, vi2, wi0, wi1, wi2,
                                                     fx, fy, fz, tx, ty, tz, half, im, iI)
            sp2 = vi0 * vi0 + vi1 * vi1 + vi2 * vi2
            _check_state(echunk, c, i, x, fp, sp2, vmax2, xi0 + xi1 + xi2)
            if do_next:
                # ---- start the next step: v(t+3dt/2), x(t+2dt)
                vi0, vi1, vi2, wi0, wi1, wi2 = half_kick(vi0, vi1, vi2, wi0, wi1, wi2,
                                                         fx, fy, fz, tx, ty, tz, half, im,
                                                         iI)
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
def kick_drift(p, fp, dchunk):
    """Start a step: v += dt/2 F/m, omega += dt/2 T/I, x += dt v; chunk max displacement²."""
    x = p.pos
    v = p.vel
    w = p.omega
    f = p.force
    tq = p.torque
    invm = p.inv_mass
    invI = p.inv_inertia
    xref = p.pos_at_rebuild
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
def apply_poses(pose_row, me, tr):
    """Place the moving meshes at the pose ``pose_row`` (n_mesh, 21) of this step:
    vertices, poses and the torque reference points of their tracker slots."""
    mesh_pose = me.pose
    mesh_moving = me.moving
    mesh_ref = me.torque_ref
    vref = me.vert_ref
    vw = me.vert
    vmesh = me.vert_mesh
    slot_ref = tr.ref_point
    slot_mesh = tr.mesh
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
def mesh_displacement(me):
    """Largest displacement [m] of a moving-mesh vertex since the last rebuild."""
    vw = me.vert
    vreb = me.vert_at_rebuild
    vmesh = me.vert_mesh
    mesh_moving = me.moving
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
