"""ISO 2631-1:1997 Tables 3 and 4: weighting factors at the nominal one-third-octave
frequencies, computed from the Annex A analog definition (shipped copies of the tables in
src/hislo/data/iso2631/; misprints per shared/reference/iso2631/README.md)."""

import csv
from importlib import resources

import numpy as np
import pytest

from hislo.iso2631 import weighting_gain

# (weighting, nominal Hz) -> why the printed cell is not compared as printed
FACTOR_MISPRINTS = {("Wd", 10.0): "printed 212; its own dB (-13.91) and the formula give 202"}
DB_MISPRINTS = {("Wk", 250.0): -42.04}    # printed -42.00 dB


def _rows(table):
    path = resources.files("hislo.data").joinpath(f"iso2631/{table}")
    with path.open(encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def _cases():
    for table in ("table_3_principal_weightings.csv", "table_4_additional_weightings.csv"):
        rows = _rows(table)
        names = [c[: -len("_x1000")] for c in rows[0] if c.endswith("_x1000")]
        for name in names:
            for r in rows:
                if r[f"{name}_x1000"].strip():
                    yield name, float(r["f_nominal_Hz"]), r[f"{name}_x1000"], r[f"{name}_dB"]


CASES = list(_cases())


def test_tables_have_all_cells():
    # Wk, Wd, Wc, We, Wj: 37 bands (0.1-400 Hz); Wf: 24 bands (0.02-4 Hz).
    # The exact count guards against a truncated data file.
    assert len(CASES) == 5 * 37 + 24


@pytest.mark.parametrize("name,f_hz,factor,db", CASES,
                         ids=[f"{c[0]}-{c[1]:g}Hz" for c in CASES])
def test_weighting_factor_matches_table(name, f_hz, factor, db):
    g = weighting_gain(name, f_hz)
    g_db = 20 * np.log10(g)
    expected_db = DB_MISPRINTS.get((name, f_hz), float(db))
    # printed to 0.01 dB: +-0.005 rounding, +0.01 for the transcriptions' own rounding
    assert g_db == pytest.approx(expected_db, abs=0.015)
    if (name, f_hz) in FACTOR_MISPRINTS:
        assert abs(g * 1000 - float(factor)) > 5          # the misprint really is one
        return
    decimals = len(factor.split(".")[1]) if "." in factor else 0
    half_digit = 0.5 * 10.0 ** (-decimals)
    assert g * 1000 == pytest.approx(float(factor), abs=half_digit + 2e-3 * float(factor))


def test_known_misprints_resolved_by_the_formula():
    assert weighting_gain("Wd", 10.0) * 1000 == pytest.approx(202, abs=0.5)
    assert 20 * np.log10(weighting_gain("Wk", 250.0)) == pytest.approx(-42.04, abs=0.005)
    # Wd at 2 Hz is 890 (a transcription prints 980)
    assert weighting_gain("Wd", 2.0) * 1000 == pytest.approx(890, abs=1)
