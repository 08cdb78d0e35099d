"""One-way against two-way dumping: wall time of the same small case (issue 17, speed).

The small scenario of the tests (tests/helpers/small_dumping.py: a 2:1 shovel and truck,
13 % of the pass mass, ~510 spheres a pass) is run one-way (fixed body) and two-way
(the body on the calibrated CAT 793D model, hislo.vibration.coupled.TruckBody) in the
same process, alternately for ``--rounds`` rounds, with the same settings, threads and
settled fill (settled once, cached). Prints one JSON line (wall times of the passes,
their ratio, coupling interval, the two-way seat r.m.s.) and writes a figure (wall
times; the two-way seat acceleration).

The issue's target (two-way <= 1.5 x one-way, both passes at one height, full size) is
for the full-size case; this small case shows the fixed cost of the coupling per step
(one kernel call per coupling interval from Python), which a full-size step (~100 x the
particles) hides better.

With ``--seeds N`` each seed 1..N is run both ways on its own fill, and every run's
figures are printed (pass peaks, static load, seat / lumbar / cervical r.m.s.; one-way
through the standard chain, ``compute_response(history, "multibody", scenario)``): the
table of docs/cosimulation.md.

Usage::

    python benchmarks/bench_cosim.py --passes 1 --rounds 1 --threads 1 \
        --figure docs/figures/cosim_benchmark.png --machine "shared 2-vCPU AMD EPYC"
    python benchmarks/bench_cosim.py --passes 1 --threads 1 --seeds 3
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "helpers"))


def _timed_run(sc, st, fill_cache):
    """One dumping run of ``sc`` with DumpSettings ``st`` (two-way: the scenario's truck as
    the coupled body) in a temporary folder: (DumpResult, wall time [s])."""
    from hislo.dumping.runner import run_dumping

    body = None
    if st.coupling == "two-way":
        from hislo.vibration.coupled import truck_body_for

        body = truck_body_for(sc, st)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_dumping(sc, st, tmp, coupled_body=body, write_files=False,
                          fill_cache_dir=fill_cache)
        return res, time.perf_counter() - t0


def run_once(coupling: str, passes: int, threads: int | None, mass_scale: float = 0.13,
             pass_max_s: float = 5.0, fill_cache: Path | None = None, seed: int = 1) -> dict:
    """One dumping run of the small scenario; wall times (whole run, and the passes
    alone: ``pass_wall_s``, what the coupling changes) and (two-way) the response."""
    from small_dumping import mini_scenario, mini_settings

    sc = mini_scenario().with_updates({"plan.passes": passes})
    st = mini_settings(coupling=coupling, n_threads=threads, write_vtk=False,
                       mass_scale=mass_scale, pass_max_s=pass_max_s, seed=seed)
    res, wall = _timed_run(sc, st, fill_cache)
    out = {"coupling": coupling, "wall_s": wall,
           "pass_wall_s": float(sum(r.wall_s for r in res.records)),
           "steps": int(sum(r.steps for r in res.records)),
           "particles": int(res.fill.n),
           "peak_total_kN": [f.peak_total_N / 1e3 for f in res.figures]}
    out["seed"] = seed
    out["peak_dynamic_kN"] = [f.peak_dynamic_N / 1e3 for f in res.figures]
    out["static_load_kN"] = [f.static_after_N / 1e3 for f in res.figures]
    resp = res.response
    if resp is not None:
        out["coupling_dt_s"] = resp.meta["coupling_dt_s"]
        out["_response"] = resp
    else:  # the standard one-way chain: force at the mean point, mass schedule
        from hislo.vibration.registry import compute_response

        resp = compute_response(res.history, "multibody", sc)
    for p in ("seat", "lumbar", "cervical"):
        out[f"{p}_rms_m_s2"] = resp.rms_m_s2(p).tolist()
    return out


def run_full(coupling: str, height_m: float, threads: int | None, fill_cache: Path,
             seed: int = 1, coupling_dt_s: float | None = None) -> dict:
    """The full-size case (issue 17's speed target): the thesis's case at H_t =
    ``height_m`` (the default scenario, both passes, calibrated door, full size, the
    DumpSettings defaults), one-way or two-way on the same settled fill."""
    from hislo.dumping.reproduce import _thesis_scenario
    from hislo.dumping.settings import DumpSettings

    sc = _thesis_scenario(height_m)
    st = DumpSettings(coupling=coupling, n_threads=threads, seed=seed, write_vtk=False,
                      write_pngs=False, coupling_dt_s=coupling_dt_s)
    res, wall = _timed_run(sc, st, fill_cache)
    out = {"coupling": coupling, "height_m": height_m, "seed": seed, "wall_s": wall,
           "pass_wall_s": float(sum(r.wall_s for r in res.records)),
           "pass_steps": [int(r.steps) for r in res.records],
           "steps": int(sum(r.steps for r in res.records)),
           "settled_s": [r.settled_s for r in res.records],
           "particles": int(res.fill.n) * len(res.records),
           "peak_dynamic_kN": [f.peak_dynamic_N / 1e3 for f in res.figures],
           "static_load_kN": [f.static_after_N / 1e3 for f in res.figures]}
    if res.response is not None:
        out["coupling_dt_s"] = res.response.meta["coupling_dt_s"]
        out["seat_rms_m_s2"] = res.response.rms_m_s2("seat").tolist()
    return out


def figure(path: Path, rows: list[dict], machine: str) -> None:
    """Bars of the wall times; the two-way seat acceleration against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hislo.io import write_png_atomic

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for mode, colour in (("one-way", "tab:blue"), ("two-way", "tab:orange")):
        w = [r["pass_wall_s"] for r in rows if r["coupling"] == mode]
        a1.bar([f"{mode}\nround {i + 1}" for i in range(len(w))], w, color=colour)
    a1.set_ylabel("wall time of the passes [s]")
    a1.set_title(f"small case, {machine}")
    resp = next((r["_response"] for r in rows if "_response" in r), None)
    if resp is not None:
        a2.plot(resp.time_s, resp.accel_m_s2["seat"][:, 2], lw=0.6)
    a2.set_xlabel("time [s]")
    a2.set_ylabel("seat vertical acceleration [m/s²]")
    a2.set_title("two-way: recorded during the run")
    write_png_atomic(path, fig, dpi=110, tight=True)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--passes", type=int, default=1, help="passes of the small plan (1 or 2)")
    ap.add_argument("--rounds", type=int, default=1, help="alternating rounds")
    ap.add_argument("--threads", type=int, default=None, help="DEM threads")
    ap.add_argument("--mass-scale", type=float, default=0.13, help="fraction of the pass mass")
    ap.add_argument("--pass-max-s", type=float, default=5.0, help="longest pass [s]")
    ap.add_argument("--seeds", type=int, default=1,
                    help="seeds 1..N, each run one-way and two-way on its own fill")
    ap.add_argument("--full-size", action="store_true",
                    help="the thesis's full-size case at --height-m, both passes (issue 17's "
                         "target), instead of the small scenario")
    ap.add_argument("--height-m", type=float, default=7.33, help="H_t of --full-size [m]")
    ap.add_argument("--coupling-dt-s", type=float, default=None,
                    help="coupling interval of --full-size's two-way run [s] (default: the "
                         "stability rule), rounded down to whole DEM steps")
    ap.add_argument("--fill-cache", type=Path, default=None,
                    help="folder of settled fills kept between invocations (default: a "
                         "temporary one per seed)")
    ap.add_argument("--modes", default="one-way,two-way",
                    help="which runs, in order (one-way, two-way)")
    ap.add_argument("--figure", type=Path, default=None, help="PNG to write")
    ap.add_argument("--machine", default="shared 2-vCPU AMD EPYC", help="machine, in words")
    args = ap.parse_args(argv)
    rows = []
    for seed in range(1, args.seeds + 1):
        with tempfile.TemporaryDirectory() as tmp_cache:  # one settled fill per seed
            cache = args.fill_cache or tmp_cache
            for _ in range(args.rounds):
                for mode in args.modes.split(","):
                    if args.full_size:
                        rows.append(run_full(mode, args.height_m, args.threads, Path(cache),
                                             seed, args.coupling_dt_s))
                    else:
                        rows.append(run_once(mode, args.passes, args.threads,
                                             args.mass_scale, args.pass_max_s, Path(cache),
                                             seed))
                    print(json.dumps({k: v for k, v in rows[-1].items() if k != "_response"}),
                          file=sys.stderr, flush=True)
    one = np.mean([r["pass_wall_s"] for r in rows if r["coupling"] == "one-way"] or [np.nan])
    two = np.mean([r["pass_wall_s"] for r in rows if r["coupling"] == "two-way"] or [np.nan])
    if args.figure is not None:
        figure(args.figure, rows, args.machine)
    print(json.dumps({"machine": args.machine, "passes": args.passes, "rounds": args.rounds,
                      "mass_scale": args.mass_scale, "pass_max_s": args.pass_max_s,
                      "threads": args.threads, "one_way_pass_wall_s": one,
                      "two_way_pass_wall_s": two,
                      "ratio": two / one,
                      "runs": [{k: v for k, v in r.items() if k != "_response"} for r in rows]}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
