"""A pass cut off (``pass_max_s``) before its rock has left the dipper: the next pass's
load would be placed on top of that rock. The run stops with an InputError that names
``pass_max_s``, its value and the pass, instead of the engine's overlap guard (a
SimulationError about two overlapping particles at t = 0)."""

from pathlib import Path

import pytest

from hislo.dumping.runner import run_dumping
from hislo.dumping.settings import DumpSettings
from hislo.errors import InputError
from hislo.scenario import load_scenario

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "thesis.toml"


def test_a_pass_cut_before_the_dipper_empties_names_pass_max_s():
    scen = load_scenario(EXAMPLE)  # two passes; 0.5 s after the door opens, rock is still in it
    with pytest.raises(InputError) as err:
        run_dumping(scen, DumpSettings(mass_scale=0.02, pass_max_s=0.5, n_threads=1,
                                       write_vtk=False, write_pngs=False), None)
    e = err.value
    assert e.field.startswith("DumpSettings.pass_max_s") and e.value == 0.5
    assert "pass 1 ended 0.5 s after its door opened" in str(e)
    assert "still in the dipper, where pass 2's load goes" in str(e)
