"""Neighbour-list rebuild on the Warp device (:class:`DeviceRebuild`).

The device counterpart of :func:`hislo.dem.backends.numba_cpu.neighbours.rebuild`, step
for step, so that the lists are the host routine's, entry for entry:

1. the cell grid: bounds of the centres and the largest radius reduced on the device
   (:func:`bounds`, seven numbers read back), cell size and counts on the host with the
   host routine's rule (``_grid``: cell = 2 r_max + skin, enlarged by 1.25 until there
   are at most 4 n + 64 cells);
2. the cell sort: cell key of every particle (:func:`cell_keys`), a stable radix sort of
   (cell, index) pairs (``wp.utils.radix_sort_pairs``: the order of the host's counting
   sort) and the cell starts by a count and an exclusive scan;
3. the half pair list within the skin (:func:`scan_pairs`: own cell after i, then the
   13-cell half stencil in the host's order), counted, scanned, filled;
4. the particle-triangle candidates (:func:`tri_ranges`, the number of (cell, triangle)
   items read back, :func:`tri_items`, a stable radix sort by cell,
   :func:`scan_candidates`), counted, scanned, filled;
5. the two list sizes read back (two numbers); lists that are too short are enlarged on
   the host (:func:`hislo.dem.backends.arrays.grow_to_requested`) and re-uploaded;
6. the tangential history of every pair carried over from the old list
   (:func:`carry_histories`), the per-particle arrays and the wall slots permuted into
   the new order (:func:`gather_real` ...), the rebuild references, the reverse pair index
   (a stable radix sort of (j, k)).

A rebuild so reads back ten numbers (eight without meshes); between rebuilds nothing but
the trigger's scalars leaves the device. The kernels take the float type ``REAL`` of the
kernel module (:mod:`.kernels`) they are loaded with (float64, or float32:
:mod:`.modules`).
"""

from __future__ import annotations

import numpy as np
import warp as wp

from hislo.dem.backends import layout as L
from hislo.dem.backends.arrays import grow_to_requested

if globals().get("KERNELS") is not None:  # a precision variant (modules.load)
    K = globals()["KERNELS"]
else:
    from hislo.dem.backends.warp import kernels as K

REAL = K.REAL
VEC3 = K.VEC3
NP_REAL = np.float64 if REAL is wp.float64 else np.float32
IS_NREBUILD = wp.constant(L.IS_NREBUILD)
#: particles per thread of the bounds reduction (atomics: 7 per thread, not per particle)
BOUNDS_STRIDE = 256


# ---------------------------------------------------------------------- grid and cell sort
@wp.kernel
def bounds(pos: wp.array2d(dtype=REAL), radius: wp.array(dtype=REAL), n: int, stride: int,
           out: wp.array(dtype=REAL)):
    """out = (min x, min y, min z, max x, max y, max z, max r) [m]: thread t reduces the
    particles t, t + stride, ... and merges with atomic min/max (exact in any order)."""
    t = wp.tid()
    lo = VEC3(pos[t, 0], pos[t, 1], pos[t, 2])
    hi = lo
    rm = radius[t]
    i = t + stride
    while i < n:
        p = VEC3(pos[i, 0], pos[i, 1], pos[i, 2])
        lo = wp.min(lo, p)
        hi = wp.max(hi, p)
        rm = wp.max(rm, radius[i])
        i += stride
    for d in range(3):
        wp.atomic_min(out, d, lo[d])
        wp.atomic_max(out, 3 + d, hi[d])
    wp.atomic_max(out, 6, rm)


@wp.func
def cell_coord(v: REAL, lo: REAL, cs: REAL, dim: int):
    """Cell index of coordinate v along one axis, clamped to [0, dim) (host ``_cell_coord``)."""
    c = int((v - lo) / cs)
    if c < 0:
        c = 0
    if c >= dim:
        c = dim - 1
    return c


