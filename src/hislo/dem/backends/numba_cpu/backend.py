"""The numba CPU backend: owns the per-chunk work space and calls :func:`.driver.run_steps`."""

from __future__ import annotations

import time
from contextlib import nullcontext

import numpy as np

from hislo.dem.backends import layout as L
from hislo.dem.backends.arrays import allocate, check_group, grow_to_requested
from hislo.dem.backends.threads import ThreadChooser, configure_openmp

# the thread count is chosen again after this much wall time [s] (the chooser's own
# shortest sampling window, threads.ThreadChooser.others_busy_cores)
RECHOOSE_S = 0.02


class NumbaBackend:
    """CPU backend (numba ``prange`` threads over fixed particle chunks)."""

    name = "numba"

    def __init__(self):
        self.chooser = None
        self.scratch = None
        self._rolling = False
        self._driver = None
        self._call = None  # driver.run_steps without numba's per-call typing
        self._threads = None  # the chooser's last count and when it was asked [s]
        self._chosen_at = 0.0

    def prepare(self, arrays, settings) -> None:
        """Thread set-up (bounded spinning, thread count per call: threads.py), the
        per-chunk work space, and a check of every array against the declared table.
        Refuses settings this backend cannot honour (a float32 precision, which only the
        warp backend has: settings copied without validation, e.g. ``model_copy``,
        reach here unchecked)."""
        if getattr(settings, "precision", "float64") != "float64":
            from hislo.errors import InputError

            raise InputError("DemSettings.precision", settings.precision,
                             "'float64' on the numba backend",
                             hint="precision='float32' needs backend='warp'")
        configure_openmp(settings.thread_wait)
        import numba

        from hislo.dem.backends.numba_cpu import driver

        self._driver = driver  # run() calls it once per coupling interval: no import there
        if getattr(self, "_call", None) is None:
            self._call = driver.DirectCall(driver.run_steps, 11)
        self._threads = None
        if self.chooser is None:
            self.chooser = ThreadChooser(settings.n_threads, numba.config.NUMBA_NUM_THREADS)
        self._rolling = bool(settings.rolling)
        sizes = arrays.sizes()
        sizes.update(chunks=settings.n_chunks, maxc=settings.max_touching_triangles)
        if self.scratch is None or self.scratch.disp2.shape[0] != settings.n_chunks or \
                self.scratch.cand_tri.shape[1] != sizes["maxc"] or \
                self.scratch.new_wall.shape[1] != sizes["maxw"] or \
                self.scratch.wall_load.shape[1] != sizes["slots"] or \
                self.scratch.pair_block.shape[0] != sizes["n"] + 1:
            self.scratch = allocate("scratch", sizes)
        check_group("scratch", self.scratch, sizes)

    def place_meshes(self, arrays, pose_row: np.ndarray) -> None:
        """Put the moving meshes at ``pose_row`` (n_mesh, 21): vertices, poses, torque points."""
        from hislo.dem.backends.numba_cpu.integration import apply_poses

        apply_poses(np.ascontiguousarray(pose_row), arrays.meshes, arrays.trackers)

    def resident(self, arrays):
        """Nothing to hold: the kernels work on the engine arrays themselves."""
        return nullcontext()

    def run(self, arrays, poses: np.ndarray, n_steps: int, setup: bool, log) -> tuple[int, int]:
        """Advance ``n_steps`` (or only evaluate the forces: ``setup``); tracker samples
        go to ``log``. Returns (status, steps done); lists that are too short are
        enlarged and the run goes on."""
        driver = self._driver
        run_steps, MODE_RESUME, MODE_SETUP = self._call, driver.MODE_RESUME, driver.MODE_SETUP
        self._set_threads()
        every = int(arrays.params.ints[L.IP_RECORD_EVERY])
        nslot = arrays.trackers.load.shape[0]
        rec = self._records(n_steps // every + 2, nslot)
        istat = arrays.status.counters
        mode = MODE_SETUP if setup else driver.MODE_RUN
        done = 0
        while True:
            status = run_steps(arrays.particles, arrays.wall_slots, arrays.pairs,
                               arrays.candidates, arrays.planes, arrays.meshes,
                               arrays.trackers, arrays.params, self.scratch, rec,
                               arrays.status, np.ascontiguousarray(poses[done:]),
                               int(n_steps - done), mode)
            log.append_raw(rec.step, rec.load, rec.max_abs, rec.max_mag,
                           int(istat[L.IS_REC_COUNT]))
            done += int(istat[L.IS_STEPS_DONE])
            if status != L.STATUS_GROW:
                return status, done
            self._grow(arrays)
            if mode != MODE_SETUP:
                mode = MODE_RESUME

    def _set_threads(self) -> None:
        """numba's thread count for the next calls: the chooser's count, asked and set
        again when ``RECHOOSE_S`` of wall time have passed since it was last (a coupled
        run calls once per coupling interval, a fraction of a millisecond: sampling the
        machine and setting numba's count every call cost more than a small bed's step,
        and over so short a window the chooser sees no load,
        :mod:`~hislo.dem.backends.threads`). Code that changes numba's count in between
        changes the speed of this backend's calls for that long, not their results."""
        now = time.monotonic()
        if self._threads is None or now - self._chosen_at >= RECHOOSE_S:
            import numba

            self._threads, self._chosen_at = self.chooser.threads(), now
            numba.set_num_threads(self._threads)
        self.scratch.pair_sweep[1] = self._threads  # over how many threads the pair pass
        # splits each colour's blocks (the sums do not depend on it)

    def _records(self, n: int, nslot: int):
        """The record arrays of one call, re-used while their size fits (a coupled run
        calls once per coupling interval; the log copies what a call wrote)."""
        rec = getattr(self, "_rec", None)
        if rec is None or rec.step.shape[0] != n or rec.load.shape[1] != nslot:
            rec = self._rec = allocate("records", {"records": n, "slots": nslot})
        return rec

    def _grow(self, arrays) -> None:
        grow_to_requested(arrays, self._rolling)
