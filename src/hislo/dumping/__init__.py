"""Shovel dumping simulation: dipper and truck-body geometry, DEM passes, analysis.

Turns a :class:`hislo.scenario.Scenario` into a DEM run of ``hislo.dem`` (the dipper's
bottom door opening over the truck body, pass after pass) and the run into a
:class:`hislo.signals.ForceHistory` with the static and dynamic parts kept apart.
Heavy modules (the engine, matplotlib, trimesh) are imported inside functions.
"""

from hislo.dumping.settings import DumpSettings

__all__ = ["DumpSettings"]
