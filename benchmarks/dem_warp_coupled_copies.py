"""What the device copies cost a coupled run on the Warp backend, and what keeping the
state on the device between the coupling intervals saves (``Backend.resident``).

A bed of spheres settles in an open box on a spring and dashpot (a coupled body, one DEM
step a coupling interval: ``backend.run`` once a step). Three ways, interleaved in one
process (the only comparison that rises above a shared machine's noise):

- ``alias``: Warp's CPU device on the engine arrays themselves (no copies);
- ``copies``: separate device arrays, as on a GPU (``WarpBackend.copies_on_cpu``), the
  state kept on the device between the intervals (the default);
- ``copies_every_interval``: the same, but every group copied both ways at every
  interval (``resident`` switched off: what a coupled run did before).

On the CPU device a "copy" is a memory copy, far cheaper than a copy over PCIe to a GPU:
the figures show how the cost of the copies scales with the bed, not what a GPU pays.
``--device cuda`` measures the two copying ways on a GPU (there is no alias there).
Prints the median wall time per step [us] of each way as JSON.

Usage::

    python benchmarks/dem_warp_coupled_copies.py --side 12 --layers 12 --steps 300 --rounds 5
    python benchmarks/dem_warp_coupled_copies.py --device cuda --side 32 --layers 32 --steps 100
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from contextlib import nullcontext

import numpy as np

R_M = 0.02
KN = 1e5


def mounted_bed(side: int, layers: int, device: str = "cpu"):
    """``side`` x ``side`` x ``layers`` spheres above an open box on a spring (5 Hz,
    zeta 0.2), coupled every DEM step; returns the initialised system."""
    from hislo.dem import DemSettings, DemSystem, LinearMaterial
    from hislo.dem.coupled import SpringMountedBody
    from hislo.dem.geometry import open_box_mesh

    m_p = 2700.0 * 4.0 / 3.0 * math.pi * R_M ** 3
    dt = math.pi * math.sqrt(m_p / KN) / 30
    sim = DemSystem(DemSettings(dt_s=dt, verbose=False, backend="warp", device=device))
    sim.add_material(LinearMaterial("rock", 2700.0, KN, 0.5 * KN, 0.5, restitution=0.3))
    w = side * 2 * R_M * 1.05
    m_bed = m_p * side * side * layers
    k = (2 * math.pi * 5.0) ** 2 * 2 * m_bed
    body = SpringMountedBody(m_bed, k, 2 * 0.2 * math.sqrt(k * m_bed), coupling_steps=1)
    v, f, _ = open_box_mesh((-w / 2, -w / 2, 0.0), (w / 2, w / 2, 1.0))
    sim.add_mesh("box", v, f, material="rock", motion=body)
    g = (np.arange(side) - (side - 1) / 2) * 2 * R_M * 1.05
    X, Y, Z = np.meshgrid(g, g, R_M + 0.002 + np.arange(layers) * 2 * R_M * 1.05,
                          indexing="ij")
    jitter = 1e-4 * np.sin(np.arange(X.size))
    sim.add_particles(np.c_[X.ravel() + jitter, Y.ravel() - jitter, Z.ravel()], R_M, "rock")
    sim.initialise()
    return sim


def _not_resident(self, arrays):
    """No holding: every interval copies every group, both ways."""
    return nullcontext()


def measure(side: int, layers: int, steps: int, rounds: int, device: str = "cpu") -> dict:
    from hislo.dem.backends.warp.backend import WarpBackend

    ways = ("alias", "copies", "copies_every_interval")
    if device != "cpu":
        ways = ways[1:]
    original = WarpBackend.resident
    systems = {}
    for way in ways:
        WarpBackend.copies_on_cpu = way != "alias"
        systems[way] = mounted_bed(side, layers, device)
    WarpBackend.copies_on_cpu = False
    times = {w: [] for w in ways}
    for r in range(rounds + 1):  # round 0 warms up (compiles): not counted
        for way in ways:
            WarpBackend.resident = original if way != "copies_every_interval" else _not_resident
            t0 = time.perf_counter()
            systems[way].advance(steps=steps)
            if r:
                times[way].append((time.perf_counter() - t0) / steps * 1e6)
    WarpBackend.resident = original
    n = systems["copies"].n_particles
    return {"device": device, "n_particles": int(n), "steps_per_round": steps,
            "rounds": rounds,
            "coupling_interval_steps": 1,
            "us_per_step_median": {w: float(np.median(t)) for w, t in times.items()},
            "us_per_step_all": times}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=12, help="spheres along x and y (>= 1)")
    ap.add_argument("--layers", type=int, default=12, help="layers of spheres (>= 1)")
    ap.add_argument("--steps", type=int, default=300, help="DEM steps a round (>= 1)")
    ap.add_argument("--rounds", type=int, default=5, help="interleaved rounds (>= 1)")
    ap.add_argument("--device", choices=("cpu", "cuda"), default="cpu",
                    help="Warp device (cuda: the first GPU)")
    a = ap.parse_args(argv)
    for name in ("side", "layers", "steps", "rounds"):
        if getattr(a, name) < 1:
            ap.error(f"--{name} {getattr(a, name)}: at least 1")
    print(json.dumps(measure(a.side, a.layers, a.steps, a.rounds, a.device)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
