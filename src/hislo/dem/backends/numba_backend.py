"""The numba CPU backend: calls :func:`~hislo.dem.backends.numba_cpu.run_steps`."""

from __future__ import annotations

import numpy as np

from hislo.dem.backends import layout as L
from hislo.dem.backends.threads import ThreadChooser, configure_openmp
from hislo.dem.build import allocate_candidates, allocate_pairs

# argument order of numba_cpu.run_steps (before poses) and after
_STATE = ("x v w f tq rad mass invm invI mat pid xref ws_wall ws_cp ws_h prow pnbr phist pF pT "
          "pR rrow ridx pflag orow onbr ohist crow ctri pl_p pl_n pl_mat pl_slot vref vw vreb "
          "vmesh tri_v tri_e e_v tri_mesh tri_part mesh_slot mesh_mat mesh_moving mesh_ref "
          "mesh_pose slot_ref slot_mesh").split()
_AFTER = ("ptab ip fp wbuf dchunk echunk sc_t sc_feat sc_key sc_acc sc_q sn_wall sn_cp sn_h "
          "wc wci wsum run_maxabs run_maxmag").split()


class NumbaBackend:
    """CPU backend (numba ``prange`` threads)."""

    name = "numba"

    def __init__(self):
        self.chooser = None

    def prepare(self, system) -> None:
        # bounded spinning of idle workers and the thread count per call: threads.py
        configure_openmp(system.settings.thread_wait)
        import numba

        if self.chooser is None:
            self.chooser = ThreadChooser(system.settings.n_threads,
                                         numba.config.NUMBA_NUM_THREADS)

    def run(self, system, poses: np.ndarray, n_steps: int, setup: bool) -> tuple[int, int]:
        from hislo.dem.backends.numba_cpu import MODE_RESUME, MODE_RUN, MODE_SETUP, run_steps

        import numba

        self.prepare(system)
        numba.set_num_threads(self.chooser.threads())
        a = system.a
        every = int(a["ip"][L.IP_RECORD_EVERY])
        nrec = n_steps // every + 2
        nslot = a["wsum"].shape[0]
        rec_f = np.zeros((nrec, nslot, 6))
        rec_maxabs = np.zeros((nrec, nslot, 3))
        rec_maxmag = np.zeros((nrec, nslot))
        rec_step = np.zeros(nrec, np.int64)
        mode = MODE_SETUP if setup else MODE_RUN
        done = 0
        while True:
            args = [a[k] for k in _STATE] + [np.ascontiguousarray(poses[done:])] + \
                [a[k] for k in _AFTER]
            status = run_steps(*args, rec_f, rec_maxabs, rec_maxmag, rec_step, a["istat"],
                               n_steps - done, mode)
            k = int(a["istat"][L.IS_REC_COUNT])
            system.log.append_raw(rec_step, rec_f, rec_maxabs, rec_maxmag, k)
            done += int(a["istat"][L.IS_STEPS_DONE])
            if status != L.STATUS_GROW:
                return status, done
            self._grow(system)
            if mode != MODE_SETUP:
                mode = MODE_RESUME

    @staticmethod
    def _grow(system) -> None:
        a = system.a
        need_pairs, need_cand = int(a["orow"][0]), int(a["orow"][1])
        n = a["x"].shape[0]
        if need_pairs > a["pnbr"].shape[0]:
            allocate_pairs(a, n, int(need_pairs * 1.3) + 256, system.settings.rolling)
        if need_cand > a["ctri"].shape[0]:
            allocate_candidates(a, int(need_cand * 1.3) + 256)
