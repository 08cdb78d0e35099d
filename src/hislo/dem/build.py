"""Flat arrays of a :class:`~hislo.dem.system.DemSystem` (the backend's working set)."""

from __future__ import annotations

import numpy as np

from hislo.dem.backends import layout as L
from hislo.dem.backends._contact import MODEL_HERTZ_MINDLIN, MODEL_LINEAR

I32 = np.int32
I64 = np.int64


def _particle_rows(system, batches, first_id: int) -> dict:
    """Per-particle arrays of ``batches`` (state, mass properties, ids from ``first_id``,
    zero forces, free wall-contact slots): the rows the kernels read for each sphere."""
    names = list(system.materials)
    dens = np.array([system.materials[nm].density_kg_m3 for nm in names])
    rows = {"x": np.vstack([q.positions for q in batches]),
            "v": np.vstack([q.velocities for q in batches]),
            "w": np.vstack([q.omegas for q in batches]),
            "rad": np.concatenate([q.radii for q in batches]),
            "mat": np.concatenate([np.full(len(q.radii), names.index(q.material), I32)
                                   for q in batches])}
    n = rows["x"].shape[0]
    rows["mass"] = dens[rows["mat"]] * 4.0 / 3.0 * np.pi * rows["rad"] ** 3
    rows["invm"] = 1.0 / rows["mass"]
    rows["invI"] = 1.0 / (0.4 * rows["mass"] * rows["rad"] ** 2)
    rows["f"] = np.zeros((n, 3))
    rows["tq"] = np.zeros((n, 3))
    rows["pid"] = np.arange(first_id, first_id + n, dtype=I64)
    rows["xref"] = rows["x"].copy()
    maxw = system.settings.max_wall_contacts
    rows["ws_wall"] = np.full((n, maxw), -1, I32)
    rows["ws_cp"] = np.zeros((n, maxw, 3))
    rows["ws_h"] = np.zeros((n, maxw, 3))
    return rows


def _particles(system, a: dict) -> None:
    for key, arr in _particle_rows(system, system._batches, 0).items():
        a[key] = np.ascontiguousarray(arr)


def append_particles(system, batch) -> None:
    """Append the spheres of ``batch`` to the arrays of an initialised system.

    The existing particles keep their (sorted) rows, their pair list with its tangential
    histories and their wall-contact slots; the new particles are appended at the end
    with public ids after the existing ones, empty pair rows and free wall slots (no
    history). The caller then rebuilds the lists (a setup kernel call), which carries
    every existing pair's history over to the new list.
    """
    a = system.a
    n_old, k = a["x"].shape[0], len(batch.radii)
    new = _particle_rows(system, [batch], n_old)
    new["pflag"] = np.zeros(k, I64)
    for key, rows in new.items():
        a[key] = np.ascontiguousarray(np.concatenate([a[key], rows.astype(a[key].dtype)]))
    for key in ("prow", "rrow", "orow", "crow"):  # CSR rows: empty rows for the new ones
        a[key] = np.ascontiguousarray(np.concatenate([a[key], np.full(k, a[key][n_old], I64)]))
    n = n_old + k
    if a["ctri"].shape[0] < n + 1024 and a["tri_v"].shape[0]:
        cap = a["ctri"].shape[0]
        allocate_candidates(a, max(cap, n + 1024))
    if a["pnbr"].shape[0] < 4 * n + 1024:
        allocate_pairs(a, n, 4 * n + 1024, system.settings.rolling)


def allocate_pairs(a: dict, n: int, cap: int, rolling: bool) -> None:
    """(Re)allocate the pair-list arrays with room for ``cap`` pairs, keeping contents."""
    old = {k: a.get(k) for k in ("pnbr", "phist")}
    a["pnbr"] = np.zeros(cap, I32)
    a["phist"] = np.zeros((cap, 3))
    for k, arr in old.items():
        if arr is not None:
            m = min(arr.shape[0], cap)
            a[k][:m] = arr[:m]
    a["pF"] = np.zeros((cap, 3))
    a["pT"] = np.zeros((cap, 3))
    a["pR"] = np.zeros((cap if rolling else 1, 3))
    a["ridx"] = np.zeros(cap, I64)
    a["onbr"] = np.zeros(cap, I32)
    a["ohist"] = np.zeros((cap, 3))
    for k in ("prow", "rrow", "orow", "crow"):
        if k not in a:
            a[k] = np.zeros(n + 1, I64)
    if "pflag" not in a:
        a["pflag"] = np.zeros(n, I64)


