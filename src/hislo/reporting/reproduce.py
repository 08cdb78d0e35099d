"""``hislo reproduce thesis``: recompute the thesis's tables and compare.

Writes, in ``out``, CSV files with exactly the names and columns of the thesis reference
tables for each table it computes, ``comparison_vs_thesis.csv`` (hislo, thesis, difference)
and PNG figures. Stages contribute their tables: chapter 4 / Tables 6.1–6.2 here; the
vibration tables (5.4, 5.5, 6.8–6.9) from :mod:`hislo.vibration.reproduce`; the DEM tables
(6.3–6.7, timeline) from :mod:`hislo.dumping.reproduce` unless ``skip_dem``.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np

from hislo.io import write_csv_atomic
from hislo.reporting import thesis_figures as figs
from hislo.reporting.thesis_math import peak_table_kN, percent_vs_first, write_math_tables
from hislo.scenario import default_scenario

COMPARISON_NOTES = {
    "tables_4_2_to_4_8_experiments": "B from Table 5.1 (5.871 m); the thesis rounds it to 5.87 m",
    "table_6_1_math_peak_force_kN": "thesis values read off MAPLE plots, 0.3-0.6 % below "
                                    "eq. 3.32 evaluated exactly",
    "table_6_2_math_percent_vs_7.33_M0": "percent of plot-read values; eq. 3.32 gives exactly "
                                         "1 - sqrt(H/7.33)/(M+1)",
}


def _optional(module: str):
    try:
        return importlib.import_module(module)
    except ImportError:
        return None


def reproduce_thesis(out: Path, heights_m=None, skip_dem: bool = True,
                     impact_model: str = "thesis-triangular", progress=None) -> list[Path]:
    """Run every available reproduction; return the files written."""
    from hislo.reporting.thesis_data import THESIS_HEIGHTS_M

    heights_m = list(heights_m or THESIS_HEIGHTS_M)
    out = Path(out)
    base = default_scenario()
    step = progress or (lambda msg: None)
    step("chapter 4 experiments and Tables 6.1-6.2 (eq. 3.32, every height and sub-pass count)")
    peaks = peak_table_kN(base, heights_m)
    flux = peak_table_kN(base, heights_m, "momentum-flux")
    paths, rows = write_math_tables(base, heights_m, out, peaks, flux)
    step("figures 6.1-6.10")
    paths += _math_figures(base, heights_m, out, peaks, flux)
    forces = None
    if not skip_dem:
        dem = _optional("hislo.dumping.reproduce")
        if dem is None:
            from hislo.errors import HisloError

            raise HisloError("the DEM dumping simulation is not available in this "
                             "installation; run with --skip-dem")
        step("DEM dumping simulation, two passes at every height (long)")
        dem_paths, forces = dem.thesis_dem_tables(out, heights_m)
        paths += dem_paths
    vib = _optional("hislo.vibration.reproduce")
    if vib is not None and hasattr(vib, "thesis_vibration_tables"):
        step("truck and seat vibration, Tables 5.4, 5.5, 6.8-6.9")
        paths += vib.thesis_vibration_tables(out, heights_m, impact_model=impact_model,
                                             force_histories=forces)
    paths.append(write_comparison(rows, out))
    return paths


def _math_figures(base, heights_m, out: Path, peaks, flux) -> list[Path]:
    paths = [figs.fig_6_1(base, heights_m, out), figs.fig_6_9(heights_m, peaks, flux, out),
             figs.fig_6_10(heights_m, percent_vs_first(peaks), out)]
    for number, h in enumerate(heights_m, start=2):
        if number <= 8:
            paths.append(figs.fig_sub_passes(base, h, number, out))
    return paths


def write_comparison(rows: list[dict], out: Path) -> Path:
    """``comparison_vs_thesis.csv``: table, row, column, hislo, thesis, difference (abs, %)."""
    cols = {k: [] for k in ("table", "row", "column", "unit", "hislo", "thesis",
                            "difference", "difference_percent", "note")}
    for r in rows:
        diff = r["hislo"] - r["thesis"]
        pct = 100.0 * diff / r["thesis"] if r["thesis"] else np.nan
        for k, v in (("table", r["table"]), ("row", r["row"]), ("column", r["column"]),
                     ("unit", r["unit"]), ("hislo", round(r["hislo"], 4)),
                     ("thesis", r["thesis"]), ("difference", round(diff, 4)),
                     ("difference_percent", round(pct, 3)),
                     ("note", COMPARISON_NOTES.get(r["table"], r.get("note", "")))):
            cols[k].append(v)
    return write_csv_atomic(out / "comparison_vs_thesis.csv", cols)
