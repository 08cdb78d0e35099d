"""Optional cross-check against LAMMPS (GRANULAR) on the slump benchmark case.

Skipped unless a LAMMPS build with GRANULAR is found: the ``lmp`` binary from
``HISLO_LAMMPS_BIN`` (a folder, e.g. ``/tmp/lammps-venv/bin`` after
``pip install "lammps[mpi]"`` in a separate venv) or on PATH. LAMMPS is never a hislo
dependency. Both DEM backends are compared with the same LAMMPS run (issue 18: the warp
backend on Warp's CPU device; skipped where ``warp-lang`` is not installed). Reference: LAMMPS ``pair gran/hooke/history`` and ``fix wall/gran granular
hooke ... tangential linear_history`` (../shared/benchmarks/slump/README.md).
"""

import os
import shutil
import sys
from functools import lru_cache
from pathlib import Path

import pytest

from dem_backends import BACKENDS

ROOT = Path(__file__).resolve().parents[2]
BED = ROOT.parent / "shared" / "benchmarks" / "slump" / "bed.csv"


def _lammps_bin():
    folder = os.environ.get("HISLO_LAMMPS_BIN")
    if folder and (Path(folder) / "lmp").exists() and (Path(folder) / "mpiexec").exists():
        return folder
    lmp = shutil.which("lmp")
    if lmp and shutil.which("mpiexec"):
        return str(Path(lmp).parent)
    return None


pytestmark = pytest.mark.skipif(_lammps_bin() is None or not BED.exists(),
                                reason="LAMMPS (lmp + mpiexec) or the slump bed not available")


def _benchmarks():
    if str(ROOT / "benchmarks") not in sys.path:
        sys.path.insert(0, str(ROOT / "benchmarks"))


@lru_cache(maxsize=None)
def _lammps(steps):
    """The LAMMPS run of ``steps`` steps (once for both backends)."""
    _benchmarks()
    import dem_lammps_slump

    return dem_lammps_slump.run(str(BED), steps, 1, _lammps_bin())


def _run(steps, backend):
    _benchmarks()
    import dem_slump

    ours = dem_slump.run(str(BED), steps, 1, backend=backend, device="cpu")
    return ours, _lammps(steps)


@pytest.mark.parametrize("backend", BACKENDS)
def test_first_1000_steps_match_lammps(backend):
    ours, ref = _run(1000, backend)
    # deterministic phase: the same physics to 8 digits (notes section 5: 660,752.68 N)
    assert ours["floor_force_N"]["1000"] == pytest.approx(ref["floor_force_N"]["1000"], rel=1e-8)
    assert ours["mean_z_m"] == pytest.approx(ref["mean_z_m"], rel=1e-8)
    assert ours["kinetic_energy_J"] == pytest.approx(ref["kinetic_energy_J"], rel=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
def test_10000_steps_statistically_equal(backend):
    ours, ref = _run(10000, backend)
    assert ours["mean_z_m"] == pytest.approx(ref["mean_z_m"], rel=0.01)
    assert ours["mean_x_m"] == pytest.approx(ref["mean_x_m"], rel=0.01)
