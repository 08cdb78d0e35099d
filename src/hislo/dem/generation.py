"""Particle generation: fill a box or a closed mesh with non-overlapping spheres.

Random sequential addition on a cell grid (largest spheres first), deterministic for a
seed. Random addition jams near a solids fraction of about 0.3–0.4 (porosity 0.6–0.7), so
denser packings are made by settling the loose fill under gravity
(:meth:`hislo.dem.system.DemSystem.settle`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hislo.dem.backends._contact import closest_point_triangle
from hislo.errors import InputError


def sample_radii(rng: np.random.Generator, target_mass_kg: float, density_kg_m3: float,
                 radius_range_m=None, radius_sampler=None) -> np.ndarray:
    """Radii [m] drawn until their total mass reaches ``target_mass_kg``, largest first."""
    if target_mass_kg <= 0 or not np.isfinite(target_mass_kg):
        raise InputError("target_mass_kg", target_mass_kg, "> 0 kg")
    if (radius_range_m is None) == (radius_sampler is None):
        raise InputError("radius_range_m/radius_sampler", None, "exactly one of them")
    if radius_range_m is not None:
        lo, hi = (float(r) for r in radius_range_m)
        if not 0 < lo <= hi:
            raise InputError("radius_range_m", radius_range_m, "0 < r_min <= r_max [m]")
        radius_sampler = lambda g, n: g.uniform(lo, hi, n)  # noqa: E731
    out, mass = [], 0.0
    while mass < target_mass_kg:
        r = np.asarray(radius_sampler(rng, 256), float)
        if r.size == 0 or np.any(r <= 0):
            raise InputError("radius_sampler", "non-positive radii", "radii > 0 m")
        m = density_kg_m3 * 4.0 / 3.0 * np.pi * r ** 3
        cum = mass + np.cumsum(m)
        k = int(np.searchsorted(cum, target_mass_kg)) + 1
        out.append(r[:k])
        mass = float(cum[min(k, r.size) - 1])
    return np.sort(np.concatenate(out))[::-1].copy()


@njit(cache=True)
def _rsa(radii, lo, hi, u, max_attempts):
    """Place spheres of ``radii`` inside [lo, hi] without overlap; returns centres, count."""
    n = radii.shape[0]
    rmax = radii.max()
    cs = 2.0 * rmax
    dims = np.empty(3, np.int64)
    for d in range(3):
        dims[d] = max(1, int((hi[d] - lo[d]) / cs) + 1)
    head = -np.ones(dims[0] * dims[1] * dims[2], np.int64)
    nxt = -np.ones(n, np.int64)
    pos = np.zeros((n, 3))
    placed = 0
    ku = 0
    for i in range(n):
        r = radii[i]
        ok = False
        for _ in range(max_attempts):
            if ku + 3 > u.shape[0]:
                return pos, placed
            p0 = lo[0] + r + u[ku] * (hi[0] - lo[0] - 2 * r)
            p1 = lo[1] + r + u[ku + 1] * (hi[1] - lo[1] - 2 * r)
            p2 = lo[2] + r + u[ku + 2] * (hi[2] - lo[2] - 2 * r)
            ku += 3
            c0 = min(int((p0 - lo[0]) / cs), dims[0] - 1)
            c1 = min(int((p1 - lo[1]) / cs), dims[1] - 1)
            c2 = min(int((p2 - lo[2]) / cs), dims[2] - 1)
            clash = False
            for a in range(max(c0 - 1, 0), min(c0 + 2, dims[0])):
                for b in range(max(c1 - 1, 0), min(c1 + 2, dims[1])):
                    for c in range(max(c2 - 1, 0), min(c2 + 2, dims[2])):
                        j = head[a + b * dims[0] + c * dims[0] * dims[1]]
                        while j >= 0:
                            dx = pos[j, 0] - p0
                            dy = pos[j, 1] - p1
                            dz = pos[j, 2] - p2
                            rr = radii[j] + r
                            if dx * dx + dy * dy + dz * dz < rr * rr:
                                clash = True
                                break
                            j = nxt[j]
                        if clash:
                            break
                    if clash:
                        break
                if clash:
                    break
            if not clash:
                ok = True
                break
        if not ok:
            return pos, placed
        pos[i, 0] = p0
        pos[i, 1] = p1
        pos[i, 2] = p2
        cell = c0 + c1 * dims[0] + c2 * dims[0] * dims[1]
        nxt[i] = head[cell]
        head[cell] = i
        placed += 1
    return pos, placed


def fill_box(lo_m, hi_m, target_mass_kg: float, density_kg_m3: float, *,
             porosity: float | None = None, radius_range_m=None, radius_sampler=None,
             seed: int = 0, max_attempts: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """Non-overlapping spheres in a box, total mass ``target_mass_kg``.

    Parameters
    ----------
    lo_m, hi_m : 3 floats
        Box corners [m].
    target_mass_kg : float
        Mass to place [kg].
    density_kg_m3 : float
        Solid density [kg/m³].
    porosity : float, optional
        If given, only the bottom part of the box holding the spheres at this porosity
        is filled (height = V_solid / ((1 − φ) · base area)).
    radius_range_m : (r_min, r_max), optional
        Uniform radius distribution [m]; or ``radius_sampler(rng, n) -> radii``.
    seed : int
        Random seed: the same seed gives the same spheres.

    Returns
    -------
    positions_m : (n, 3) array, radii_m : (n,) array
    """
    lo, hi = np.asarray(lo_m, float), np.asarray(hi_m, float)
    if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
        raise InputError("hi_m", hi_m, "a box corner above lo_m on every axis")
    rng = np.random.default_rng(seed)
    radii = sample_radii(rng, target_mass_kg, density_kg_m3, radius_range_m, radius_sampler)
    vs = float(np.sum(4.0 / 3.0 * np.pi * radii ** 3))
    if porosity is not None:
        if not 0.0 < porosity < 1.0:
            raise InputError("porosity", porosity, "0 < porosity < 1")
        height = vs / ((1.0 - porosity) * (hi[0] - lo[0]) * (hi[1] - lo[1]))
        if height > hi[2] - lo[2]:
            raise InputError("porosity", porosity, f"a value the box holds (needs height "
                             f"{height:.3g} m > {hi[2] - lo[2]:.3g} m)")
        hi = hi.copy()
        hi[2] = lo[2] + height
    if np.any(hi - lo < 2 * radii[0]):
        raise InputError("hi_m", hi_m, f"a box wider than the largest sphere ({2 * radii[0]:.3g} m)")
    u = rng.random(3 * max_attempts * radii.size // 4 + 3 * 10000)
    pos, placed = _rsa(radii, lo, hi, u, max_attempts)
    if placed < radii.size:
        solids = vs / float(np.prod(hi - lo))
        raise InputError("porosity" if porosity is not None else "target_mass_kg",
                         porosity if porosity is not None else target_mass_kg,
                         f"a looser fill: random placement jammed after {placed} of "
                         f"{radii.size} spheres (solids fraction asked {solids:.2f})",
                         hint="use a larger volume (porosity >= about 0.65) and settle it "
                              "with DemSystem.settle")
    return pos, radii


@njit(cache=True)
def _winding_and_distance(points, verts, faces):
    """Generalised winding number (1 inside, 0 outside a closed mesh; Van Oosterom &
    Strackee 1983 solid angles) and distance [m] to the surface of each point."""
    n = points.shape[0]
    wind = np.zeros(n)
    dist = np.full(n, np.inf)
    for i in range(n):
        p = points[i]
        acc = 0.0
        for t in range(faces.shape[0]):
            a = verts[faces[t, 0]] - p
            b = verts[faces[t, 1]] - p
            c = verts[faces[t, 2]] - p
            la = math.sqrt(a @ a)
            lb = math.sqrt(b @ b)
            lc = math.sqrt(c @ c)
            det = (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                   + a[2] * (b[0] * c[1] - b[1] * c[0]))
            den = la * lb * lc + (a @ b) * lc + (a @ c) * lb + (b @ c) * la
            acc += 2.0 * math.atan2(det, den)
            A = verts[faces[t, 0]]
            B = verts[faces[t, 1]]
            C = verts[faces[t, 2]]
            qx, qy, qz, _ = closest_point_triangle(p[0], p[1], p[2], A[0], A[1], A[2], B[0],
                                                   B[1], B[2], C[0], C[1], C[2])
            d = math.sqrt((p[0] - qx) ** 2 + (p[1] - qy) ** 2 + (p[2] - qz) ** 2)
            if d < dist[i]:
                dist[i] = d
        wind[i] = acc / (4.0 * math.pi)
    return wind, dist


def fill_mesh(mesh, target_mass_kg: float, density_kg_m3: float, *, radius_range_m=None,
              radius_sampler=None, seed: int = 0, max_attempts: int = 2000):
    """Non-overlapping spheres inside a closed (watertight) mesh, mass ``target_mass_kg``.

    The bounding box is filled loosely (random addition) and the spheres that lie
    entirely inside the mesh are kept, largest first, until the mass is reached.
    """
    import trimesh

    from hislo.dem.geometry import as_vertices_faces

    verts, faces = as_vertices_faces(mesh)
    tm = trimesh.Trimesh(verts, faces, process=True)
    if not tm.is_watertight:
        raise InputError("mesh", "not watertight", "a closed mesh (fill_mesh needs an inside)")
    rng = np.random.default_rng(seed)
    radii = sample_radii(rng, target_mass_kg, density_kg_m3, radius_range_m, radius_sampler)
    vol = abs(float(tm.volume))
    box = np.asarray(tm.bounds, float)
    ratio = float(np.prod(box[1] - box[0])) / max(vol, 1e-30)
    # a loose fill of the box with enough spheres for the mesh's share of it
    reps = max(1, int(math.ceil(ratio * 1.6)))
    many = np.tile(radii, reps)
    many = np.sort(many)[::-1].copy()
    u = rng.random(3 * max_attempts * many.size // 4 + 30000)
    pos, placed = _rsa(many, box[0], box[1], u, max_attempts)
    pos, rad = pos[:placed], many[:placed]
    wind, dist = _winding_and_distance(pos, np.asarray(tm.vertices, float),
                                       np.asarray(tm.faces, np.int64))
    inside = (np.abs(wind) > 0.5) & (dist >= rad)
    pos, rad = pos[inside], rad[inside]
    m = density_kg_m3 * 4.0 / 3.0 * np.pi * rad ** 3
    k = int(np.searchsorted(np.cumsum(m), target_mass_kg)) + 1
    if m.sum() < target_mass_kg:
        raise InputError("target_mass_kg", target_mass_kg,
                         f"<= {m.sum():.4g} kg (what a loose fill of this mesh holds)")
    return pos[:k], rad[:k]
