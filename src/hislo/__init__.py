"""hislo: high-impact shovel loading operations (HISLO) toolkit.

Predicts the impact force of a shovel pass on a haul-truck body, the truck's vibration,
the operator's whole-body-vibration exposure to ISO 2631-1/-5 and EU 2002/44/EC, and the
loading plan (dumping height, sub-passes, door opening) that keeps it acceptable.

``import hislo`` needs only the core dependencies; heavy optional libraries are imported
inside the functions that use them. All quantities are SI inside the package.
"""

from hislo.errors import HisloError

__version__ = "0.1.0"

__all__ = ["HisloError", "__version__"]