@wp.kernel
def cell_keys(pos: wp.array2d(dtype=REAL), lo: wp.array(dtype=REAL), cs: REAL,
              dims: wp.vec3i, keys: wp.array(dtype=wp.int32), vals: wp.array(dtype=wp.int32),
              ccount: wp.array(dtype=wp.int32)):
    """Cell of particle i (x fastest, host ``_sort_by_cell``) as a sort key, i as its value;
    ccount[c] = particles in cell c (integer atomics: exact)."""
    i = wp.tid()
    c = (cell_coord(pos[i, 0], lo[0], cs, dims[0])
         + cell_coord(pos[i, 1], lo[1], cs, dims[1]) * dims[0]
         + cell_coord(pos[i, 2], lo[2], cs, dims[2]) * dims[0] * dims[1])
    keys[i] = c
    vals[i] = i
    wp.atomic_add(ccount, c, 1)


@wp.kernel
def sorted_copies(pos: wp.array2d(dtype=REAL), radius: wp.array(dtype=REAL),
                  order: wp.array(dtype=wp.int32), xs: wp.array2d(dtype=REAL),
                  rs: wp.array(dtype=REAL)):
    """Centres and radii in the new order (the scans read contiguous rows)."""
    i = wp.tid()
    oi = order[i]
    for d in range(3):
        xs[i, d] = pos[oi, d]
    rs[i] = radius[oi]


# ---------------------------------------------------------------------- pair list
@wp.kernel
def scan_pairs(xs: wp.array2d(dtype=REAL), rs: wp.array(dtype=REAL), skin: REAL,
               cstart: wp.array(dtype=wp.int32), scell: wp.array(dtype=wp.int32),
               dims: wp.vec3i, sten: wp.array2d(dtype=wp.int32),
               counts: wp.array(dtype=wp.int64), row: wp.array(dtype=wp.int64),
               partner: wp.array(dtype=wp.int32), fill: int):
    """Count (``fill`` 0: counts[i]) or write (``fill`` 1: partner from row[i]) the pairs
    (i, j), j > i, closer than r_i + r_j + skin: own cell after i, then the half stencil
    (host ``_scan_pairs``, same order)."""
    i = wp.tid()
    nxy = dims[0] * dims[1]
    c = scell[i]
    cz = c // nxy
    cy = (c - cz * nxy) // dims[0]
    cx = c - cz * nxy - cy * dims[0]
    pos = wp.int64(0)
    if fill != 0:
        pos = row[i]
    cnt = wp.int64(0)
    xi0 = xs[i, 0]
    xi1 = xs[i, 1]
    xi2 = xs[i, 2]
    ri = rs[i] + skin
    for s in range(14):
        nc = c
        j0 = i + 1
        if s > 0:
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
                if fill != 0:
                    partner[pos] = j
                    pos += wp.int64(1)
                cnt += wp.int64(1)
    if fill == 0:
        counts[i] = cnt


@wp.kernel
def carry_histories(row: wp.array(dtype=wp.int64), partner: wp.array(dtype=wp.int32),
                    spring: wp.array2d(dtype=REAL), orow: wp.array(dtype=wp.int64),
                    opartner: wp.array(dtype=wp.int32), ospring: wp.array2d(dtype=REAL),
                    order: wp.array(dtype=wp.int32)):
    """Give every new pair the tangential spring it had in the old list, negated if the
    old list held it as (j, i) (host ``_carry_histories``) [m]."""
    i = wp.tid()
    oi = order[i]
    for k in range(int(row[i]), int(row[i + 1])):
        oj = order[partner[k]]
        h = VEC3(K.ZERO, K.ZERO, K.ZERO)
        found = int(0)
        for q in range(int(orow[oi]), int(orow[oi + 1])):
            if opartner[q] == oj:
                h = VEC3(ospring[q, 0], ospring[q, 1], ospring[q, 2])
                found = 1
                break
        if found == 0:
            for q in range(int(orow[oj]), int(orow[oj + 1])):
                if opartner[q] == oi:
                    h = VEC3(-ospring[q, 0], -ospring[q, 1], -ospring[q, 2])
                    break
        for d in range(3):
            spring[k, d] = h[d]


@wp.kernel
def reverse_keys(partner: wp.array(dtype=wp.int32), keys: wp.array(dtype=wp.int32),
                 vals: wp.array(dtype=wp.int32), rcount: wp.array(dtype=wp.int64)):
    """Pair k as (j, k) for the sort of the reverse index; rcount[j] = pairs with j second."""
    k = wp.tid()
    j = partner[k]
    keys[k] = j
    vals[k] = k
    wp.atomic_add(rcount, j, wp.int64(1))


