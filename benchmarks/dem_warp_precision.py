"""Drift of the Warp backend's float32 mode against float64 on the slump case (issue 18).

Runs the slump case (benchmarks/dem_slump.py: 4,056 spheres, dt 5e-5 s) for 2,000 steps
on: the numba backend (float64, the reference), the warp backend in float64 and in
float32 on ``--device``, and the numba backend with every centre moved by 1 nm along x
(the scale of a chaotic bed's sensitivity: a drift below it is indistinguishable from
rounding). Prints one JSON line: the floor force at step 1000 [N] and the mean height at
step 2000 [m] of each run and their relative differences from the reference.

Usage::

    python benchmarks/dem_warp_precision.py --bed ../shared/benchmarks/slump/bed.csv \
        --device cpu
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def _run(pos, rad, backend: str, device: str, precision: str) -> dict:
    sys.path.insert(0, HERE)
    from dem_slump import build

    from hislo.dem import DemSystem

    sim = build(pos, rad, 1, steps_per_call=1000, record_every=1000, backend=backend,
                device=device)
    if precision != "float64":
        sim = DemSystem.from_configuration(
            sim.configuration(), sim.settings.model_copy(update={"precision": precision}))
        sim.add_particles(pos, rad, material="rock")
    t0 = time.perf_counter()
    sim.initialise()
    sim.advance(steps=1000)
    force = -float(sim.tracker("floor").force_N[-1, 2])
    sim.advance(steps=1000)
    return {"floor_force_1000_N": force, "mean_z_2000_m": float(sim.positions_m[:, 2].mean()),
            "neighbour_rebuilds": sim.neighbour_rebuilds,
            "wall_s": time.perf_counter() - t0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bed", required=True, help="bed CSV (id, x_m, y_m, z_m, radius_m)")
    ap.add_argument("--device", choices=("cpu", "cuda"), default="cpu")
    args = ap.parse_args(argv)
    sys.path.insert(0, HERE)
    from dem_slump import load_bed

    pos, rad = load_bed(args.bed)
    shifted = pos.copy()
    shifted[:, 0] += 1e-9
    runs = {"numba_float64": _run(pos, rad, "numba", "cpu", "float64"),
            "numba_float64_shift_1nm": _run(shifted, rad, "numba", "cpu", "float64"),
            "warp_float64": _run(pos, rad, "warp", args.device, "float64"),
            "warp_float32": _run(pos, rad, "warp", args.device, "float32")}
    ref = runs["numba_float64"]
    for r in runs.values():
        for k in ("floor_force_1000_N", "mean_z_2000_m"):
            r["rel_diff_" + k] = r[k] / ref[k] - 1.0
    w64 = runs["warp_float64"]
    runs["warp_float32"]["rel_diff_from_warp_float64"] = {
        k: runs["warp_float32"][k] / w64[k] - 1.0
        for k in ("floor_force_1000_N", "mean_z_2000_m")}
    print(json.dumps({"device": args.device, "n_particles": int(len(rad)), "runs": runs}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
