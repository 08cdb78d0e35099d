"""Rigid triangle meshes for DEM walls: loading, vertex welding, edges, parametric builders.

A :class:`WallMesh` has welded vertices (shared by neighbouring triangles) and a global
edge table, which the contact search needs to count a contact on a shared edge or vertex
only once.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from hislo.errors import DataFileError, InputError


@dataclass(frozen=True)
class WallMesh:
    """A triangle mesh ready for the contact search.

    Attributes
    ----------
    vertices_m : (nv, 3) float array
        Welded vertex coordinates [m] in the mesh's reference pose.
    faces : (nf, 3) int array
        Vertex indices of each triangle.
    face_edges : (nf, 3) int array
        Edge index of the sides AB, BC, CA of each triangle.
    edges : (ne, 2) int array
        Vertex indices of each edge.
    face_map : (nf_input,) int array
        Index in ``faces`` of each input face (-1 where the input face was degenerate).
    """

    vertices_m: np.ndarray
    faces: np.ndarray
    face_edges: np.ndarray
    edges: np.ndarray
    face_map: np.ndarray

    @property
    def n_faces(self) -> int:
        return int(self.faces.shape[0])

    def area_m2(self) -> float:
        """Total area of the triangles [m²]."""
        v = self.vertices_m[self.faces]
        return float(0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]),
                                          axis=1).sum())


def as_vertices_faces(mesh, faces=None) -> tuple[np.ndarray, np.ndarray]:
    """Vertices [m] and faces of a ``trimesh.Trimesh``, a mesh file path or two arrays."""
    if isinstance(mesh, (str, os.PathLike)):
        import trimesh

        try:
            loaded = trimesh.load(os.fspath(mesh), force="mesh")
        except Exception as exc:  # trimesh raises many types
            raise DataFileError(f"cannot read mesh file {mesh}: {exc}") from exc
        return np.asarray(loaded.vertices, float), np.asarray(loaded.faces, np.int64)
    if faces is None and hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    if faces is None:
        raise InputError("faces", None, "an (nf, 3) integer array when vertices are given")
    return np.asarray(mesh, float), np.asarray(faces, np.int64)


def build_wall_mesh(vertices_m, faces, weld_tolerance_m: float = 1e-9,
                    name: str = "mesh") -> WallMesh:
    """Weld coincident vertices, drop degenerate triangles and build the edge table."""
    v = np.asarray(vertices_m, float)
    f = np.asarray(faces, np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or not np.all(np.isfinite(v)):
        raise InputError(f"{name}.vertices", f"shape {v.shape}", "finite (nv, 3) array [m]")
    if f.ndim != 2 or f.shape[1] != 3 or f.size == 0:
        raise InputError(f"{name}.faces", f"shape {f.shape}", "(nf >= 1, 3) integer array")
    if f.min() < 0 or f.max() >= len(v):
        raise InputError(f"{name}.faces", f"indices {f.min()}..{f.max()}",
                         f"vertex indices 0..{len(v) - 1}")
    key = np.round(v / weld_tolerance_m).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    order = np.argsort(first)
    remap = np.empty_like(order)
    remap[order] = np.arange(order.size)
    verts = v[first[order]]
    f2 = remap[inverse[f]]
    e1 = verts[f2[:, 1]] - verts[f2[:, 0]]
    e2 = verts[f2[:, 2]] - verts[f2[:, 0]]
    area2 = np.linalg.norm(np.cross(e1, e2), axis=1)
    good = (area2 > 1e-14 * max(1.0, float(np.ptp(verts, axis=0).max()) ** 2)) & \
        (f2[:, 0] != f2[:, 1]) & (f2[:, 1] != f2[:, 2]) & (f2[:, 0] != f2[:, 2])
    if not good.any():
        raise InputError(f"{name}.faces", "all degenerate", "triangles of non-zero area")
    face_map = np.full(len(f2), -1, np.int64)
    face_map[good] = np.arange(int(good.sum()))
    f2 = f2[good]
    sides = np.stack([f2[:, [0, 1]], f2[:, [1, 2]], f2[:, [2, 0]]], axis=1).reshape(-1, 2)
    edges, eidx = np.unique(np.sort(sides, axis=1), axis=0, return_inverse=True)
    return WallMesh(vertices_m=verts, faces=f2.astype(np.int64),
                    face_edges=eidx.reshape(-1, 3).astype(np.int64), edges=edges.astype(np.int64),
                    face_map=face_map)


def rectangle_mesh(origin_m, u_m, v_m, n_u: int = 1, n_v: int = 1,
                   alternate: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A flat rectangle spanned by ``u_m`` and ``v_m`` from ``origin_m``, 2·n_u·n_v triangles.

    Returns vertices [m] (nv, 3) and faces (nf, 3); the normal is u × v. With ``alternate``
    the diagonals alternate, so a sphere rolling across meets edges in every direction.
    """
    o, u, v = (np.asarray(a, float) for a in (origin_m, u_m, v_m))
    if n_u < 1 or n_v < 1:
        raise InputError("n_u/n_v", (n_u, n_v), "integers >= 1")
    a = np.linspace(0, 1, n_u + 1)
    b = np.linspace(0, 1, n_v + 1)
    A, B = np.meshgrid(a, b, indexing="ij")
    verts = o + A.reshape(-1, 1) * u + B.reshape(-1, 1) * v
    faces = []
    for i in range(n_u):
        for j in range(n_v):
            p00, p10 = i * (n_v + 1) + j, (i + 1) * (n_v + 1) + j
            p01, p11 = p00 + 1, p10 + 1
            if alternate and (i + j) % 2:
                faces += [(p00, p10, p01), (p10, p11, p01)]
            else:
                faces += [(p00, p10, p11), (p00, p11, p01)]
    return verts, np.asarray(faces, np.int64)


