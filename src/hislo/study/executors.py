"""Executors: where the cases of a sweep are computed (serial, processes, dask.distributed).

Every executor runs the same top-level function on the same payloads and yields
``(index, outcome)`` pairs as the cases finish, in any order; the sweep sorts them. An
``outcome`` is a plain dict (picklable, JSON-ready)::

    {"ok": True, "value": <function result>, "worker_s": 0.12}
    {"ok": False, "error_type": "ClearanceError", "error": "<message>",
     "hislo_error": True, "worker_s": 0.01}

so a case that raises never stops the sweep: the sweep decides whether to retry it. A
worker that dies (out of memory, killed) is reported as a failed outcome of the cases it
held (``error_type = "WorkerLost"``).

The executor is chosen explicitly (no global settings): ``make_executor("dask",
workers=2, scheduler=None)``. Heavy libraries (dask.distributed) are imported only when
that executor is made.

Interrupts: Ctrl-C (SIGINT) and SIGTERM stop a sweep at once. The parent decides: the
workers of the ``processes`` pool ignore SIGINT (a Ctrl-C reaches the whole process group),
SIGTERM in the parent is raised as :class:`Terminated` (a KeyboardInterrupt), and leaving
the executor on any exception cancels what is queued and ends the workers there and then
(the checkpoint already holds every finished case). No worker outlives its parent, even
one killed with SIGKILL: on Linux a worker asks the kernel for SIGKILL when its parent
dies (``prctl(PR_SET_PDEATHSIG)``), and on every platform a watchdog thread in the
worker ends it when its parent process is gone.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from hislo.errors import HisloError, InputError

_EXECUTORS: dict[str, type] = {}


def register_executor(cls):
    """Class decorator adding an executor under ``cls.name``.

    The class declares ``name``, ``summary`` (one line for the CLI help) and a
    ``from_options(workers, scheduler)`` constructor; instances are context managers with
    ``workers`` and ``map_unordered(fn, items)``.
    """
    if not (isinstance(getattr(cls, "name", None), str) and cls.name
            and callable(getattr(cls, "from_options", None))
            and isinstance(getattr(cls, "summary", None), str)):
        raise TypeError(f"executor {cls.__name__} must declare name, summary, from_options")
    cls.kind = "executor"
    _EXECUTORS[cls.name] = cls
    return cls


def available_executors() -> list[str]:
    """Names of the registered executors, in registration order (serial first)."""
    return list(_EXECUTORS)


def executors_help() -> str:
    """One line per executor for the CLI help (from the registry)."""
    return "; ".join(f"{c.name}: {c.summary}" for c in _EXECUTORS.values())

Outcome = dict[str, Any]


def chain_holds(exc: BaseException | None, kind: type[BaseException]) -> bool:
    """Whether an exception of ``kind`` is ``exc`` or in its chain of causes and contexts
    (each link followed once, so a cyclic chain ends)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, kind):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _interrupted(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt is in the exception's chain (numba reports a Ctrl-C
    that arrives inside a kernel as ``SystemError: ... returned a result with an exception
    set``, with the KeyboardInterrupt as its context): such a case is stopped by the user,
    not failed, and must not be retried."""
    return chain_holds(exc, KeyboardInterrupt)


class Terminated(KeyboardInterrupt):
    """SIGTERM received: stop like a Ctrl-C (the command line exits with 143, not 130)."""

    signal_number = signal.SIGTERM


def _raise_terminated(signum, frame):
    raise Terminated(f"signal {signum} (SIGTERM) received")


def terminate_as_interrupt() -> Callable | int | None:
    """Make SIGTERM raise :class:`Terminated` in the main thread; returns the previous
    handler (None where signals cannot be set: not the main thread)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _raise_terminated)


#: how often a worker's watchdog checks that its parent is alive [s]
PARENT_CHECK_S = 0.5


def _worker_init(parent_pid: int) -> None:
    """Initializer of each ``processes`` worker: only the parent decides about interrupts
    (SIGINT ignored, SIGTERM kills), and the worker dies with its parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # blocked by the parent while it spawned us
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    _die_with_parent(parent_pid)


def _die_with_parent(parent_pid: int) -> None:
    """SIGKILL from the kernel when the parent dies (Linux), and a watchdog thread that
    ends this process once the parent is gone (the portable fallback)."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            pr_set_pdeathsig = 1
            ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL))
        except (OSError, AttributeError):  # pragma: no cover  (no libc prctl): watchdog only
            pass
    if os.getppid() != parent_pid:  # the parent died before the request was made
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                     name="hislo-parent-watchdog").start()


def _watch_parent(parent_pid: int, period_s: float = PARENT_CHECK_S) -> None:
    while os.getppid() == parent_pid:
        time.sleep(period_s)
    os._exit(1)  # orphaned: the parent is gone, nobody collects this worker's results


