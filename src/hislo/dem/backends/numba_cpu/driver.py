"""The fused time loop: :func:`run_steps` advances many steps in one compiled call."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hislo.dem.backends.layout import (
    FP_SKIN,
    IP_RECORD_EVERY,
    IS_NREBUILD,
    IS_REC_COUNT,
    IS_STEP,
    IS_STEPS_DONE,
    STATUS_ERROR,
    STATUS_OK,
)
from hislo.dem.backends.numba_cpu.forces import colour_blocks, pair_pass
from hislo.dem.backends.numba_cpu.integration import (
    apply_poses,
    kick_drift,
    mesh_displacement,
    particle_pass,
)
from hislo.dem.backends.numba_cpu.neighbours import rebuild
from hislo.dem.backends.numba_cpu.trackers import first_error, record, reduce_walls

MODE_SETUP = 0
MODE_RUN = 1
MODE_RESUME = 2


@njit(cache=True)
def _largest_displacement(dchunk):
    """Largest particle displacement since the last rebuild [m] (from the chunk maxima)."""
    dp = 0.0
    for c in range(dchunk.shape[0]):
        if dchunk[c] > dp:
            dp = dchunk[c]
    return math.sqrt(dp)


@njit(cache=True)
def _rebuild(p, ws, pr, cd, me, scr, istat, skin):
    """Rebuild the lists (neighbours.rebuild), count it and cut the pair pass's colour
    blocks of the new list (forces.colour_blocks); the rebuild's status."""
    st = rebuild(p, ws, pr, cd, me, skin)
    if st == STATUS_OK:
        istat[IS_NREBUILD] += 1
        colour_blocks(pr, p.pos.shape[0], scr.pair_block, scr.pair_sweep)
    return st


@njit(cache=True)
def _setup(p, ws, pr, cd, pl, me, tr, prm, scr, istat, off):
    """Rebuild the lists and evaluate the forces of the current state (no time passes).

    ``off`` is False, passed in as a run-time value: a constant ``False`` here would make
    numba compile a second specialisation of each pass (``Literal[bool]`` arguments),
    about a minute more of the engine's first compilation."""
    st = _rebuild(p, ws, pr, cd, me, scr, istat, prm.floats[FP_SKIN])
    if st != STATUS_OK:
        return st
    pair_pass(p, pr, prm, scr.pair_block, scr.pair_sweep, off)
    particle_pass(p, ws, pr, cd, pl, me, tr, prm, scr, off, off, off)
    reduce_walls(scr.wall_load, tr.load)
    if first_error(scr.error, istat):
        return STATUS_ERROR
    return STATUS_OK


@njit(cache=True)
def run_steps(p, ws, pr, cd, pl, me, tr, prm, scr, rec, st, poses, n_steps, mode):
    """Advance ``n_steps`` velocity-Verlet steps (or only evaluate forces: ``MODE_SETUP``).

    The arguments are the groups of :mod:`hislo.dem.backends.arrays` (particles, wall
    slots, pairs, candidates, planes, meshes, trackers, params, scratch, records, status).
    On entry in ``MODE_RUN`` the state is (x_n, v_n, F_n); on return it is (x_{n+k},
    v_{n+k}, F_{n+k}) with k = ``istat[IS_STEPS_DONE]``. ``poses[s]`` is the pose of
    every mesh at the end of step s of this call. Returns ``STATUS_OK``, ``STATUS_GROW``
    (lists too short: enlarge and call again with ``MODE_RESUME`` for the remaining
    steps) or ``STATUS_ERROR`` (a guard tripped: ``istat[IS_ERR_*]``).
    """
    istat = st.counters
    skin = prm.floats[FP_SKIN]
    istat[IS_STEPS_DONE] = 0
    istat[IS_REC_COUNT] = 0
    # the passes' flags as run-time booleans (not literals): one compiled version of each
    # pass serves the set-up and the steps
    running = mode != MODE_SETUP
    if not running:
        return _setup(p, ws, pr, cd, pl, me, tr, prm, scr, istat, running)
    dchunk = scr.disp2
    if mode == MODE_RUN:
        kick_drift(p, prm.floats, dchunk)
    for s in range(n_steps):
        apply_poses(poses[s], me, tr)
        dp = _largest_displacement(dchunk)
        dm = mesh_displacement(me)
        if 2.0 * dp > skin or dp + dm > skin or (mode == MODE_RESUME and s == 0):
            status = _rebuild(p, ws, pr, cd, me, scr, istat, skin)
            if status != STATUS_OK:
                istat[IS_STEPS_DONE] = s
                return status
            dchunk[:] = 0.0
        pair_pass(p, pr, prm, scr.pair_block, scr.pair_sweep, running)
        particle_pass(p, ws, pr, cd, pl, me, tr, prm, scr, running, s < n_steps - 1, running)
        reduce_walls(scr.wall_load, tr.load)
        istat[IS_STEP] += 1
        istat[IS_STEPS_DONE] = s + 1
        record(tr, rec, istat, prm.ints[IP_RECORD_EVERY])
        if first_error(scr.error, istat):
            return STATUS_ERROR
    return STATUS_OK


class DirectCall:
    """A compiled function called without numba's type resolution of every call.

    Calling a numba dispatcher types every argument first: for the eleven array groups
    of :func:`run_steps` (named tuples of about 70 arrays) that costs about 15 µs a call,
    as much as a step of a small bed, and a coupled run (:mod:`hislo.dem.coupled`) calls
    once per coupling interval. The groups are immutable tuples of arrays whose types
    cannot change, so the compiled entry point numba would choose is found once for the
    groups (by identity, kept referenced) and the type of the other array arguments, and
    called directly; anything not found (not yet compiled, other types, another numba)
    goes through the dispatcher as before. Same compiled code, same results.

    Parameters
    ----------
    dispatcher : numba dispatcher
    n_groups : int
        How many leading arguments are array groups (named tuples of arrays).
    """

    def __init__(self, dispatcher, n_groups: int):
        self.dispatcher = dispatcher
        self.n_groups = n_groups
        self._key = None
        self._groups = None
        self._entry = None

    def __call__(self, *args):
        k = self.n_groups
        key = (*map(id, args[:k]), *map(_type_key, args[k:]))
        if key != self._key:
            entry = self._entry_point(args)
            if entry is None and not getattr(self.dispatcher, "overloads", None):
                return self.dispatcher(*args)  # compiles (or loads) it: look again next call
            self._key, self._groups, self._entry = key, args[:k], entry
        if self._entry is None:
            return self.dispatcher(*args)
        return self._entry(*args)

    def _entry_point(self, args):
        """The compiled entry point for exactly these argument types, or None."""
        try:
            sig = tuple(self.dispatcher.typeof_pyval(a) for a in args)
            return self.dispatcher.overloads[sig].entry_point
        except (AttributeError, KeyError, TypeError, ValueError):
            return None


# the array flags numba's type of an array depends on (layout, alignment, read-only):
# NPY_ARRAY_C_CONTIGUOUS, _F_CONTIGUOUS, _ALIGNED, _WRITEABLE
_TYPE_FLAGS = 0x0001 | 0x0002 | 0x0100 | 0x0400


def _type_key(a):
    """What numba's type of an argument depends on: an array's dtype, dimensions and
    flags; the Python type of anything else."""
    if isinstance(a, np.ndarray):
        return type(a), a.dtype.num, a.ndim, a.flags.num & _TYPE_FLAGS
    return type(a)
