"""Benchmark: 60 s of CAT 793D + seat + human response at 2 kHz (issue 5 target: < 1 s).

Prints the wall time of ``truck_response`` for the shipped calibrated model (37+ DOF, exact
discretisation), linear struts (with and without the pass-mass schedule) and the nonlinear
strut option, after one warm-up call (numba compiles and caches on first use).

    .venv/bin/python benchmarks/vibration_response.py
"""

from __future__ import annotations

import platform
import time

import numpy as np

from hislo.signals import ForceHistory, PassInfo
from hislo.vibration.models import load_model
from hislo.vibration.response import truck_response


def force_60s(fs: float = 2000.0) -> ForceHistory:
    t = np.arange(int(60 * fs) + 1) / fs
    dyn = np.zeros_like(t)
    static = np.zeros_like(t)
    passes = []
    for k, t0 in enumerate((1.0, 31.0)):
        x = (t - t0) / 1.28
        dyn += 9.9e5 * np.clip(1 - np.abs(2 * x - 1), 0, None)
        static += 90718.5 * 9.81 * np.clip(x, 0, 1)
        passes.append(PassInfo(k + 1, t0, t0 + 1.28, 90718.5, t0))
    return ForceHistory(t, static, dyn, "benchmark", passes=tuple(passes))


def best_of(fn, n=5) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    model = load_model()
    force = force_60s()
    print(f"machine: {platform.processor() or platform.machine()}, Python "
          f"{platform.python_version()}; model: {model.name}, {model.n_dof} DOF, "
          f"{force.time_s.size} samples (60 s at 2 kHz)")
    truck_response(force, model)                      # warm-up: numba compile/cache
    t_lin = best_of(lambda: truck_response(force, model, mass_schedule=False))
    t_sched = best_of(lambda: truck_response(force, model))
    pts = ("seat", "lumbar", "cervical", "cab_floor", "chassis")
    t_5 = best_of(lambda: truck_response(force, model, pts))
    truck_response(force, model, strut_model="nonlinear", load="total")
    t_nl = best_of(lambda: truck_response(force, model, strut_model="nonlinear",
                                          load="total"), n=3)
    print(f"linear, 1 segment, 3 points        : {t_lin:.3f} s")
    print(f"linear, 2 pass segments, 3 points  : {t_sched:.3f} s")
    print(f"linear, 2 pass segments, 5 points  : {t_5:.3f} s")
    print(f"nonlinear struts, 3 points         : {t_nl:.3f} s")


if __name__ == "__main__":
    main()