@wp.kernel
def widen(src: wp.array(dtype=wp.int32), dst: wp.array(dtype=wp.int64)):
    """dst = src as int64."""
    k = wp.tid()
    dst[k] = wp.int64(src[k])


# ---------------------------------------------------------------------- triangle candidates
@wp.kernel
def tri_ranges(vert: wp.array2d(dtype=REAL), tri_v: wp.array2d(dtype=wp.int32),
               lo: wp.array(dtype=REAL), cs: REAL, dims: wp.vec3i, pad: REAL,
               rng: wp.array2d(dtype=wp.int32), tcount: wp.array(dtype=wp.int64)):
    """Cells overlapped by triangle t's box inflated by ``pad`` [m] (clamped to the grid;
    none if the box misses it) and their number (host ``_bin_triangles``)."""
    t = wp.tid()
    ok = int(1)
    for d in range(3):
        a = vert[tri_v[t, 0], d]
        b = vert[tri_v[t, 1], d]
        e = vert[tri_v[t, 2], d]
        mn = wp.min(a, wp.min(b, e)) - pad
        mx = wp.max(a, wp.max(b, e)) + pad
        c0 = int(wp.floor((mn - lo[d]) / cs))
        c1 = int(wp.floor((mx - lo[d]) / cs))
        if c1 < 0 or c0 >= dims[d]:
            ok = 0
        rng[t, d] = wp.max(c0, 0)
        rng[t, 3 + d] = wp.min(c1, dims[d] - 1)
    if ok == 0:
        rng[t, 0] = 1
        rng[t, 3] = 0
        tcount[t] = wp.int64(0)
        return
    tcount[t] = wp.int64((rng[t, 3] - rng[t, 0] + 1) * (rng[t, 4] - rng[t, 1] + 1)
                         * (rng[t, 5] - rng[t, 2] + 1))


@wp.kernel
def tri_items(rng: wp.array2d(dtype=wp.int32), toff: wp.array(dtype=wp.int64),
              dims: wp.vec3i, keys: wp.array(dtype=wp.int32), vals: wp.array(dtype=wp.int32),
              ccount: wp.array(dtype=wp.int32)):
    """(cell, t) for every cell of triangle t, from toff[t]; ccount[c] = triangles in c."""
    t = wp.tid()
    q = toff[t]
    for cz in range(rng[t, 2], rng[t, 5] + 1):
        for cy in range(rng[t, 1], rng[t, 4] + 1):
            for cx in range(rng[t, 0], rng[t, 3] + 1):
                c = cx + cy * dims[0] + cz * dims[0] * dims[1]
                keys[q] = c
                vals[q] = t
                wp.atomic_add(ccount, c, 1)
                q += wp.int64(1)


@wp.kernel
def scan_candidates(xs: wp.array2d(dtype=REAL), rs: wp.array(dtype=REAL), skin: REAL,
                    scell: wp.array(dtype=wp.int32), vert: wp.array2d(dtype=REAL),
                    tri_v: wp.array2d(dtype=wp.int32), tstart: wp.array(dtype=wp.int32),
                    titems: wp.array(dtype=wp.int32), counts: wp.array(dtype=wp.int64),
                    row: wp.array(dtype=wp.int64), ctri: wp.array(dtype=wp.int32),
                    fill: int):
    """Count or write the triangles of particle i's cell closer than r_i + skin to its
    centre (host ``_scan_candidates``, same order)."""
    i = wp.tid()
    c = scell[i]
    x = VEC3(xs[i, 0], xs[i, 1], xs[i, 2])
    cut = rs[i] + skin
    pos = wp.int64(0)
    if fill != 0:
        pos = row[i]
    cnt = wp.int64(0)
    for q in range(tstart[c], tstart[c + 1]):
        t = titems[q]
        a = tri_v[t, 0]
        b = tri_v[t, 1]
        e = tri_v[t, 2]
        p = K.closest_point_triangle(x, VEC3(vert[a, 0], vert[a, 1], vert[a, 2]),
                                     VEC3(vert[b, 0], vert[b, 1], vert[b, 2]),
                                     VEC3(vert[e, 0], vert[e, 1], vert[e, 2]))
        dx = x[0] - p[0]
        dy = x[1] - p[1]
        dz = x[2] - p[2]
        if dx * dx + dy * dy + dz * dz < cut * cut:
            if fill != 0:
                ctri[pos] = t
                pos += wp.int64(1)
            cnt += wp.int64(1)
    if fill == 0:
        counts[i] = cnt