def run_case(fn: Callable[[Any], Any], payload: Any) -> Outcome:
    """Call ``fn(payload)`` and turn the result or the exception into an outcome dict.

    Runs on the worker; it is a top-level function so that every executor can ship it.
    The case runs with single-threaded BLAS/OpenMP (threadpoolctl) in every executor: a
    matrix product summed by 2 threads differs in the last bits from one summed by 1, and
    dask's workers are single-threaded by default, so this is what makes the tables of
    the serial, processes and dask executors identical, as a rule bit for bit (once, in
    CI, a fresh dask worker rounded one figure in its last bit otherwise; docs/study.md)
    (and it avoids
    oversubscribing the cores when several workers run).
    """
    t0 = time.perf_counter()
    try:
        with _single_threaded():
            value = fn(payload)
    except Exception as exc:  # noqa: BLE001  (reported, never swallowed: see sweep.py)
        if _interrupted(exc):  # Ctrl-C inside a compiled kernel arrives as a SystemError
            raise KeyboardInterrupt from exc
        return {"ok": False, "error_type": type(exc).__name__, "error": str(exc) or repr(exc),
                "hislo_error": isinstance(exc, HisloError),
                "traceback": traceback.format_exc(limit=8),
                "worker_s": time.perf_counter() - t0}
    return {"ok": True, "value": value, "worker_s": time.perf_counter() - t0}


