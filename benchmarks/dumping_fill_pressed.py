"""What the thesis's fill porosity (Table 5.2: 0.32-0.33) takes: press the full-size dipper
fill with a lid (hislo.dumping.compaction.press_fill) and print one JSON line.

Usage::

    python benchmarks/dumping_fill_pressed.py [--mass-scale 1.0] [--target 0.325]
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mass-scale", type=float, default=1.0, help="pass mass scale [-]")
    ap.add_argument("--target", type=float, default=0.325, help="bulk porosity to press to [-]")
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args(argv)
    from hislo.dumping.compaction import press_fill
    from hislo.dumping.settings import DumpSettings
    from hislo.dumping.setup import settle_fill_in_dipper
    from hislo.scenario import default_scenario

    sc = default_scenario()
    st = DumpSettings(mass_scale=args.mass_scale, n_threads=args.threads)
    t0 = time.perf_counter()
    fill = settle_fill_in_dipper(sc, st)
    t1 = time.perf_counter()

    def show(t, h, ratio, por):
        print(f"  t {t:5.2f} s  lid {h:5.3f} m above the door  force {ratio:6.1f} x weight  "
              f"bulk porosity {por:.4f}", file=sys.stderr)

    res = press_fill(sc, st, fill, target_porosity=args.target, progress=show)
    out = {"spheres": fill.n, "fill_porosity": fill.porosity, "fill_s": t1 - t0,
           "press_s": time.perf_counter() - t1, **res.as_dict()}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
