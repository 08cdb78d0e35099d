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
                     impact_model: str = "thesis-triangular", progress=None, seeds=None,
                     executor: str = "serial", workers: int | None = None,
                     scheduler: str | None = None, dem_settings=None,
                     coupling: str = "one-way") -> list[Path]:
    """Run every available reproduction; return the files written.

    ``coupling`` ``two-way`` or ``both`` (DEM) also runs the DEM two-way at every height
    and writes ``coupling_comparison.csv``
    (:func:`hislo.study.coupling.coupling_comparison`); the thesis's tables stay those of
    the one-way chain. With ``seeds`` each coupling is a seed ensemble of whole cases at
    every height, on the same executor (the one-way members on the DEM runs of the
    thesis tables' ensemble), and the table adds the intervals.

    ``seeds`` (a sequence, or ``--seeds`` text: ``"8"`` = 1..8, ``"1,2,3"``) runs the DEM
    tables as seed ensembles (:func:`dem_ensemble_tables`) on ``executor`` (``serial``,
    ``processes``, ``dask`` with ``scheduler``); None: one run a height, seed
    ``dem_settings.seed`` (1).
    """
    from hislo.reporting.thesis_data import THESIS_HEIGHTS_M

    heights_m = list(heights_m or THESIS_HEIGHTS_M)
    check_coupling(coupling, skip_dem, seeds)
    out = Path(out)
    base = default_scenario()
    step = progress or (lambda msg: None)
    _say_clearance_off(base, heights_m, step)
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
        if seeds is None:
            step("DEM dumping simulation, two passes at every height (long)")
            dem_paths, forces = dem.thesis_dem_tables(out, heights_m, dem_settings)
        else:
            step("DEM dumping simulation, two passes at every height and seed (long)")
            dem_paths, forces = dem_ensemble_tables(out, heights_m, seeds, dem_settings,
                                                    executor, workers, scheduler)
        paths += dem_paths
        rows += dem_comparison_rows(out / "dem_comparison.csv")
        if coupling != "one-way":
            from hislo.dumping.settings import DumpSettings
            from hislo.study.coupling import coupling_comparison

            scenarios = {float(h): dem._thesis_scenario(h) for h in heights_m}
            paths.append(coupling_comparison(out, scenarios, dem_settings or DumpSettings(),
                                             coupling, step, seeds, executor, workers,
                                             scheduler))
    vib = _optional("hislo.vibration.reproduce")
    if vib is not None and hasattr(vib, "thesis_vibration_tables"):
        step("truck and seat vibration, Tables 5.4, 5.5, 6.8-6.9")
        paths += vib.thesis_vibration_tables(out, heights_m, impact_model=impact_model,
                                             force_histories=forces)
    paths.append(write_comparison(rows, out))
    return paths


def _say_clearance_off(base, heights_m, step) -> None:
    """Say which of the heights are below hislo's safe minimum: the reproduction runs them
    with ``plan.check_clearance = false``, as the thesis ran them (issue 15.4)."""
    from hislo.scenario.clearance import TOLERANCE_M, safe_dump_height_m

    safe = safe_dump_height_m(base.shovel, base.truck)
    low = [h for h in heights_m if h < safe - TOLERANCE_M]
    if low:
        step("door-clearance check off: H_t = " + ", ".join(f"{h:.2f}" for h in low)
             + f" m below hislo's safe minimum {safe:.2f} m for the {base.shovel.name}'s "
             f"door into the {base.truck.name} (docs/dumping.md 'Door calibration'); run "
             "as the thesis ran them")


def check_coupling(coupling: str, skip_dem: bool, seeds=None) -> None:
    """``--coupling``: one-way, two-way or both; the comparison needs the DEM (one seed,
    or a seed ensemble with ``--seeds``: ``seeds`` is accepted for the callers' sake)."""
    from hislo.errors import InputError
    from hislo.study.coupling import COUPLINGS

    if coupling not in COUPLINGS:
        raise InputError("--coupling", coupling, ", ".join(COUPLINGS))
    if coupling != "one-way" and skip_dem:
        raise InputError("--coupling", coupling, "one-way with --skip-dem",
                         "the two-way run is a DEM run (docs/cosimulation.md)")


