"""Benchmark: both DEM passes at one dumping height, full size (thesis case).

    .venv/bin/python benchmarks/dumping_one_height.py [--height 7.33] [--mass-scale 1.0]
        [--out /tmp/hislo_dem_bench] [--threads N]

Prints the particle count, the time step, steps and wall-clock time of the dipper fill and
of each pass, and the per-pass results. A fresh --out measures the whole run (a rerun into
the same folder resumes and measures nothing). Target (issue 6): under 10 min on a 2-core
machine, aim 5 min.
"""

from __future__ import annotations

import argparse
import platform
import time


def discharge_s(rec) -> float:
    """Stream duration: time for 10 % -> 90 % of the pass mass to cross the rim, / 0.8 [s]."""
    import numpy as np

    t, m = rec.rim_t[rec.is_new], rec.masses_kg[rec.is_new]
    ok = np.isfinite(t)
    if ok.sum() < 10:
        return float("nan")
    order = np.argsort(t[ok])
    cum = np.cumsum(m[ok][order]) / m.sum()
    ts = t[ok][order]
    return float((np.interp(0.9, cum, ts) - np.interp(0.1, cum, ts)) / 0.8)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--height", type=float, default=7.33)
    ap.add_argument("--mass-scale", type=float, default=1.0)
    ap.add_argument("--out", default="/tmp/hislo_dem_bench")
    ap.add_argument("--threads", type=int, default=None)
    a = ap.parse_args()

    import numba

    from hislo.dumping.reproduce import _thesis_scenario
    from hislo.dumping.runner import run_dumping
    from hislo.dumping.settings import DumpSettings
    from hislo.dumping.setup import time_step_s

    scen = _thesis_scenario(a.height)
    st = DumpSettings(mass_scale=a.mass_scale, n_threads=a.threads)
    t0 = time.time()
    res = run_dumping(scen, st, a.out, progress=False)
    wall = time.time() - t0
    print(f"machine: {platform.processor() or platform.machine()}, python "
          f"{platform.python_version()}, numba threads {a.threads or numba.config.NUMBA_NUM_THREADS}")
    print(f"H_t = {a.height} m, {res.fill.n} spheres a pass, dt = "
          f"{time_step_s(scen.material, st) * 1e6:.1f} us, fill porosity {res.fill.porosity:.3f} "
          f"(bulk; whole fill to its mean surface {res.fill.mean_porosity:.3f}, method "
          f"{res.fill.method}), fill settled in {res.fill.settle_time_s:.2f} s simulated")
    for r, f in zip(res.records, res.figures):
        print(f"pass {r.index}: {len(r.masses_kg)} spheres, {r.steps} steps, wall {r.wall_s:.1f} s "
              f"({r.wall_s / max(r.steps, 1) / len(r.masses_kg) * 1e6:.2f} us per sphere-step); "
              f"peak dynamic {f.peak_dynamic_N / 1e3:.0f} kN, momentum flux of the same discharge "
              f"{f.mf_peak_dynamic_N / 1e3:.0f} kN, settled {f.settled_s}, spilled "
              f"{f.spilled_kg:.0f} kg, left in dipper/on door {f.retained_in_dipper_kg:.0f} kg, "
              f"discharge {discharge_s(r):.2f} s (10-90 % past the rim / 0.8); bed history "
              f"kept: {r.meta.get('bed_history_kept') if r.index > 1 else 'n/a (first pass)'}, "
              f"dipper hoisted {f.dipper_hoist_m:.2f} m")
    print(f"total wall clock {wall:.1f} s = {wall / 60:.2f} min (the dipper fill is cached in "
          f"--out/work: a run into a fresh --out includes it)")


if __name__ == "__main__":
    main()
