"""The NVIDIA Warp backend: :class:`WarpBackend` (``DemSettings(backend="warp")``).

The per-step passes run as Warp kernels (:mod:`.kernels`) on ``DemSettings.device``
("cpu": Warp's CPU device, whose arrays alias the engine arrays with no copy; "cuda": the
first GPU, device copies of the groups, copied back at the end of every ``run``), in the
float type of ``DemSettings.precision`` (float32: device copies in float32 on either
device; :mod:`.modules`). The neighbour-list rebuild (cell sort, half pair list,
tangential-history carry-over, reverse index, triangle candidates) runs on the device
(:class:`.rebuild.DeviceRebuild`, :attr:`WarpBackend.device_rebuild`) or is the shared
host routine :func:`hislo.dem.backends.numba_cpu.neighbours.rebuild` on the engine arrays;
both give the numba backend's lists, particle order and so its sums, and a checkpoint is
backend-neutral. A feature the backend lacks raises :class:`~hislo.errors.InputError`
(:func:`unsupported`).
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from hislo.dem.backends import layout as L
from hislo.dem.backends.arrays import allocate, grow_to_requested
from hislo.errors import InputError

_NOT_YET = "the warp backend does not support it yet; use backend='numba'"

#: the groups the kernels change: copied to the device before a run and back after it
#: (between the runs of a coupling loop only trackers and status: WarpBackend.resident)
STATE_GROUPS = ("particles", "wall_slots", "pairs", "candidates", "meshes", "trackers",
                "status")


def _refuse(field: str, value, allowed: str) -> None:
    raise InputError(field, value, allowed, hint=_NOT_YET)


def unsupported(arrays, settings) -> None:
    """Raise :class:`InputError` for a feature the warp backend does not have yet (none
    of the engine arrays' features today; the coupled bodies of the co-simulation issue
    will be checked here when they land)."""
    if settings.contact_model not in ("linear", "hertz_mindlin"):
        _refuse("DemSettings.contact_model", settings.contact_model,
                "'linear' or 'hertz_mindlin' on warp")


def _warp(device: str):
    """Import and initialise Warp; the Warp device for ``device`` ("cpu" or "cuda")."""
    try:
        import warp as wp
    except ImportError as exc:  # optional dependency
        raise InputError("DemSettings.backend", "warp", "a backend whose package is installed",
                         hint="pip install 'hislo[gpu]' (warp-lang)") from exc
    wp.config.quiet = True  # warp-lang < 1.10
    if hasattr(wp, "LOG_WARNING"):
        wp.config.log_level = wp.LOG_WARNING
    if device == "cpu":
        _init_without_driver_notice(wp)
    else:
        wp.init()
    if device == "cuda" and not wp.is_cuda_available():
        raise InputError("DemSettings.device", "cuda", "'cpu' (no CUDA GPU is available "
                         "to Warp on this machine)",
                         hint="run with device='cpu' or on a machine with an NVIDIA GPU")
    return wp, wp.get_device("cuda:0" if device == "cuda" else "cpu")


#: what Warp's native library prints on every machine without an NVIDIA driver
_NO_DRIVER = "Could not find or load the NVIDIA CUDA driver"


def _init_without_driver_notice(wp) -> None:
    """``wp.init()`` for the CPU device, without the line Warp's native code prints on a
    machine with no NVIDIA driver ("GPU execution will not be available": true, and
    nothing a run on the CPU device needs to hear). Warp writes it to the process's
    standard error itself, so that is caught around the call; anything else it writes
    there is passed on."""
    import os
    import sys
    import tempfile

    try:  # (wp.init() again once initialised does nothing and prints nothing)
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no real standard error: no filter
        wp.init()
        return
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            wp.init()
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        tmp.seek(0)
        text = tmp.read().decode(errors="replace")
    rest = [line for line in text.splitlines() if _NO_DRIVER not in line]
    if rest:
        sys.stderr.write("\n".join(rest) + "\n")


_WP_TYPES = {np.dtype(np.float64): "float64", np.dtype(np.float32): "float32",
             np.dtype(np.int64): "int64",
             np.dtype(np.int32): "int32", np.dtype(np.int8): "int8"}


class WarpBackend:
    """DEM backend on NVIDIA Warp kernels (CPU device or a CUDA GPU)."""

    name = "warp"
    #: keep separate device copies on the CPU device too, as on a GPU (tests the copies)
    copies_on_cpu = False
    #: neighbour-list rebuild on the device (:class:`.rebuild.DeviceRebuild`): None = on
    #: "cuda" only (on the CPU device the host routine is the faster: numba threads);
    #: True forces it on the CPU device too (tests), False forces the host routine
    device_rebuild: bool | None = None
    #: particles per chunk of the tracker-load sums (one thread a chunk), at least
    #: DemSettings.n_chunks chunks: None = 1024 on "cuda" (numba's 16 chunks would leave a
    #: GPU 16 threads of 6e4 particles each at 1e6 particles) and numba's n_chunks chunks
    #: on the CPU device (its order of the sums)
    tracker_chunk: int | None = None

    def __init__(self):
        self._alias = False
        self.wp = None
        self.device = None
        self.dev = None
        self._n = None
        self._host = {}
        self._views = {}
        self.K = None
        self.rebuilder = None
        self.precision = "float64"
        self._resident = False
        self._stale = False  # the device holds state the engine arrays do not have yet
        self._cmds = {}  # recorded launches of the current views (see _go)
        self._buf_cmds = {}  # the same, of the record and pose buffers (_record_buffers)
        self._recbuf = None  # ((rows, slots), host records, their device views)
        self._posebuf = None  # (host poses, their device view)

    # ------------------------------------------------------------------ interface
    def prepare(self, arrays, settings) -> None:
        """Check the features, initialise Warp on ``settings.device``, make device views
        of the engine groups and the per-particle work space."""
        self._sync(arrays)
        self._recbuf = self._posebuf = None
        unsupported(arrays, settings)
        device = getattr(settings, "device", "cpu")  # settings pickled before the field
        self.precision = getattr(settings, "precision", "float64")
        self.wp, self.dev = _warp(device)
        self.device = device
        self._alias = (device == "cpu" and not self.copies_on_cpu
                       and self.precision == "float64")
        from hislo.dem.backends.warp import modules

        self.K, rebuild = modules.load(self.precision)
        on_device = self.device_rebuild
        if on_device is None:
            on_device = device == "cuda"
        self.rebuilder = rebuild.DeviceRebuild(self) if on_device else None
        self._rolling = bool(settings.rolling)
        arrays.validate()
        self._n = arrays.n_particles
        per = self.tracker_chunk or (1024 if device == "cuda" else None)
        self.n_chunks = settings.n_chunks
        if per is not None:
            self.n_chunks = max(self.n_chunks, -(-self._n // per))
        self._upload(arrays)

    def place_meshes(self, arrays, pose_row) -> None:
        """Put the moving meshes at ``pose_row`` (n_mesh, 21): vertices, poses, torque
        points (on the host arrays, the shared routine; copied to a GPU if prepared)."""
        from hislo.dem.backends.numba_cpu.integration import apply_poses

        self._sync(arrays)
        apply_poses(np.ascontiguousarray(pose_row), arrays.meshes, arrays.trackers)
        if self._views:
            self._to_device(arrays, ("meshes", "trackers"))

    @contextmanager
    def resident(self, arrays):
        """Keep the state on the device between the runs inside this context (a GPU, or
        ``copies_on_cpu``): each run copies in only the status and copies back only the
        trackers and the status, what the system's coupling loop reads between its
        intervals; the rest is copied back on leaving (or at a guard trip). Without it a
        coupled run with one-step intervals would copy every group both ways at every
        step. On the CPU device the arrays are the engine arrays: nothing to hold."""
        if self._alias or self._resident:
            yield
            return
        self._resident = True
        try:
            yield
        finally:
            self._resident = False
            self._sync(arrays)

    def _sync(self, arrays) -> None:
        """Bring the engine arrays up to the device's state if they are behind it."""
        if self._stale:
            self._to_host(arrays, STATE_GROUPS)
            self._stale = False

    def run(self, arrays, poses, n_steps: int, setup: bool, log) -> tuple[int, int]:
        """Advance ``n_steps`` velocity-Verlet steps (or only evaluate forces: ``setup``);
        tracker samples go to ``log``. Returns (status, steps done)."""
        K = self.K
        every = int(arrays.params.ints[L.IP_RECORD_EVERY])
        nslot = arrays.trackers.load.shape[0]
        rec, rv = self._record_buffers(n_steps // every + 2, nslot)
        istat = arrays.status.counters
        istat[L.IS_STEPS_DONE] = 0
        istat[L.IS_REC_COUNT] = 0
        # the host arrays are the state between runs (the system may change them, or put
        # new arrays into a group: then new views), except inside `resident`, where the
        # device keeps the state and the host resets only the status counters
        replaced = [g for g in self._host if self._host[g] is not getattr(arrays, g)]
        if replaced:
            if self._stale:
                self._to_host(arrays, [g for g in STATE_GROUPS if g not in replaced])
                self._stale = False
            self._upload(arrays)
        self._to_device(arrays, ("status",) if self._stale else STATE_GROUPS)
        status = self._rebuild(arrays) if setup else self._loop(arrays, K, poses, n_steps, rv)
        if setup:
            self._forces(K, False, False, False)
            self._reduce(K)
            status = L.STATUS_ERROR if self._first_error(arrays) else status
        if self._resident and status != L.STATUS_ERROR:
            self._to_host(arrays, ("trackers", "status"))
            self._stale = True
        else:
            self._to_host(arrays, STATE_GROUPS)
            self._stale = False
        self._records_to_host(rec, rv)
        if status == L.STATUS_ERROR:
            self._first_error(arrays)
        log.append_raw(rec.step, rec.load, rec.max_abs, rec.max_mag,
                       int(istat[L.IS_REC_COUNT]))
        return status, int(istat[L.IS_STEPS_DONE])

    # ------------------------------------------------------------------ time loop
    def _loop(self, arrays, K, poses, n_steps: int, rv) -> int:
        """The time loop (numba_cpu.driver.run_steps, MODE_RUN)."""
        wp = self.wp
        skin = float(arrays.params.floats[L.FP_SKIN])
        every = wp.int64(int(arrays.params.ints[L.IP_RECORD_EVERY]))
        n = self._n
        self._work["dmax"].zero_()
        self._go("kick_drift", K.kick_drift, n,
                 lambda: [self.g["p"], self.g["prm"], self.g["wk"]])
        moving = bool(np.any(arrays.meshes.moving)) and arrays.meshes.vert.shape[0] > 0
        pv = self._pose_view(poses) if moving else None
        wk = self._work
        dp2 = float(wk["dmax"].numpy()[0]) if n else 0.0
        for s in range(n_steps):
            dm = self._move_meshes(K, pv, s) if moving else 0.0
            dp = float(np.sqrt(dp2))
            if 2.0 * dp > skin or dp + dm > skin:
                st = self._rebuild(arrays)
                if st != L.STATUS_OK:
                    return st
            self._forces(K, True, s < n_steps - 1, True)
            self._reduce(K)
            tr = self._views["trackers"]
            self._go("finish_step", K.finish_step, 1,
                     lambda: [tr["load"], tr["max_abs"], tr["max_mag"],
                              self._views["status"]["counters"], every, s + 1,
                              rv["step"], rv["load"], rv["max_abs"], rv["max_mag"]],
                     params=((4, every), (5, s + 1)), buffers=True)
            # the one read of a step (a view on the CPU device, two numbers from a GPU):
            # the largest squared move since the rebuild and the guard flag
            self._go("step_flags", K.step_flags, 1, lambda: [self.g["wk"], wk["flags"]])
            flags = wk["flags"].numpy()
            if flags[1] != 0:
                return L.STATUS_ERROR
            dp2 = float(flags[0]) if n else 0.0
        return L.STATUS_OK

    def _move_meshes(self, K, pv, s: int) -> float:
        """Moving meshes at pose row s; their largest vertex move since the rebuild [m]."""
        tr = self._views["trackers"]
        self._go("set_poses", K.set_poses, 1,
                 lambda: [self.g["me"], pv, s, tr["ref_point"], tr["mesh"]],
                 params=((2, s),), buffers=True)
        vd = self._work["vdisp2"]
        self._work["vmax"].zero_()
        self._go("move_vertices", K.move_vertices, vd.shape[0],
                 lambda: [self.g["me"], self.g["wk"]])
        return float(np.sqrt(self._work["vmax"].numpy()[0]))

    def _go(self, key, kernel, dim: int, inputs, params=(), buffers: bool = False) -> None:
        """Launch ``kernel`` over ``dim`` threads as a recorded launch (``wp.Launch``):
        its arguments are packed once, when it is first needed, and the launch replayed
        afterwards with only ``params`` ((index, value): the step) set again; Warp's
        packing of every argument at every launch was most of a small bed's step.
        ``inputs`` is a function giving the argument list (called only to record).
        Recorded launches hold the device arrays and structs of the moment: they are
        dropped when the views change (``_structs``), and the ``buffers`` ones, which hold
        the record and pose buffers, also when those are made anew."""
        if dim == 0:
            return
        cache = self._buf_cmds if buffers else self._cmds
        cmd = cache.get(key)
        if cmd is None:
            cmd = self.wp.launch(kernel, dim=dim, inputs=inputs(), device=self.dev,
                                 record_cmd=True)
            cache[key] = cmd
        else:
            for i, v in params:
                cmd.set_param_at_index(i, v)
        cmd.launch()

    def _forces(self, K, do_kick: bool, do_next: bool, upd: bool) -> None:
        g = self.g
        self._work["dmax"].zero_()
        self._work["tripped"].zero_()
        self._go(("pair_pass", upd), K.pair_pass, self._n,
                 lambda: [g["p"], g["pr"], g["prm"], int(upd)])
        self._go(("particle_pass", do_kick, do_next, upd), K.particle_pass, self._n,
                 lambda: [g["p"], g["pr"], g["wl"], g["me"], g["prm"], g["wk"],
                          int(do_kick), int(do_next), int(upd)])

    def _reduce(self, K) -> None:
        self._go("chunk_walls", K.chunk_walls, self.n_chunks, lambda: [self.g["wk"]])
        load = self._views["trackers"]["load"]
        self._go("reduce_walls", K.reduce_walls, load.shape[0] * 6,
                 lambda: [self.g["wk"], load])

    # ------------------------------------------------------------------ rebuild
    def _rebuild(self, arrays) -> int:
        """Rebuild the lists on the device or on the host. Returns ``STATUS_OK``."""
        skin = float(arrays.params.floats[L.FP_SKIN])
        if self.rebuilder is not None:
            status = self.rebuilder(arrays, skin)
        else:
            status = self._host_rebuild(arrays, skin)
        self._work["disp2"].zero_()
        self._work["dmax"].zero_()
        return status

    def _host_rebuild(self, arrays, skin: float) -> int:
        """Host rebuild of the lists (shared with the numba backend); lists that are too
        short are enlarged and the rebuild repeated."""
        from hislo.dem.backends.numba_cpu.neighbours import rebuild

        groups = ("particles", "wall_slots", "pairs", "candidates", "meshes", "status")
        self._to_host(arrays, groups)
        while rebuild(arrays.particles, arrays.wall_slots, arrays.pairs, arrays.candidates,
                      arrays.meshes, skin) == L.STATUS_GROW:
            grow_to_requested(arrays, self._rolling)
        arrays.status.counters[L.IS_NREBUILD] += 1
        self._upload(arrays, groups, keep_work=True)
        return L.STATUS_OK

    # ------------------------------------------------------------------ errors, displacements
    def _first_error(self, arrays) -> bool:
        """Copy the first guard trip (in particle order) to the status; True if one."""
        err = self.g["wk"].err.numpy()
        hit = np.flatnonzero(err[:, 0]) if err.size else []
        if len(hit) == 0:
            return False
        code, i, aux = (int(v) for v in err[hit[0]])
        st = arrays.status.counters
        st[L.IS_ERR_CODE], st[L.IS_ERR_INDEX], st[L.IS_ERR_AUX] = code, i, aux
        return True

    # ------------------------------------------------------------------ device copies
    def _array(self, a: np.ndarray):
        """A Warp array of ``a``: an alias on the CPU device, a copy on a GPU (float
        arrays in the float type of the precision)."""
        wp = self.wp
        if self._alias:
            return wp.array(a, dtype=getattr(wp, _WP_TYPES[a.dtype]), device=self.dev,
                            copy=False)
        a = self._device_dtype(a)
        return wp.array(a, dtype=getattr(wp, _WP_TYPES[a.dtype]), device=self.dev)

    def _device_dtype(self, a: np.ndarray) -> np.ndarray:
        """``a`` as the device holds it: float64 arrays in float32 in that precision."""
        if self.precision == "float32" and a.dtype == np.float64:
            return np.ascontiguousarray(a, dtype=np.float32)
        return a

    def _upload(self, arrays, groups=None, keep_work: bool = False) -> None:
        """Device views of the engine groups (all, or ``groups``) and the structs."""
        groups = groups or ("particles", "wall_slots", "pairs", "candidates", "planes",
                            "meshes", "trackers", "params", "status")
        for gname in groups:
            grp = getattr(arrays, gname)
            self._host[gname] = grp
            self._views[gname] = {k: self._array(v) for k, v in grp._asdict().items()}
        if not keep_work:
            self._make_work(arrays)
        self._structs()

    def _make_work(self, arrays) -> None:
        """The per-particle work space (``kernels.WorkGroup``): contact rows of the step,
        touching triangles (``max_touching_triangles`` a particle), chunk loads."""
        n = arrays.n_particles
        maxw = arrays.wall_slots.wall.shape[1]
        maxc = int(arrays.params.ints[L.IP_MAXC])
        self._work_np = {"new_part": np.full((n, maxw), -1, np.int32),
                         "sc_t": np.zeros((n, maxc), np.int32),
                         "sc_key": np.zeros((n, maxc), np.int32),
                         "sc_acc": np.zeros((n, maxc), np.int32),
                         "sc_q": np.zeros((n, maxc, 3)),
                         "vdisp2": np.zeros(arrays.meshes.vert.shape[0]),
                         "disp2": np.zeros(n), "err": np.zeros((n, 3), np.int64),
                         "dmax": np.zeros(1), "vmax": np.zeros(1),
                         "tripped": np.zeros(1, np.int32), "flags": np.zeros(2),
                         "new_wall": np.full((n, maxw), -1, np.int32),
                         "new_point": np.zeros((n, maxw, 3)),
                         "new_spring": np.zeros((n, maxw, 3)),
                         "load": np.zeros((n, maxw, 6)),
                         "wall_load": np.zeros((self.n_chunks,
                                                arrays.trackers.load.shape[0], 6))}
        self._work = {k: self._array(v) for k, v in self._work_np.items()}

    def _structs(self) -> None:
        K = self.K
        v = self._views
        self._cmds = {}  # recorded launches hold the old arrays
        self._buf_cmds = {}
        self.g = {"p": _fill(K.ParticleGroup, v["particles"]),
                  "pr": _fill(K.PairGroup, v["pairs"]),
                  "prm": _fill(K.ParamGroup, v["params"]),
                  "wk": _fill(K.WorkGroup, self._work)}
        wl = K.WallGroup()
        for k in ("point", "normal", "material", "slot"):
            setattr(wl, k, v["planes"][k])
        wl.ws_wall = v["wall_slots"]["wall"]
        wl.ws_point = v["wall_slots"]["point"]
        wl.ws_spring = v["wall_slots"]["spring"]
        wl.ref_point = v["trackers"]["ref_point"]
        self.g["wl"] = wl
        me = K.MeshGroup()
        for k in K.MeshGroup.vars:
            if not k.startswith("cand_"):
                setattr(me, k, v["meshes"][k])
        me.cand_row = v["candidates"]["row"]
        me.cand_tri = v["candidates"]["tri"]
        self.g["me"] = me

    def _to_host(self, arrays, groups) -> None:
        """Copy device groups back into the engine arrays (no-op on the CPU device)."""
        if self._alias:
            return
        for gname in groups:
            grp = getattr(arrays, gname)
            for k, dev in self._views[gname].items():
                getattr(grp, k)[...] = dev.numpy()

    def _to_device(self, arrays, groups) -> None:
        """Copy engine groups to the device (no-op on the CPU device)."""
        if self._alias:
            return
        for gname in groups:
            grp = getattr(arrays, gname)
            for k, dev in self._views[gname].items():
                dev.assign(self._device_dtype(getattr(grp, k)))

    def _records(self, rec) -> dict:
        return {k: self._array(v) for k, v in rec._asdict().items()}

    def _record_buffers(self, rows: int, nslot: int):
        """The run's record arrays (host) and their device views, kept from the last run
        of the same size (a coupled run's intervals: one size); the kernels write only
        the rows they count, and ``log.append_raw`` copies those."""
        key = (rows, nslot)
        if self._recbuf is None or self._recbuf[0] != key:
            rec = allocate("records", {"records": rows, "slots": nslot})
            self._recbuf = (key, rec, self._records(rec))
            self._buf_cmds = {}
        return self._recbuf[1], self._recbuf[2]

    def _pose_view(self, poses):
        """The device view of the run's mesh poses (n_steps, n_mesh, 21), in a buffer kept
        from the last run of the same shape (filled in place: the recorded launch of
        ``set_poses`` keeps pointing at it)."""
        poses = np.ascontiguousarray(poses, dtype=np.float64)
        if self._posebuf is None or self._posebuf[0].shape != poses.shape:
            host = poses.copy()
            self._posebuf = (host, self._array(host))
            self._buf_cmds = {}
        elif self._alias:
            np.copyto(self._posebuf[0], poses)
        else:
            self._posebuf[1].assign(self._device_dtype(poses))
        return self._posebuf[1]

    def _records_to_host(self, rec, rv) -> None:
        if self._alias:
            return
        for k, dev in rv.items():
            getattr(rec, k)[...] = dev.numpy()


def _fill(struct_type, views: dict):
    """A struct of ``struct_type`` whose fields are the group's device views (by name)."""
    inst = struct_type()
    for k in struct_type.vars:
        setattr(inst, k, views[k])
    return inst