def open_box_mesh(lo_m, hi_m, n_per_side: int = 1) -> tuple[np.ndarray, np.ndarray, dict]:
    """An open-topped box (floor and four walls), normals pointing inwards.

    Returns vertices [m], faces and ``parts`` {"floor", "x_lo", "x_hi", "y_lo", "y_hi"} →
    face indices, ready for ``DemSystem.add_mesh(..., parts=parts)``.
    """
    lo, hi = np.asarray(lo_m, float), np.asarray(hi_m, float)
    d = hi - lo
    ex, ey, ez = np.eye(3)
    sides = {
        "floor": (lo, ex * d[0], ey * d[1]),
        "x_lo": (lo, ey * d[1], ez * d[2]),
        "x_hi": (lo + ex * d[0], ez * d[2], ey * d[1]),
        "y_lo": (lo, ez * d[2], ex * d[0]),
        "y_hi": (lo + ey * d[1], ex * d[0], ez * d[2]),
    }
    verts, faces, parts = [], [], {}
    nv = nf = 0
    for name, (o, u, v) in sides.items():
        vv, ff = rectangle_mesh(o, u, v, n_per_side, n_per_side)
        parts[name] = np.arange(nf, nf + len(ff))
        nf += len(ff)
        verts.append(vv)
        faces.append(ff + nv)
        nv += len(vv)
    return np.vstack(verts), np.vstack(faces), parts


def disc_with_hole_mesh(center_m, outer_half_width_m: float, hole_radius_m: float,
                        n_around: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """A square plate (normal +z) with a circular hole: the floor of a flat-bottomed silo."""
    c = np.asarray(center_m, float)
    ang = np.linspace(0, 2 * np.pi, n_around, endpoint=False)
    inner = np.stack([hole_radius_m * np.cos(ang), hole_radius_m * np.sin(ang),
                      np.zeros_like(ang)], 1)
    # outer ring: the square boundary sampled at the same angles
    s = outer_half_width_m / np.maximum(np.abs(np.cos(ang)), np.abs(np.sin(ang)))
    outer = np.stack([s * np.cos(ang), s * np.sin(ang), np.zeros_like(ang)], 1)
    verts = np.vstack([inner, outer]) + c
    faces = []
    n = n_around
    for k in range(n):
        k1 = (k + 1) % n
        faces += [(k, n + k, n + k1), (k, n + k1, k1)]
    return verts, np.asarray(faces, np.int64)
