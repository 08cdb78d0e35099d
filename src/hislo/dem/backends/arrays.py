"""`EngineArrays`: every array the DEM engine works on, declared once (shape, dtype, unit).

The table :data:`FIELDS` is the interface between :class:`~hislo.dem.system.DemSystem`
and its backends: one row per array, with its group, its name in the group, its checkpoint
key, its shape (in the dimensions of :data:`DIMENSIONS`), its dtype, its unit and what it
holds. The groups are named tuples of arrays (numba passes them to the kernels as they
are; a device backend such as NVIDIA Warp keeps a copy of each group on the device):

=============  ==============================================================
group          what it holds
=============  ==============================================================
particles      state and mass properties, rows in the cell-sorted order
wall_slots     per particle, the wall contacts of the last step (tangential history)
pairs          half neighbour list (CSR) with tangential springs and pair forces
candidates     per particle, the triangles within reach (CSR)
planes         the infinite fixed planes
meshes         triangle meshes: vertices, triangles, poses
trackers       tracked walls/parts: reference points, current loads, interval maxima
params         pair table and the numerical parameters (``ip``/``fp`` of ``layout``)
status         counters written by the kernels (``istat``) and the start time
=============  ==============================================================

Two more groups are not engine state but declared in the same table: ``scratch``
(per-chunk work space of the numba kernels, owned by that backend and never saved) and
``records`` (the tracker samples one kernel call returns). :func:`allocate` makes zeroed
arrays of a group from the table and :meth:`EngineArrays.validate` checks every array
against it before the kernels are compiled or called, so a wrong dtype or shape is an
error that names the field, not a numba typing failure or a silent out-of-bounds write.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, fields

import numpy as np

from hislo.dem.backends import layout as L
from hislo.dem.backends._contact import N_PAIR_FIELDS
from hislo.errors import SimulationError

F8 = np.float64
I4 = np.int32
I8 = np.int64
I1 = np.int8


@dataclass(frozen=True)
class Field:
    """One declared array: ``group.name`` in memory, ``key`` in a checkpoint."""

    group: str
    name: str
    key: str
    shape: tuple
    dtype: type
    unit: str
    doc: str


# dimension symbols of the shapes (integers are fixed sizes)
DIMENSIONS = {
    "n": "particles",
    "n+1": "particles + 1 (CSR row starts)",
    "maxw": "wall-contact slots per particle (DemSettings.max_wall_contacts)",
    "pairs": "capacity of the pair list (grows)",
    "rpairs": "capacity of the pair list with rolling resistance on, else 1",
    "cand": "capacity of the particle-triangle candidate list (grows), >= 1",
    "planes": "planes",
    "verts": "mesh vertices (all meshes)",
    "tris": "mesh triangles (all meshes)",
    "edges": "mesh edges (all meshes)",
    "meshes": "meshes, >= 1 (one inert row when there is none)",
    "slots": "tracked walls and parts, >= 1",
    "mats": "materials",
    "chunks": "particle chunks (DemSettings.n_chunks)",
    "maxc": "touching triangles examined per particle (DemSettings.max_touching_triangles)",
    "records": "tracker samples one kernel call can write",
}

_T = [
    # --- particles (rows re-sorted by cell at every rebuild; public_id gives the input order)
    ("particles", "pos", "x", ("n", 3), F8, "m", "centre"),
    ("particles", "vel", "v", ("n", 3), F8, "m/s", "velocity (half step inside a call)"),
    ("particles", "omega", "w", ("n", 3), F8, "rad/s", "angular velocity"),
    ("particles", "force", "f", ("n", 3), F8, "N", "total force of the current step"),
    ("particles", "torque", "tq", ("n", 3), F8, "N m", "total torque of the current step"),
    ("particles", "radius", "rad", ("n",), F8, "m", "radius"),
    ("particles", "mass", "mass", ("n",), F8, "kg", "mass"),
    ("particles", "inv_mass", "invm", ("n",), F8, "1/kg", "1 / mass"),
    ("particles", "inv_inertia", "invI", ("n",), F8, "1/(kg m^2)", "1 / (2/5 m r^2)"),
    ("particles", "material", "mat", ("n",), I4, "-", "material index (registration order)"),
    ("particles", "public_id", "pid", ("n",), I8, "-", "index in the order of addition"),
    ("particles", "pos_at_rebuild", "xref", ("n", 3), F8, "m", "centre at the last rebuild"),
    # --- wall contacts of the last step, per particle: history follows the contact point
    ("wall_slots", "wall", "ws_wall", ("n", "maxw"), I4, "-", "tracker slot, -1 free"),
    ("wall_slots", "point", "ws_cp", ("n", "maxw", 3), F8, "m", "contact point"),
    ("wall_slots", "spring", "ws_h", ("n", "maxw", 3), F8, "m", "tangential spring"),
    # --- half pair list (i < j in the sorted order), CSR by i
    ("pairs", "row", "prow", ("n+1",), I8, "-", "first pair of particle i"),
    ("pairs", "partner", "pnbr", ("pairs",), I4, "-", "j of each pair"),
    ("pairs", "spring", "phist", ("pairs", 3), F8, "m", "tangential spring of each pair"),
    ("pairs", "force", "pF", ("pairs", 3), F8, "N", "contact force on i, this step"),
    ("pairs", "tangential", "pT", ("pairs", 3), F8, "N", "n x F_t of each pair, this step"),
    ("pairs", "rolling", "pR", ("rpairs", 3), F8, "N m", "rolling torque on i, this step"),
    ("pairs", "rev_row", "rrow", ("n+1",), I8, "-", "first reverse entry of particle j"),
    ("pairs", "rev_index", "ridx", ("pairs",), I8, "-", "pairs with the particle as j"),
    ("pairs", "overlap_flag", "pflag", ("n",), I8, "-", "1 + pair index of a too-deep overlap"),
    ("pairs", "old_row", "orow", ("n+1",), I8, "-", "previous list (rebuild work space)"),
    ("pairs", "old_partner", "onbr", ("pairs",), I4, "-", "previous list (rebuild work space)"),
    ("pairs", "old_spring", "ohist", ("pairs", 3), F8, "m", "previous springs (rebuild)"),
    # --- particle-triangle candidates within r + skin, CSR by particle
    ("candidates", "row", "crow", ("n+1",), I8, "-", "first candidate of particle i"),
    ("candidates", "tri", "ctri", ("cand",), I4, "-", "triangle of each candidate"),
    # --- planes
    ("planes", "point", "pl_p", ("planes", 3), F8, "m", "a point of the plane"),
    ("planes", "normal", "pl_n", ("planes", 3), F8, "-", "unit normal towards the particles"),
    ("planes", "material", "pl_mat", ("planes",), I4, "-", "material index"),
    ("planes", "slot", "pl_slot", ("planes",), I4, "-", "tracker slot"),
    # --- triangle meshes (all meshes concatenated)
    ("meshes", "vert_ref", "vref", ("verts", 3), F8, "m", "vertex in the reference pose"),
    ("meshes", "vert", "vw", ("verts", 3), F8, "m", "vertex at the current pose"),
    ("meshes", "vert_at_rebuild", "vreb", ("verts", 3), F8, "m", "vertex at the last rebuild"),
    ("meshes", "vert_mesh", "vmesh", ("verts",), I4, "-", "mesh of each vertex"),
    ("meshes", "tri_vert", "tri_v", ("tris", 3), I4, "-", "vertices of each triangle"),
    ("meshes", "tri_edge", "tri_e", ("tris", 3), I4, "-", "edges of each triangle"),
    ("meshes", "edge_vert", "e_v", ("edges", 2), I4, "-", "vertices of each edge"),
    ("meshes", "tri_mesh", "tri_mesh", ("tris",), I4, "-", "mesh of each triangle"),
    ("meshes", "tri_part", "tri_part", ("tris",), I4, "-", "tracker slot of its part, -1 none"),
    ("meshes", "slot", "mesh_slot", ("meshes",), I4, "-", "tracker slot of each mesh"),
    ("meshes", "material", "mesh_mat", ("meshes",), I4, "-", "material index"),
    ("meshes", "moving", "mesh_moving", ("meshes",), I4, "-", "1 moving, 0 fixed"),
    ("meshes", "torque_ref", "mesh_ref", ("meshes", 3), F8, "m", "torque point, reference pose"),
    ("meshes", "pose", "mesh_pose", ("meshes", L.N_POSE), F8, "SI", "pose row (layout.POSE_*)"),
    # --- trackers: loads BY the particles ON each wall/part
    ("trackers", "ref_point", "slot_ref", ("slots", 3), F8, "m", "torque point, current pose"),
    ("trackers", "mesh", "slot_mesh", ("slots",), I4, "-", "mesh of the slot, -1 plane"),
    ("trackers", "load", "wsum", ("slots", 6), F8, "N, N m", "force and torque, this step"),
    ("trackers", "max_abs", "run_maxabs", ("slots", 3), F8, "N", "max |F_k| since the sample"),
    ("trackers", "max_mag", "run_maxmag", ("slots",), F8, "N", "max |F| since the sample"),
    # --- parameters
    ("params", "pair_table", "ptab", ("mats", "mats", N_PAIR_FIELDS), F8, "SI",
     "pair-parameter rows (_contact.P_*)"),
    ("params", "ints", "ip", (L.N_IP,), I8, "-", "integer parameters (layout.IP_*)"),
    ("params", "floats", "fp", (L.N_FP,), F8, "SI", "float parameters (layout.FP_*)"),
    # --- status
    ("status", "counters", "istat", (L.N_IS,), I8, "-", "status and counters (layout.IS_*)"),
    ("status", "t0", "t0", (1,), F8, "s", "time of step 0"),
    # --- numba backend work space, one row per particle chunk (not saved)
    ("scratch", "wall_load", "wbuf", ("chunks", "slots", 6), F8, "N, N m", "loads per chunk"),
    ("scratch", "disp2", "dchunk", ("chunks",), F8, "m^2", "max squared displacement"),
    ("scratch", "error", "echunk", ("chunks", 3), I8, "-", "first guard trip: code, i, aux"),
    ("scratch", "cand_tri", "sc_t", ("chunks", "maxc"), I4, "-", "touching triangles"),
    ("scratch", "cand_feat", "sc_feat", ("chunks", "maxc"), I4, "-", "closest feature"),
    ("scratch", "cand_order", "sc_key", ("chunks", "maxc"), I8, "-", "order by distance"),
    ("scratch", "cand_keep", "sc_acc", ("chunks", "maxc"), I1, "-", "1 kept after dedup"),
    ("scratch", "cand_point", "sc_q", ("chunks", "maxc", 3), F8, "m", "closest point"),
    ("scratch", "new_wall", "sn_wall", ("chunks", "maxw"), I4, "-", "next wall slots"),
    ("scratch", "new_point", "sn_cp", ("chunks", "maxw", 3), F8, "m", "next contact points"),
    ("scratch", "new_spring", "sn_h", ("chunks", "maxw", 3), F8, "m", "next springs"),
    ("scratch", "contact", "wc", ("chunks", "maxw", 13), F8, "SI",
     "wall contact: point (m), normal, overlap (m), wall velocity (m/s), wall omega (rad/s)"),
    ("scratch", "contact_ids", "wci", ("chunks", "maxw", 3), I4, "-",
     "wall contact: tracker slot, material, part slot"),
    ("scratch", "pair_block", "sc_blk", ("n+1",), I8, "-",
     "starts of the pair pass's colour blocks (forces.colour_blocks)"),
    ("scratch", "pair_sweep", "sc_sweep", (2,), I8, "-",
     "colour blocks (0: per-pair forces, gathered by the particle pass) and threads"),
    # --- tracker samples returned by one kernel call
    ("records", "step", "rec_step", ("records",), I8, "-", "global step of the sample"),
    ("records", "load", "rec_f", ("records", "slots", 6), F8, "N, N m", "force and torque"),
    ("records", "max_abs", "rec_maxabs", ("records", "slots", 3), F8, "N", "interval max |F_k|"),
    ("records", "max_mag", "rec_maxmag", ("records", "slots"), F8, "N", "interval max |F|"),
]

FIELDS: tuple[Field, ...] = tuple(Field(*row) for row in _T)
ENGINE_GROUPS = ("particles", "wall_slots", "pairs", "candidates", "planes", "meshes",
                 "trackers", "params", "status")
BY_KEY = {f.key: f for f in FIELDS}


def group_fields(group: str) -> tuple[Field, ...]:
    """The declared fields of ``group``, in table order."""
    return tuple(f for f in FIELDS if f.group == group)


def _tuple_type(group: str, type_name: str):
    return namedtuple(type_name, [f.name for f in group_fields(group)], module=__name__)


# the group types (module-level names so that numba's cache can pickle them)
Particles = _tuple_type("particles", "Particles")
WallSlots = _tuple_type("wall_slots", "WallSlots")
Pairs = _tuple_type("pairs", "Pairs")
Candidates = _tuple_type("candidates", "Candidates")
Planes = _tuple_type("planes", "Planes")
Meshes = _tuple_type("meshes", "Meshes")
Trackers = _tuple_type("trackers", "Trackers")
Params = _tuple_type("params", "Params")
Status = _tuple_type("status", "Status")
Scratch = _tuple_type("scratch", "Scratch")
Records = _tuple_type("records", "Records")
GROUP_TYPES = {"particles": Particles, "wall_slots": WallSlots, "pairs": Pairs,
               "candidates": Candidates, "planes": Planes, "meshes": Meshes,
               "trackers": Trackers, "params": Params, "status": Status,
               "scratch": Scratch, "records": Records}


def _size(dim, sizes: dict) -> int:
    if isinstance(dim, int):
        return dim
    if dim == "n+1":
        return sizes["n"] + 1
    return sizes[dim]


def allocate(group: str, sizes: dict, **given):
    """Zeroed arrays of ``group`` from the table (dims from ``sizes``); arrays passed in
    ``given`` (by field name) are taken as they are, converted to the declared dtype."""
    out = {}
    for f in group_fields(group):
        if f.name in given:
            out[f.name] = np.ascontiguousarray(given[f.name], dtype=f.dtype)
        else:
            out[f.name] = np.zeros(tuple(_size(d, sizes) for d in f.shape), f.dtype)
    return GROUP_TYPES[group](**out)


def check_group(group: str, arrays, sizes: dict) -> None:
    """Check every array of a group against the table: dtype, C order and shape; unknown
    dimensions are bound by the first array that has them and must then agree."""
    for f, arr in zip(group_fields(group), arrays):
        where = f"{group}.{f.name} ({f.key})"
        if not isinstance(arr, np.ndarray) or arr.dtype != f.dtype:
            got = getattr(arr, "dtype", type(arr).__name__)
            raise SimulationError(f"engine array {where}: dtype {got}, declared "
                                  f"{np.dtype(f.dtype)}")
        if not arr.flags.c_contiguous:
            raise SimulationError(f"engine array {where} is not C-contiguous")
        if arr.ndim != len(f.shape):
            raise SimulationError(f"engine array {where}: {arr.ndim} dimensions, declared "
                                  f"{f.shape}")
        for d, got in zip(f.shape, arr.shape):
            if d == "n+1":
                d, got = "n", got - 1
            if isinstance(d, int) or d in sizes:
                want = d if isinstance(d, int) else sizes[d]
                if got != want:
                    raise SimulationError(f"engine array {where}: shape {arr.shape}, "
                                          f"declared {f.shape} with {d} = {want}")
            else:
                sizes[d] = got


@dataclass
class EngineArrays:
    """The engine state as declared groups of arrays (see the module docstring).

    Attributes are the group named tuples; a group is replaced as a whole
    (:meth:`replace`) when its arrays are re-allocated. :meth:`items` lists every array
    under its checkpoint key.
    """

    particles: Particles
    wall_slots: WallSlots
    pairs: Pairs
    candidates: Candidates
    planes: Planes
    meshes: Meshes
    trackers: Trackers
    params: Params
    status: Status

    @property
    def n_particles(self) -> int:
        return int(self.particles.pos.shape[0])

    def groups(self) -> dict:
        """Group name to named tuple."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def items(self):
        """(checkpoint key, array) of every engine array."""
        for f in FIELDS:
            if f.group in ENGINE_GROUPS:
                yield f.key, getattr(getattr(self, f.group), f.name)

    def by_key(self, key: str) -> np.ndarray:
        """The array stored under checkpoint ``key``."""
        f = BY_KEY[key]
        return getattr(getattr(self, f.group), f.name)

    def replace(self, group: str, **arrays) -> None:
        """Put new arrays (by field name) into ``group``, converted to the declared dtypes."""
        spec = {f.name: f for f in group_fields(group)}
        conv = {k: np.ascontiguousarray(v, dtype=spec[k].dtype) for k, v in arrays.items()}
        setattr(self, group, getattr(self, group)._replace(**conv))

    def replace_by_key(self, key: str, array: np.ndarray) -> None:
        """Put ``array`` in the place of checkpoint ``key`` (a copy, declared dtype)."""
        f = BY_KEY[key]
        self.replace(f.group, **{f.name: np.array(array, dtype=f.dtype, order="C")})

    def sizes(self) -> dict:
        """The dimensions of the arrays (bound by :meth:`validate`)."""
        sizes = {"n": self.n_particles}
        for g in ENGINE_GROUPS:
            check_group(g, getattr(self, g), sizes)
        return sizes

    def validate(self) -> None:
        """Raise :class:`~hislo.errors.SimulationError` naming the first array whose dtype,
        order or shape does not match :data:`FIELDS`."""
        sizes = self.sizes()
        if sizes["rpairs"] not in (1, sizes["pairs"]):
            raise SimulationError(f"engine array pairs.rolling: {sizes['rpairs']} rows, "
                                  f"declared 1 or the pair capacity {sizes['pairs']}")

    @property
    def nbytes(self) -> int:
        return sum(a.nbytes for _k, a in self.items())



