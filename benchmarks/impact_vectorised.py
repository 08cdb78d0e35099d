"""Benchmark: analytic impact models on 10^6 (dumping height, sub-passes, ε) plans.

Prints one JSON line: cases, seconds for each model's vectorised peak, cases per second.
Usage: python benchmarks/impact_vectorised.py [--cases N] [--repeat R]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from hislo.impact.peaks import momentum_flux_peak_N, thesis_peak_N


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cases", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    h = rng.uniform(4.9, 7.33, args.cases)
    m = rng.integers(0, 4, args.cases)
    eps = rng.uniform(1.0, 3.0, args.cases)
    out = {"cases": args.cases, "machine": f"{platform.processor() or platform.machine()}, "
           f"python {platform.python_version()}"}
    for name, fn in (("thesis_triangular", lambda: thesis_peak_N(h, m, eps, 90718.5)),
                     ("momentum_flux_pass2", lambda: momentum_flux_peak_N(
                         h, m, eps, 90718.5, pass_index=1)),
                     ("momentum_flux_trapezoid", lambda: momentum_flux_peak_N(
                         h, m, eps, 90718.5, ramp_fraction=0.25))):
        fn()
        best = min(_timed(fn) for _ in range(args.repeat))
        out[f"{name}_s"] = round(best, 4)
        out[f"{name}_cases_per_s"] = round(args.cases / best)
    print(json.dumps(out))


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
