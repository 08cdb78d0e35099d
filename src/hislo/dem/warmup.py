"""Get the DEM engine's compiled code ready before a long run starts.

The numba backend's kernels are compiled on the first run on a machine (about two minutes on
a 2-core machine, docs/dem.md "First compilation") and then loaded from numba's on-disk cache
(a few seconds); the warp backend compiles its modules once per device and precision into
Warp's cache. Either happens inside the first call of the engine, which is otherwise silent:
a long run that starts with :func:`warm_up_engine` can say what it is doing first.

:func:`warm_up_engine` runs a system of a few spheres that uses every part of the engine a
run needs (a plane, a moving triangle mesh with a part, force trackers, rolling resistance,
a neighbour rebuild; the contact model is a run-time value too), so every compiled entry
point is compiled or loaded then. The engine compiles one version of each entry point whatever the system's
size and features (its flags are run-time values and every array's type is declared:
backends/layout.py), so the run that follows compiles nothing more
(tests/unit/dem/test_warmup.py checks this for the numba backend).
"""

from __future__ import annotations

import os
import time

import numpy as np

__all__ = ["engine_is_cached", "warm_up_engine"]


def engine_is_cached(backend: str = "numba") -> bool | None:
    """Whether the numba backend's compiled code is in numba's on-disk cache already
    (True/False), or None when that cannot be told (another backend, or a numba whose
    cache objects look different). Only for what to print: a stale index (another numba,
    changed source) still reads as True, and numba then compiles again."""
    if backend != "numba":
        return None
    try:
        from hislo.dem.backends.numba_cpu import driver

        cache = driver.run_steps._cache
        index = cache._cache_file._index_path
    except (AttributeError, ImportError):
        return None
    return bool(os.path.isfile(index))


def warm_up_engine(settings) -> float:
    """Compile (first run on this machine) or load the compiled DEM engine for
    ``settings`` (its backend, device, precision, contact model; threads as given);
    returns the wall time it took [s]."""
    from hislo.dem import DemSettings, DemSystem, LinearMaterial
    from hislo.dem.geometry import open_box_mesh
    from hislo.dem.motion import Translation

    t0 = time.perf_counter()
    st = DemSettings(dt_s=1e-5, gravity_m_s2=(0.0, 0.0, -9.81), skin_m=0.01,
                     domain_min_m=(-1.0, -1.0, -1.0), domain_max_m=(1.0, 1.0, 1.0),
                     record_every=2, rolling=True, local_damping=0.1,
                     n_threads=settings.n_threads, backend=settings.backend,
                     device=settings.device,
                     precision=getattr(settings, "precision", "float64"), verbose=False)
    sim = DemSystem(st)
    sim.add_material(LinearMaterial("rock", 2700.0, 1e7, 5e6, 0.5, damping_ratio=0.2,
                                    rolling_friction=0.1))
    g = np.linspace(-0.15, 0.15, 2)
    pos = np.array([[x, y, 0.06 + 0.11 * k] for x in g for y in g for k in range(2)])
    sim.add_particles(pos, np.full(len(pos), 0.05), material="rock",
                      velocities_m_s=np.tile([0.0, 0.0, -0.5], (len(pos), 1)))
    sim.add_plane("floor", (0.0, 0.0, -0.5), (0.0, 0.0, 1.0), material="rock")
    v, f, parts = open_box_mesh((-0.4, -0.4, 0.0), (0.4, 0.4, 0.5))
    sim.add_mesh("box", v, f, material="rock", parts={"floor": parts["floor"]},
                 motion=Translation(velocity_m_s=(0.0, 0.0, 0.01)))
    sim.initialise()
    sim.advance(steps=40)
    return time.perf_counter() - t0