def pair_sizes(n: int, cap: int, rolling: bool) -> dict:
    """Dimensions of the pairs group for ``n`` particles and room for ``cap`` pairs."""
    return {"n": n, "pairs": cap, "rpairs": cap if rolling else 1}


def grow_pairs(arrays: EngineArrays, cap: int, rolling: bool) -> None:
    """Re-allocate the pair list with room for ``cap`` pairs, keeping the row starts, the
    partners and the tangential springs (the other pair arrays are rewritten every step
    or rebuild)."""
    pr = arrays.pairs
    new = allocate("pairs", pair_sizes(arrays.n_particles, cap, rolling),
                   row=pr.row, rev_row=pr.rev_row, old_row=pr.old_row,
                   overlap_flag=pr.overlap_flag)
    m = min(pr.partner.shape[0], cap)
    new.partner[:m] = pr.partner[:m]
    new.spring[:m] = pr.spring[:m]
    arrays.pairs = new


def grow_candidates(arrays: EngineArrays, cap: int) -> None:
    """Re-allocate the candidate list with room for ``cap`` entries (contents are
    rewritten by the next rebuild)."""
    arrays.candidates = allocate("candidates", {"n": arrays.n_particles,
                                                "cand": max(cap, 1)},
                                 row=arrays.candidates.row)


def grow_to_requested(arrays: EngineArrays, rolling: bool) -> None:
    """Enlarge the pair and candidate lists to what a rebuild that ran out of room asked
    for (it leaves the counts it needed in ``pairs.old_row[:2]``), with 30 % + 256 entries
    to spare, and validate the arrays. Shared by every backend."""
    need_pairs, need_cand = (int(v) for v in arrays.pairs.old_row[:2])
    if need_pairs > arrays.pairs.partner.shape[0]:
        grow_pairs(arrays, int(need_pairs * 1.3) + 256, rolling)
    if need_cand > arrays.candidates.tri.shape[0]:
        grow_candidates(arrays, int(need_cand * 1.3) + 256)
    arrays.validate()
