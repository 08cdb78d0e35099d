"""How many worker threads a CPU run uses, chosen from the cores the machine has free.

The kernels meet at two barriers a step (:mod:`hislo.dem.backends.numba_cpu`). A worker
that sleeps at a barrier costs tens of microseconds to wake up on a virtual machine, which
is a quarter of a step of a 4,000-sphere bed; a worker that spins is woken at once but, if
another process holds the core it needs, the whole step waits for the scheduler. So:

* workers spin for a bounded time before sleeping (``thread_wait="bounded"``, the default,
  libgomp's ``GOMP_SPINCOUNT``): on free cores as fast as spinning for ever, and they go to
  sleep when the machine is busy;
* with ``n_threads=None`` the number of threads is re-chosen before every kernel call
  (``steps_per_call`` steps; at most every 20 ms, ``numba_cpu.backend.RECHOOSE_S``: a
  coupled run calls once per coupling interval) from the CPU time the *other* processes
  of the machine used since the previous choice (``/proc/stat`` less this process's own
  CPU time): a core that another process keeps busy is not given a thread. Processes
  at a positive nice level are not counted (they yield their core to ours).

Results do not depend on the number of threads (fixed chunks, reductions in chunk order:
tested), so changing it between calls changes only the speed. BENCHMARKS.md has the
figures behind these choices.
"""

from __future__ import annotations

import os
import time

# libgomp spin iterations before a waiting worker sleeps: ~10-50 us on the 2-vCPU machine of
# BENCHMARKS.md; 3,000 to 3,000,000 gave the same speed on free cores (12.7-13.6 M
# particle-steps/s against 8.1 for sleeping at once)
BOUNDED_SPIN_COUNT = "30000"

# a thread is given up when other processes keep more than this fraction of a core busy
_BUSY_SHARE = 0.35


def configure_openmp(thread_wait: str) -> None:
    """Set the OpenMP wait policy before numba starts its thread pool (values set by the
    user in the environment are kept)."""
    if "OMP_WAIT_POLICY" in os.environ or "GOMP_SPINCOUNT" in os.environ:
        return
    if thread_wait == "bounded":
        os.environ["GOMP_SPINCOUNT"] = BOUNDED_SPIN_COUNT
    else:
        os.environ["OMP_WAIT_POLICY"] = thread_wait.upper()


def _busy_jiffies() -> tuple[int, int] | None:
    """(busy jiffies at nice 0 incl. steal, busy jiffies of niced processes) of all CPUs."""
    try:
        with open("/proc/stat") as fh:
            fields = fh.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != "cpu" or len(fields) < 9:
        return None
    user, nice, system, _idle, _iowait, irq, softirq, steal = (int(v) for v in fields[1:9])
    # user includes guest time on Linux; guest is not added again
    return user + system + irq + softirq + steal, nice


class ThreadChooser:
    """Chooses the thread count of each kernel call (see the module docstring).

    Parameters
    ----------
    fixed : int or None
        A fixed thread count (``DemSettings.n_threads``); ``None`` adapts.
    available : int
        Threads numba may use (``numba.config.NUMBA_NUM_THREADS``).
    """

    def __init__(self, fixed: int | None, available: int):
        self.fixed = fixed
        self.available = max(1, int(available))
        try:
            self._ncpu = len(os.sched_getaffinity(0))
        except (AttributeError, OSError):
            self._ncpu = os.cpu_count() or 1
        self._tick = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
        self._last = None
        self.history: list[int] = []

    def _sample(self):
        busy = _busy_jiffies()
        if busy is None:
            return None
        return time.monotonic(), time.process_time(), busy

    def others_busy_cores(self, now, last) -> float:
        """Cores kept busy by other (not niced) processes between two samples."""
        (t1, c1, (b1, n1)), (t0, c0, (b0, n0)) = now, last
        wall = t1 - t0
        if wall <= 0.02:
            return 0.0
        busy_s = (b1 - b0) / self._tick
        if os.getpriority(os.PRIO_PROCESS, 0) > 0:  # we run niced: our time is in "nice"
            busy_s += (n1 - n0) / self._tick
        return max(0.0, (busy_s - (c1 - c0)) / wall)

    def threads(self) -> int:
        """Threads for the next call; samples the machine since the previous call."""
        if self.fixed is not None:
            n = min(self.fixed, self.available)
        else:
            now = self._sample()
            n = min(self.available, self._ncpu)
            if now is not None and self._last is not None:
                others = self.others_busy_cores(now, self._last)
                n = max(1, min(n, int(self._ncpu - others + (1.0 - _BUSY_SHARE))))
            self._last = now
        self.history.append(n)
        return n
