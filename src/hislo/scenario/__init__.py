"""Scenario: shovel, haul truck, rock material and dumping plan (pydantic, SI inside)."""

from hislo.scenario.catalogue import EquipmentEntry, get_entry, list_entries
from hislo.scenario.clearance import (check_clearance, minimum_clearance_m,
                                      minimum_dump_height_m)
from hislo.scenario.models import (GRAVITY_M_S2, DumpingPlan, HaulTruck, RockMaterial,
                                   Scenario, Shovel)
from hislo.scenario.shift import ShiftPlan
from hislo.scenario.toml_io import (default_scenario, dumps_scenario, load_scenario,
                                    save_scenario, scenario_from_dict, scenario_to_dict)

__all__ = [
    "GRAVITY_M_S2", "DumpingPlan", "EquipmentEntry", "HaulTruck", "RockMaterial", "Scenario",
    "ShiftPlan", "Shovel", "check_clearance", "default_scenario", "dumps_scenario", "get_entry",
    "list_entries", "load_scenario", "minimum_clearance_m", "minimum_dump_height_m",
    "save_scenario", "scenario_from_dict", "scenario_to_dict",
]
