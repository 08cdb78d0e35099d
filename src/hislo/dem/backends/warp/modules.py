"""The Warp kernel modules of one float precision (``DemSettings.precision``).

:mod:`.kernels` and :mod:`.rebuild` are written with the float type ``REAL`` (float64 when
imported as they are). For float32, :func:`load` executes the same two files a second time
as the modules ``kernels_float32`` and ``rebuild_float32`` with ``REAL_NAME = "float32"``
set before the code runs (Warp compiles and caches them as modules of their own), so one
source serves both precisions and both can be used in one process.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path

_PKG = "hislo.dem.backends.warp"
_HERE = Path(__file__).resolve().parent
PRECISIONS = ("float64", "float32")


def _variant(stem: str, precision: str, extra: dict):
    name = f"{_PKG}.{stem}_{precision}"
    mod = sys.modules.get(name)
    if mod is not None:
        return mod
    spec = importlib.util.spec_from_file_location(name, _HERE / f"{stem}.py")
    mod = importlib.util.module_from_spec(spec)
    mod.REAL_NAME = precision
    for k, v in extra.items():
        setattr(mod, k, v)
    sys.modules[name] = mod
    try:
        spec.loader.exec_module(mod)
    except BaseException:
        del sys.modules[name]
        raise
    return mod


def load(precision: str = "float64"):
    """(kernels, rebuild) modules whose float arrays are ``precision`` ("float64" or
    "float32"); importing them imports Warp."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision {precision!r}: allowed {PRECISIONS}")
    if precision == "float64":
        return (importlib.import_module(f"{_PKG}.kernels"),
                importlib.import_module(f"{_PKG}.rebuild"))
    kern = _variant("kernels", precision, {})
    return kern, _variant("rebuild", precision, {"KERNELS": kern})