# ---------------------------------------------------------------------- permutation
@wp.kernel
def gather_real(src: wp.array2d(dtype=REAL), order: wp.array(dtype=wp.int32),
                dst: wp.array2d(dtype=REAL)):
    i, c = wp.tid()
    dst[i, c] = src[order[i], c]


@wp.kernel
def gather_i32(src: wp.array2d(dtype=wp.int32), order: wp.array(dtype=wp.int32),
               dst: wp.array2d(dtype=wp.int32)):
    i, c = wp.tid()
    dst[i, c] = src[order[i], c]


@wp.kernel
def gather_i64(src: wp.array2d(dtype=wp.int64), order: wp.array(dtype=wp.int32),
               dst: wp.array2d(dtype=wp.int64)):
    i, c = wp.tid()
    dst[i, c] = src[order[i], c]


@wp.kernel
def count_rebuild(istat: wp.array(dtype=wp.int64)):
    istat[IS_NREBUILD] = istat[IS_NREBUILD] + wp.int64(1)


# ---------------------------------------------------------------------- host side
def half_stencil() -> np.ndarray:
    """The 13 forward neighbour-cell offsets, in the host routine's order (int32)."""
    out = [(dx, dy, dz) for dz in (-1, 0, 1) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
           if dz > 0 or (dz == 0 and dy > 0) or (dz == 0 and dy == 0 and dx > 0)]
    return np.array(out, np.int32)


def grid(lohi: np.ndarray, skin: float, n: int) -> tuple[float, tuple[int, int, int]]:
    """Cell size [m] and cell counts from the bounds (host ``_grid``: 2 r_max + skin,
    times 1.25 until at most 4 n + 64 cells)."""
    lo = [float(v) for v in lohi[:3]]
    hi = [float(v) for v in lohi[3:6]]
    cs = 2.0 * max(float(lohi[6]), 0.0) + skin
    while True:
        dims = tuple(int((hi[d] - lo[d]) / cs) + 1 for d in range(3))
        if dims[0] * dims[1] * dims[2] <= 4 * n + 64:
            return cs, dims
        cs *= 1.25


