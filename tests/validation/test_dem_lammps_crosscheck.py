"""Optional cross-check against LAMMPS (GRANULAR) on the slump benchmark case.

Skipped unless a LAMMPS build with GRANULAR is found: the ``lmp`` binary from
``HISLO_LAMMPS_BIN`` (a folder, e.g. ``/tmp/lammps-venv/bin`` after
``pip install "lammps[mpi]"`` in a separate venv) or on PATH. LAMMPS is never a hislo
dependency. Reference: LAMMPS ``pair gran/hooke/history`` and ``fix wall/gran granular
hooke ... tangential linear_history`` (../shared/benchmarks/slump/README.md).
"""

import os
import shutil
import sys
from pathlib import Path

import pytest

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


def _run(steps):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import dem_lammps_slump
    import dem_slump

    ours = dem_slump.run(str(BED), steps, 1)
    ref = dem_lammps_slump.run(str(BED), steps, 1, _lammps_bin())
    return ours, ref


def test_first_1000_steps_match_lammps():
    ours, ref = _run(1000)
    # deterministic phase: the same physics to 8 digits (notes section 5: 660,752.68 N)
    assert ours["floor_force_N"]["1000"] == pytest.approx(ref["floor_force_N"]["1000"], rel=1e-8)
    assert ours["mean_z_m"] == pytest.approx(ref["mean_z_m"], rel=1e-8)
    assert ours["kinetic_energy_J"] == pytest.approx(ref["kinetic_energy_J"], rel=1e-6)


@pytest.mark.slow
def test_10000_steps_statistically_equal():
    ours, ref = _run(10000)
    assert ours["mean_z_m"] == pytest.approx(ref["mean_z_m"], rel=0.01)
    assert ours["mean_x_m"] == pytest.approx(ref["mean_x_m"], rel=0.01)
