"""The thesis's published tables, shipped as package data (see data/thesis/CITATION.md)."""

from __future__ import annotations

import csv
from functools import lru_cache
from importlib import resources

CITATION = ("Ali, D. (2016), Mechanics of impulse force reduction for mitigating dump truck "
            "vibrations under HISLO conditions, M.S. thesis, Missouri S&T")

THESIS_HEIGHTS_M = (7.33, 6.33, 6.00, 5.50, 5.33, 5.00, 4.90)
"""Dumping heights H_t of the thesis's seven experiments (Tables 4.2–4.8) [m]."""


@lru_cache(maxsize=None)
def thesis_table(name: str) -> tuple[tuple[str, ...], tuple[dict[str, str], ...]]:
    """(columns, rows) of the thesis table file ``name`` (e.g. 'table_6_1_math_peak_force_kN')."""
    text = (resources.files("hislo") / "data" / "thesis" / f"{name}.csv").read_text()
    reader = csv.DictReader(text.splitlines())
    rows = tuple(reader)
    return tuple(reader.fieldnames or ()), rows


def height_column(h_m: float) -> str:
    """Column name of a dumping height in Tables 6.1/6.2: ``Ht_7.33``."""
    return f"Ht_{h_m:.2f}"
