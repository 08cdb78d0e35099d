"""Per-kernel time of the numba DEM backend on the slump bed, 1 against 2 threads.

Builds the slump case (benchmarks/dem_slump.py), runs it to step 2,000, then, in several
interleaved rounds in this one process (the only comparison that rises above a noisy
VM's run-to-run spread), times for each thread count: the pair pass alone (history off,
100 calls; on colour blocks when the bed splits into them, forces.colour_blocks), the
particle pass alone (the pairs' gather where there are no colour blocks, planes, no
integration; 100 calls), the neighbour rebuild with its colour blocks alone (10 calls), a pure arithmetic loop (how the machine's cores scale
without memory), and 500 full steps. Prints the medians per step [us] and the speed-ups as
JSON. The kernels alone repeat on data already in cache; the full step shows what they
cost together (BENCHMARKS.md, "The slump case on the AMD EPYC machine").

Usage::

    python benchmarks/dem_kernel_profile.py --bed ../shared/benchmarks/slump/bed.csv --rounds 8
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def _kernels():
    """Loops of the backend's kernels compiled once (numba functions built on demand)."""
    from numba import njit, prange

    from hislo.dem.backends.numba_cpu.forces import colour_blocks, pair_pass
    from hislo.dem.backends.numba_cpu.integration import particle_pass
    from hislo.dem.backends.numba_cpu.neighbours import rebuild

    @njit
    def pairs(p, pr, prm, scr, n):
        for _ in range(n):
            pair_pass(p, pr, prm, scr.pair_block, scr.pair_sweep, False)

    @njit
    def particles(p, ws, pr, cd, pl, me, tr, prm, scr, n):
        for _ in range(n):
            particle_pass(p, ws, pr, cd, pl, me, tr, prm, scr, False, False, False)

    @njit
    def rebuilds(p, ws, pr, cd, me, scr, skin, n):
        for _ in range(n):
            rebuild(p, ws, pr, cd, me, skin)
            colour_blocks(pr, p.pos.shape[0], scr.pair_block, scr.pair_sweep)

    @njit(parallel=True, fastmath=True)
    def arithmetic(a, n):
        for c in prange(a.shape[0]):
            x = a[c]
            for _ in range(n):
                x = x * 1.0000001 + 1e-9
            a[c] = x

    return pairs, particles, rebuilds, arithmetic


def profile(bed: str, rounds: int, threads=(1, 2)) -> dict:
    """Median microseconds per call/step of each kernel, per thread count."""
    import numba

    sys.path.insert(0, HERE)
    from dem_slump import build, load_bed

    from hislo.dem.backends.layout import FP_SKIN

    pos, rad = load_bed(bed)
    sim = build(pos, rad, None, steps_per_call=1000)
    sim.initialise()
    sim.advance(steps=2000)
    pairs, particles, rebuilds, arithmetic = _kernels()
    a, scr = sim.a, sim.backend.scratch
    skin = float(a.params.floats[FP_SKIN])
    cases = {
        "pair_pass_us": (lambda: pairs(a.particles, a.pairs, a.params, scr, 100), 100),
        "particle_pass_us": (lambda: particles(a.particles, a.wall_slots, a.pairs,
                                               a.candidates, a.planes, a.meshes, a.trackers,
                                               a.params, scr, 100), 100),
        "rebuild_us": (lambda: rebuilds(a.particles, a.wall_slots, a.pairs, a.candidates,
                                        a.meshes, scr, skin, 10), 10),
        "arithmetic_loop_us": (lambda: arithmetic(np.ones(16), 2_000_000), 1),
        "full_step_us": (lambda: sim.advance(steps=500), 500),
    }
    times = {t: {k: [] for k in cases} for t in threads}
    for r in range(rounds + 1):  # round 0 compiles the loops: not counted
        for t in threads:
            numba.set_num_threads(t)
            sim.backend._set_threads = lambda t=t: numba.set_num_threads(t)  # no chooser
            scr.pair_sweep[1] = t  # the pair pass's split of its colour sweeps
            for key, (call, per) in cases.items():
                t0 = time.perf_counter()
                call()
                if r:
                    times[t][key].append((time.perf_counter() - t0) / per * 1e6)
    med = {t: {k: float(np.median(v)) for k, v in d.items()} for t, d in times.items()}
    out = {"rounds": rounds, "n_particles": int(len(rad)),
           "pair_colour_blocks": int(scr.pair_sweep[0]),
           "per_thread_count": {str(t): med[t] for t in threads}}
    if len(threads) == 2:
        t1, t2 = threads
        out["speedup"] = {k: med[t1][k] / med[t2][k] for k in cases}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bed", required=True, help="bed CSV (id, x_m, y_m, z_m, radius_m)")
    ap.add_argument("--rounds", type=int, default=8, help="interleaved rounds (>= 1)")
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error(f"--rounds {args.rounds}: at least 1")
    print(json.dumps(profile(args.bed, args.rounds)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