def allocate_candidates(a: dict, cap: int) -> None:
    """(Re)allocate the particle–triangle candidate list with room for ``cap`` entries."""
    a["ctri"] = np.zeros(max(cap, 1), I32)


def _walls(system, a: dict) -> None:
    names = list(system.materials)
    slots = system.slots
    npl = len(system._planes)
    a["pl_p"] = np.array([p.point for p in system._planes], float).reshape(npl, 3)
    a["pl_n"] = np.array([p.normal for p in system._planes], float).reshape(npl, 3)
    a["pl_mat"] = np.array([names.index(p.material) for p in system._planes], I32)
    a["pl_slot"] = np.arange(npl, dtype=I32)
    for p in system._planes:
        slots.names.append(p.name)
        slots.mesh_of.append(-1)
        slots.ref.append(p.point)
    meshes = system._meshes
    nm = len(meshes)
    verts, faces, fedges, edges, tri_mesh, tri_part, vmesh = [], [], [], [], [], [], []
    nv = ne = 0
    a["mesh_slot"] = np.zeros(max(nm, 1), I32)
    for m, mesh in enumerate(meshes):
        a["mesh_slot"][m] = len(slots.names)
        slots.names.append(mesh.name)
        slots.mesh_of.append(m)
        slots.ref.append(mesh.torque_reference)
    for m, mesh in enumerate(meshes):
        wm = mesh.mesh
        part = np.full(wm.n_faces, -1, I32)
        for pname, ids in mesh.parts.items():
            part[ids] = len(slots.names)
            slots.names.append(f"{mesh.name}/{pname}")
            slots.mesh_of.append(m)
            slots.ref.append(mesh.torque_reference)
        verts.append(wm.vertices_m)
        faces.append(wm.faces + nv)
        fedges.append(wm.face_edges + ne)
        edges.append(wm.edges + nv)
        tri_mesh.append(np.full(wm.n_faces, m, I32))
        tri_part.append(part)
        vmesh.append(np.full(len(wm.vertices_m), m, I32))
        nv += len(wm.vertices_m)
        ne += len(wm.edges)
    cat = (lambda xs, shape, dt: np.ascontiguousarray(np.concatenate(xs).astype(dt))
           if xs else np.zeros(shape, dt))
    a["vref"] = cat(verts, (0, 3), float)
    a["tri_v"] = cat(faces, (0, 3), I32)
    a["tri_e"] = cat(fedges, (0, 3), I32)
    a["e_v"] = cat(edges, (0, 2), I32)
    a["tri_mesh"] = cat(tri_mesh, (0,), I32)
    a["tri_part"] = cat(tri_part, (0,), I32)
    a["vmesh"] = cat(vmesh, (0,), I32)
    a["mesh_mat"] = np.array([names.index(m.material) for m in meshes] or [0], I32)
    a["mesh_moving"] = np.array([1 if m.motion.moving else 0 for m in meshes] or [0], I32)
    a["mesh_ref"] = np.array([m.torque_reference for m in meshes] or [[0, 0, 0]], float)
    a["slot_mesh"] = np.array(slots.mesh_of or [-1], I32)
    a["slot_ref"] = np.array(slots.ref or [[0.0, 0.0, 0.0]], float).reshape(-1, 3)
    # place the meshes at their pose at t = 0
    pose0 = system._poses(np.array([system.time_s]))[0]
    a["mesh_pose"] = np.zeros((max(nm, 1), L.N_POSE))
    for m in range(max(nm, 1)):
        a["mesh_pose"][m, L.POSE_R:L.POSE_R + 9] = np.eye(3).reshape(9)
    a["vw"] = a["vref"].copy()
    if nm:
        place_meshes(a, pose0)
    a["vreb"] = a["vw"].copy()