def _single_threaded():
    """Context limiting BLAS/OpenMP thread pools to one thread (no-op without threadpoolctl).

    threadpoolctl limits the libraries loaded when the context is entered: scipy ships
    its own OpenBLAS, loaded on the first ``import scipy.linalg``, so it is loaded here
    first. Otherwise the first case of a fresh worker (or of a process that had not
    imported it) ran scipy's BLAS on every core and the rest on one, and a two-way
    case's coupled truck (scipy linear algebra at every coupling interval, then the
    chaotic DEM) gave other numbers for the same seed.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover  (a core dependency; kept importable without)
        import contextlib

        return contextlib.nullcontext()
    try:
        import scipy.linalg  # noqa: F401  (its OpenBLAS, so that the limit reaches it)
    except ImportError:  # pragma: no cover  (scipy is a core dependency)
        pass
    return threadpool_limits(limits=1)


def _lost(exc: BaseException) -> Outcome:
    return {"ok": False, "error_type": "WorkerLost", "hislo_error": False,
            "error": f"the worker computing this case stopped: {type(exc).__name__}: {exc}",
            "worker_s": float("nan")}


@register_executor
class SerialExecutor:
    """Compute the cases one after the other in this process."""

    name = "serial"
    summary = "one case after the other in this process"

    @classmethod
    def from_options(cls, workers: int | None = None, scheduler: str | None = None):
        return cls()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @property
    def workers(self) -> int:
        return 1

    def map_unordered(self, fn, items: Iterable[tuple[int, Any]]) -> Iterator[tuple[int, Outcome]]:
        for index, payload in items:
            yield index, run_case(fn, payload)


@register_executor
class ProcessExecutor:
    """Compute the cases in a local pool of worker processes (``concurrent.futures``).

    Parameters
    ----------
    workers : int, optional
        Number of processes (default: the CPU count).
    """

    name = "processes"
    summary = "a pool of local worker processes (--workers)"

    @classmethod
    def from_options(cls, workers: int | None = None, scheduler: str | None = None):
        return cls(workers)

    def __init__(self, workers: int | None = None):
        self._workers = workers or os.cpu_count() or 1
        self._pool = None

    @property
    def workers(self) -> int:
        return self._workers

    def __enter__(self):
        self._old_sigterm = terminate_as_interrupt()
        self._pool = self._new_pool()
        return self

    def __exit__(self, exc_type=None, exc=None, tb=None):
        self._close_pool(stop=exc_type is not None)  # interrupted or failed: stop now
        if getattr(self, "_old_sigterm", None) is not None:
            signal.signal(signal.SIGTERM, self._old_sigterm)
        self._old_sigterm = None
        return False

    def _new_pool(self):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        # spawn: no inherited threads or locks (numba, dask, rich) in the children
        return ProcessPoolExecutor(self._workers, mp_context=mp.get_context("spawn"),
                                   initializer=_worker_init, initargs=(os.getpid(),))

    def _close_pool(self, stop: bool) -> None:
        if self._pool is None:
            return
        if stop:
            self._stop_workers()
        else:
            self._pool.shutdown(wait=not getattr(self._pool, "_broken", False),
                                cancel_futures=True)
        self._pool = None

    def _stop_workers(self, grace_s: float = 2.0) -> None:
        """Cancel the queued cases and end the running ones at once (SIGTERM, then
        SIGKILL after ``grace_s``); further Ctrl-C/SIGTERM are held off meanwhile."""
        held = _hold_signals()
        try:
            procs = list((getattr(self._pool, "_processes", None) or {}).values())
            self._pool.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                if proc.is_alive():
                    proc.terminate()
            deadline = time.monotonic() + grace_s
            for proc in procs:
                proc.join(max(0.0, deadline - time.monotonic()))
                if proc.is_alive():
                    proc.kill()
                    proc.join(1.0)
            # let the pool's manager thread see the dead workers and finish now: left
            # running, it races the interpreter's exit hook of concurrent.futures, which
            # then writes to a wake-up pipe the thread has closed (EBADF traceback)
            manager = getattr(self._pool, "_executor_manager_thread", None)
            if manager is not None:
                manager.join(grace_s)
        finally:
            _release_signals(held)

    def map_unordered(self, fn, items):
        from concurrent.futures import as_completed
        from concurrent.futures.process import BrokenProcessPool

        if getattr(self._pool, "_broken", False):  # a worker died: start a new pool
            self._close_pool(stop=False)
            self._pool = self._new_pool()
        futures, lost = {}, []
        with _sigint_held():  # a worker spawned now starts with Ctrl-C held off
            for index, payload in items:
                try:
                    futures[self._pool.submit(run_case, fn, payload)] = index
                except BrokenProcessPool as exc:
                    lost.append((index, _lost(exc)))
        yield from lost
        for fut in as_completed(futures):
            try:
                yield futures[fut], fut.result()
            except BrokenProcessPool as exc:
                yield futures[fut], _lost(exc)


@contextlib.contextmanager
def _sigint_held():
    """Block SIGINT in this thread while the pool spawns its workers: the children
    inherit the blocked mask, so a Ctrl-C to the process group cannot interrupt a worker
    still importing (a KeyboardInterrupt traceback on the console) before its initializer
    ignores SIGINT; here the signal stays pending and arrives when the block ends."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _hold_signals() -> dict:
    """Ignore SIGINT and SIGTERM (main thread only) while workers are being stopped."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}


def _release_signals(held: dict) -> None:
    for sig, handler in held.items():
        signal.signal(sig, handler)


@register_executor
class DaskExecutor:
    """Compute the cases on a dask.distributed cluster.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler (``tcp://10.0.0.5:8786``); by default a
        ``LocalCluster`` of ``workers`` single-threaded worker processes is started and
        closed again with the executor.
    workers : int, optional
        Workers of the local cluster (default: the CPU count).
    """

    name = "dask"
    summary = "dask.distributed: a local cluster, or a running one (--scheduler)"

    @classmethod
    def from_options(cls, workers: int | None = None, scheduler: str | None = None):
        return cls(scheduler, workers)

    def __init__(self, scheduler: str | None = None, workers: int | None = None):
        self.scheduler = scheduler
        self._workers = workers or os.cpu_count() or 1
        self._cluster = None
        self._client = None

    @property
    def workers(self) -> int:
        if self._client is not None:
            return max(1, len(self._client.scheduler_info().get("workers", {})))
        return self._workers

    def __enter__(self):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError("executor", "dask", "serial or processes",
                             "dask.distributed is not installed: pip install 'hislo[dask]'") \
                from None
        if self.scheduler:
            try:
                self._client = Client(self.scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise InputError("--scheduler", self.scheduler,
                                 "the address of a running dask scheduler",
                                 f"could not connect: {exc}") from None
        else:
            self._cluster = LocalCluster(n_workers=self._workers, threads_per_worker=1,
                                         processes=True, dashboard_address=None,
                                         silence_logs=40)
            self._client = Client(self._cluster)
        return self

    def __exit__(self, *exc):
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None
        return False

    def map_unordered(self, fn, items):
        from distributed import as_completed

        futures = {}
        for index, payload in items:
            fut = self._client.submit(run_case, fn, payload, pure=False,
                                      key=f"hislo-case-{index}-{time.time_ns()}")
            futures[fut] = index
        for fut in as_completed(futures):
            try:
                yield futures[fut], fut.result()
            except Exception as exc:  # noqa: BLE001  (worker lost / killed)
                yield futures[fut], _lost(exc)


def make_executor(name: str, workers: int | None = None, scheduler: str | None = None):
    """The executor called ``name`` (one of :func:`available_executors`), not yet entered."""
    if name not in _EXECUTORS:
        from hislo.errors import did_you_mean

        raise InputError("executor", name, ", ".join(_EXECUTORS), did_you_mean(name, _EXECUTORS))
    return _EXECUTORS[name].from_options(workers, scheduler)