def dem_ensemble_tables(out: Path, heights_m, seeds, settings=None, executor: str = "serial",
                        workers: int | None = None, scheduler: str | None = None,
                        scenario=None):
    """The thesis's DEM tables from a seed ensemble at every height (issue 15.3).

    One full two-pass DEM run per seed and height (:func:`hislo.study.dem_ensemble.
    run_dem_ensemble`, resumable, on the study executors) in ``out/dem_Ht_<h>m/seed_<n>/``
    with ``ensemble_members.csv`` and ``ensemble_summary.csv`` beside them; the tables keep
    the reference columns first (the mean over the seeds) and add ``<column>_ci95_low``,
    ``<column>_ci95_high`` and ``n_seeds`` (Student-t 95 % interval of the mean,
    :func:`hislo.study.ensemble.mean_interval`); ``dem_comparison.csv`` says whether the
    thesis value lies inside. The first seed's run gives the explanations' details and the
    force histories of the vibration tables.

    Returns
    -------
    written files, {H_t: ForceHistory of the first seed}
    """
    from hislo.dumping import reproduce as dem
    from hislo.dumping.runner import run_dumping
    from hislo.dumping.settings import DumpSettings
    from hislo.scenario import scenario_from_dict, scenario_to_dict
    from hislo.study.dem_ensemble import parse_seeds, run_dem_ensemble
    from hislo.study.ensemble import mean_interval

    out = Path(out)
    seeds = parse_seeds(seeds) if isinstance(seeds, (str, int)) else tuple(seeds)
    settings = settings or DumpSettings()
    members, results, files = {}, {}, []
    for h in heights_m:
        # as the members see it (a plain dict and back), so the first seed's run resumes
        scen = scenario_from_dict(scenario_to_dict(dem._thesis_scenario(h, scenario)),
                                  "thesis case")
        folder = out / f"dem_Ht_{h:.2f}m"
        ens = run_dem_ensemble(scen, settings, seeds, folder, executor=executor,
                               workers=workers, scheduler=scheduler)
        files += ens.files
        cols = ens.members
        members[float(h)] = [dict(zip(cols, vals)) for vals in zip(*cols.values())]
        first = settings.model_copy(update={"seed": ens.seeds[0]})
        results[float(h)] = run_dumping(scen, first, folder / f"seed_{ens.seeds[0]}",
                                        write_files=False)  # resumes: finished passes
    files += dem.write_dem_tables(out, results, members, mean_interval, scenario)
    return files, {h: r.history for h, r in results.items()}


DEM_TABLE_OF = {"pass1_peak_kN": "tables_6_3_to_6_5_dem_passes_kN",
                "pass2_peak_kN": "tables_6_3_to_6_5_dem_passes_kN",
                "pass2_combined_peak_kN": "tables_6_3_to_6_5_dem_passes_kN",
                "static_load_kN": "tables_6_3_to_6_5_dem_passes_kN",
                "cushioning_percent": "tables_6_3_to_6_5_dem_passes_kN"}
"""The thesis table of each DEM quantity of ``dem_comparison.csv`` (the rest: the timeline)."""


def dem_comparison_rows(path: Path) -> list[dict]:
    """The DEM figures with a thesis value, from ``dem_comparison.csv``, as rows of
    ``comparison_vs_thesis.csv`` (with their interval over the seeds)."""
    from hislo.io import read_csv_columns
    from hislo.study.ensemble import unit_of_column

    cols = read_csv_columns(path)
    num = lambda x: float(x) if x not in ("", None) else None
    rows = []
    for i, q in enumerate(cols.get("quantity", [])):
        ours, thesis = num(cols["hislo_dem"][i]), num(cols["thesis"][i])
        if ours is None or thesis is None:
            continue
        rows.append({"table": DEM_TABLE_OF.get(q, "dem_timeline_s"),
                     "row": f"H_t = {cols['dumping_distance_Ht_m'][i]} m", "column": q,
                     "unit": unit_of_column(q), "hislo": ours, "thesis": thesis,
                     "note": cols["explanation"][i], "ci95_low": num(cols["ci95_low"][i]),
                     "ci95_high": num(cols["ci95_high"][i]),
                     "n_seeds": int(cols["n_seeds"][i] or 0),
                     "thesis_inside_ci95": cols["thesis_inside_ci95"][i]})
    return rows


def _math_figures(base, heights_m, out: Path, peaks, flux) -> list[Path]:
    paths = [figs.fig_6_1(base, heights_m, out), figs.fig_6_9(heights_m, peaks, flux, out),
             figs.fig_6_10(heights_m, percent_vs_first(peaks), out)]
    for number, h in enumerate(heights_m, start=2):
        if number <= 8:
            paths.append(figs.fig_sub_passes(base, h, number, out))
    return paths


def write_comparison(rows: list[dict], out: Path) -> Path:
    """``comparison_vs_thesis.csv``: table, row, column, hislo, thesis, difference (abs, %),
    note; then, for the DEM figures (means over seeds), ``ci95_low``, ``ci95_high`` (the
    Student-t 95 % interval of the mean, empty for one seed), ``n_seeds`` and
    ``thesis_inside_ci95`` (True/False; empty without an interval)."""
    cols = {k: [] for k in ("table", "row", "column", "unit", "hislo", "thesis",
                            "difference", "difference_percent", "note", "ci95_low",
                            "ci95_high", "n_seeds", "thesis_inside_ci95")}
    for r in rows:
        diff = r["hislo"] - r["thesis"]
        pct = 100.0 * diff / r["thesis"] if r["thesis"] else np.nan
        for k, v in (("table", r["table"]), ("row", r["row"]), ("column", r["column"]),
                     ("unit", r["unit"]), ("hislo", round(r["hislo"], 4)),
                     ("thesis", r["thesis"]), ("difference", round(diff, 4)),
                     ("difference_percent", round(pct, 3)),
                     ("note", COMPARISON_NOTES.get(r["table"], r.get("note", ""))),
                     ("ci95_low", r.get("ci95_low")), ("ci95_high", r.get("ci95_high")),
                     ("n_seeds", r.get("n_seeds")),
                     ("thesis_inside_ci95", r.get("thesis_inside_ci95", ""))):
            cols[k].append(v)
    return write_csv_atomic(out / "comparison_vs_thesis.csv", cols)