class DeviceRebuild:
    """The neighbour-list rebuild on the backend's Warp device (module docstring), with
    its work space kept (and grown) from one rebuild to the next."""

    def __init__(self, backend):
        self.b = backend
        self.dev = backend.dev
        self._bufs = {}
        self.sten = wp.array(half_stencil(), dtype=wp.int32, device=self.dev)
        #: numbers read back to the host by the last rebuild (the trigger reads are not
        #: counted here)
        self.reads = 0

    def buf(self, name: str, shape, dtype):
        """Work array ``name`` of ``shape`` (a view of a cached 1-d array, grown by 25 %
        when too small; contents undefined)."""
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        size = int(np.prod(shape))
        a = self._bufs.get(name)
        if a is None or a.size < size:
            a = wp.empty(max(int(size * 1.25), 1), dtype=dtype, device=self.dev)
            self._bufs[name] = a
        v = a[:size]
        return v.reshape(shape) if len(shape) > 1 else v

    def _launch(self, kernel, dim, inputs) -> None:
        if (dim if isinstance(dim, int) else min(dim)) > 0:
            wp.launch(kernel, dim=dim, inputs=inputs, device=self.dev)

    def _read(self, a, i: int) -> float:
        self.reads += 1
        return a[i:i + 1].numpy()[0]

    def __call__(self, arrays, skin: float) -> int:
        """Rebuild the lists of ``arrays`` on the device (the backend's views). Returns
        ``STATUS_OK``."""
        b = self.b
        n = b._n
        self.reads = 0
        if n == 0:
            b._views["pairs"]["row"].zero_()
            b._views["candidates"]["row"].zero_()
        else:
            order, scell, cs, dims, lo = self._sort(skin, n)
            xs, rs, cstart = self._sorted(order, scell, n, dims)
            prow = self._count_pairs(xs, rs, skin, cstart, scell, dims, n)
            tri = self._count_candidates(xs, rs, skin, scell, cs, dims, lo, n)
            need = (int(self._read(prow, n)), int(self._read(tri[0], n)) if tri else 0)
            self._room(arrays, need)
            self._fill(xs, rs, skin, cstart, scell, dims, prow, order, tri, n)
            self._permute(order, n)
            self._reverse(need[0], n)
        self._launch(count_rebuild, 1, [b._views["status"]["counters"]])
        return L.STATUS_OK

    # -- steps of a rebuild
    def _sort(self, skin: float, n: int):
        p = self.b._views["particles"]
        lohi = self.buf("bounds", 7, REAL)
        lohi.assign(np.array([np.inf] * 3 + [-np.inf] * 4, dtype=NP_REAL))
        stride = min(n, max(1, -(-n // BOUNDS_STRIDE)))
        self._launch(bounds, stride, [p["pos"], p["radius"], n, stride, lohi])
        self.reads += 7
        self._lohi = lohi.numpy()
        cs, dims = grid(self._lohi, skin, n)
        ncell = dims[0] * dims[1] * dims[2]
        keys = self.buf("cell_keys", 2 * n, wp.int32)
        vals = self.buf("cell_vals", 2 * n, wp.int32)
        ccount = self.buf("cell_count", ncell + 1, wp.int32)
        ccount.zero_()
        self._launch(cell_keys, n, [p["pos"], lohi, cs, wp.vec3i(*dims), keys, vals,
                                    ccount])
        wp.utils.radix_sort_pairs(keys, vals, n)
        self._ccount = ccount
        return vals[:n], keys[:n], cs, dims, lohi

    def _sorted(self, order, scell, n: int, dims):
        p = self.b._views["particles"]
        ncell = dims[0] * dims[1] * dims[2]
        cstart = self.buf("cell_start", ncell + 1, wp.int32)
        wp.utils.array_scan(self._ccount, cstart, inclusive=False)
        xs = self.buf("xs", (n, 3), REAL)
        rs = self.buf("rs", n, REAL)
        self._launch(sorted_copies, n, [p["pos"], p["radius"], order, xs, rs])
        return xs, rs, cstart

    def _count_pairs(self, xs, rs, skin, cstart, scell, dims, n: int):
        pv = self.b._views["pairs"]
        counts = self.buf("pair_count", n + 1, wp.int64)
        counts.zero_()
        prow = self.buf("pair_row", n + 1, wp.int64)
        self._launch(scan_pairs, n, [xs, rs, skin, cstart, scell, wp.vec3i(*dims),
                                     self.sten, counts, prow, pv["partner"], 0])
        wp.utils.array_scan(counts, prow, inclusive=False)
        return prow

    def _count_candidates(self, xs, rs, skin, scell, cs, dims, lo, n: int):
        """Candidate counts: (row starts, cell starts of the triangles, their items), or
        None without triangles."""
        me = self.b._views["meshes"]
        ntri = me["tri_vert"].shape[0]
        if ntri == 0:
            return None
        ncell = dims[0] * dims[1] * dims[2]
        pad = float(self._lohi[6]) + skin  # r_max + skin [m] (read with the bounds)
        rng = self.buf("tri_range", (ntri, 6), wp.int32)
        tcount = self.buf("tri_count", ntri + 1, wp.int64)
        tcount.zero_()
        self._launch(tri_ranges, ntri, [me["vert"], me["tri_vert"], lo, cs,
                                        wp.vec3i(*dims), pad, rng, tcount])
        toff = self.buf("tri_off", ntri + 1, wp.int64)
        wp.utils.array_scan(tcount, toff, inclusive=False)
        nitems = int(self._read(toff, ntri))
        tkeys = self.buf("tri_keys", 2 * max(nitems, 1), wp.int32)
        tvals = self.buf("tri_vals", 2 * max(nitems, 1), wp.int32)
        tcc = self.buf("tri_cell_count", ncell + 1, wp.int32)
        tcc.zero_()
        self._launch(tri_items, ntri, [rng, toff, wp.vec3i(*dims), tkeys, tvals, tcc])
        wp.utils.radix_sort_pairs(tkeys, tvals, nitems)
        tstart = self.buf("tri_start", ncell + 1, wp.int32)
        wp.utils.array_scan(tcc, tstart, inclusive=False)
        counts = self.buf("cand_count", n + 1, wp.int64)
        counts.zero_()
        crow = self.buf("cand_row", n + 1, wp.int64)
        cv = self.b._views["candidates"]
        self._launch(scan_candidates, n, [xs, rs, skin, scell, me["vert"],
                                          me["tri_vert"], tstart, tvals, counts, crow,
                                          cv["tri"], 0])
        wp.utils.array_scan(counts, crow, inclusive=False)
        return crow, tstart, tvals

    def _room(self, arrays, need) -> None:
        """Enlarge the pair and candidate lists on the host if a count exceeds them (the
        current lists are kept: the old list is still needed) and upload them again."""
        b = self.b
        if (need[0] <= b._views["pairs"]["partner"].shape[0]
                and need[1] <= b._views["candidates"]["tri"].shape[0]):
            return
        b._to_host(arrays, ("pairs", "candidates"))
        arrays.pairs.old_row[0] = need[0]
        arrays.pairs.old_row[1] = need[1]
        grow_to_requested(arrays, b._rolling)
        b._upload(arrays, ("pairs", "candidates"), keep_work=True)

    def _fill(self, xs, rs, skin, cstart, scell, dims, prow, order, tri, n: int) -> None:
        b = self.b
        pv = b._views["pairs"]
        wp.copy(pv["old_row"], pv["row"])
        wp.copy(pv["old_partner"], pv["partner"])
        wp.copy(pv["old_spring"], pv["spring"])
        wp.copy(pv["row"], prow)
        self._launch(scan_pairs, n, [xs, rs, skin, cstart, scell, wp.vec3i(*dims),
                                     self.sten, self.buf("pair_count", n + 1, wp.int64),
                                     pv["row"], pv["partner"], 1])
        self._launch(carry_histories, n, [pv["row"], pv["partner"], pv["spring"],
                                          pv["old_row"], pv["old_partner"],
                                          pv["old_spring"], order])
        cv = b._views["candidates"]
        if tri is None:
            cv["row"].zero_()
            return
        crow, tstart, titems = tri
        me = b._views["meshes"]
        wp.copy(cv["row"], crow)
        self._launch(scan_candidates, n, [xs, rs, skin, scell, me["vert"],
                                          me["tri_vert"], tstart, titems,
                                          self.buf("cand_count", n + 1, wp.int64),
                                          cv["row"], cv["tri"], 1])

    def _permute(self, order, n: int) -> None:
        """Every per-particle array and wall slot into the new order; rebuild references."""
        b = self.b
        p = b._views["particles"]
        ws = b._views["wall_slots"]
        arrs = [a for k, a in p.items() if k != "pos_at_rebuild"] + list(ws.values())
        gathers = {wp.int32: gather_i32, wp.int64: gather_i64}
        for a in arrs:
            m = a.size // n
            a2 = a.reshape((n, m))
            tmp = self.buf(f"perm_{a.dtype.__name__}_{m}", (n, m), a.dtype)
            self._launch(gathers.get(a.dtype, gather_real), (n, m), [a2, order, tmp])
            wp.copy(a2, tmp)
        wp.copy(p["pos_at_rebuild"], p["pos"])
        me = b._views["meshes"]
        if me["vert"].shape[0]:
            wp.copy(me["vert_at_rebuild"], me["vert"])

    def _reverse(self, m: int, n: int) -> None:
        """Reverse pair index: for particle j the pairs (i, j), in pair order (a stable
        sort by j)."""
        pv = self.b._views["pairs"]
        rk = self.buf("rev_keys", 2 * max(m, 1), wp.int32)
        rv = self.buf("rev_vals", 2 * max(m, 1), wp.int32)
        rc = self.buf("rev_count", n + 1, wp.int64)
        rc.zero_()
        self._launch(reverse_keys, m, [pv["partner"], rk, rv, rc])
        wp.utils.radix_sort_pairs(rk, rv, m)
        self._launch(widen, m, [rv, pv["rev_index"]])
        wp.utils.array_scan(rc, pv["rev_row"], inclusive=False)