def place_meshes(a: dict, pose_row: np.ndarray) -> None:
    """Put the moving meshes at the pose ``pose_row`` (n_mesh, 21): vertices, poses and
    torque reference points (the kernels do the same at every step)."""
    from hislo.dem.backends.numba_cpu import apply_poses

    apply_poses(np.ascontiguousarray(pose_row), a["vref"], a["vw"], a["vmesh"], a["mesh_pose"],
                a["mesh_moving"], a["mesh_ref"], a["mesh_slot"], a["slot_ref"], a["slot_mesh"])


def _parameters(system, a: dict) -> None:
    s = system.settings
    a["ptab"] = np.ascontiguousarray(system._pair_table())
    ip = np.zeros(L.N_IP, I64)
    ip[L.IP_MODEL] = MODEL_LINEAR if s.contact_model == "linear" else MODEL_HERTZ_MINDLIN
    ip[L.IP_NO_TENSION] = int(s.no_tension)
    ip[L.IP_ROLLING] = int(s.rolling)
    ip[L.IP_NCHUNK] = s.n_chunks
    ip[L.IP_MAXW] = s.max_wall_contacts
    ip[L.IP_MAXC] = s.max_touching_triangles
    ip[L.IP_RECORD_EVERY] = s.record_every
    a["ip"] = ip
    fp = np.zeros(L.N_FP)
    fp[L.FP_DT] = s.dt_s
    fp[L.FP_G:L.FP_G + 3] = s.gravity_m_s2
    fp[L.FP_SKIN] = s.skin_m if s.skin_m is not None else 0.25 * float(a["rad"].min())
    fp[L.FP_VMAX] = s.max_speed_m_s
    fp[L.FP_OVERLAP] = s.max_overlap_fraction
    fp[L.FP_DOM_LO:L.FP_DOM_LO + 3] = s.domain_min_m
    fp[L.FP_DOM_HI:L.FP_DOM_HI + 3] = s.domain_max_m
    fp[L.FP_LOCAL_DAMPING] = s.local_damping
    fp[L.FP_MATCH] = s.wall_match_fraction
    a["fp"] = fp


def _scratch(system, a: dict) -> None:
    s = system.settings
    c, maxw, maxc = s.n_chunks, s.max_wall_contacts, s.max_touching_triangles
    nslot = max(len(system.slots.names), 1)
    a["wbuf"] = np.zeros((c, nslot, 6))
    a["dchunk"] = np.zeros(c)
    a["echunk"] = np.zeros((c, 3), I64)
    a["sc_t"] = np.zeros((c, maxc), I32)
    a["sc_feat"] = np.zeros((c, maxc), I32)
    a["sc_key"] = np.zeros((c, maxc), I64)
    a["sc_acc"] = np.zeros((c, maxc), np.int8)
    a["sc_q"] = np.zeros((c, maxc, 3))
    a["sn_wall"] = np.zeros((c, maxw), I32)
    a["sn_cp"] = np.zeros((c, maxw, 3))
    a["sn_h"] = np.zeros((c, maxw, 3))
    a["wc"] = np.zeros((c, maxw, 13))      # wall contact: point, normal, overlap, u, omega
    a["wci"] = np.zeros((c, maxw, 3), I32)  # wall contact: tracker slot, material, part
    a["wsum"] = np.zeros((nslot, 6))
    a["run_maxabs"] = np.zeros((nslot, 3))
    a["run_maxmag"] = np.zeros(nslot)
    a["istat"] = np.zeros(L.N_IS, I64)
    a["t0"] = np.array([system.time_s])


def build_arrays(system) -> None:
    """Fill ``system.a`` with every array the backend needs and set up the trackers."""
    from hislo.dem.system import _Slots
    from hislo.dem.trackers import TrackerLog

    system.slots = _Slots()
    a: dict = {}
    _particles(system, a)
    n = a["x"].shape[0]
    _parameters(system, a)
    _walls(system, a)
    _scratch(system, a)
    allocate_pairs(a, n, 4 * n + 1024, system.settings.rolling)
    allocate_candidates(a, (n + 1024) if a["tri_v"].shape[0] else 1)
    system.a = a
    system.log = TrackerLog(len(system.slots.names))
