"""``hislo reproduce``: recompute published results."""

from __future__ import annotations

from pathlib import Path

import typer

from hislo.errors import InputError
from hislo.study.coupling import COUPLINGS
from hislo.study.options_cli import WORKERS
from hislo.units import option_parser, parse_choice

reproduce_app = typer.Typer(rich_markup_mode=None, help="Recompute published results and compare with them.",
                            no_args_is_help=True)


def parse_heights(text: str | None) -> list[float] | None:
    """'7.33,6.33,4.9' -> [7.33, 6.33, 4.9] (dumping heights H_t in m; '24 ft' converted)."""
    from hislo.units import parse_quantities

    if text is None:
        return None
    return parse_quantities(text, "m", "--heights", low=0, high=30, low_open=True,
                            what="a dumping height H_t")


@reproduce_app.command("thesis")
def thesis_cmd(
    out: Path = typer.Option(Path("hislo-results/thesis"), "--out",
                             help="Folder for the tables (CSV) and figures (PNG)."),
    skip_dem: bool = typer.Option(False, "--skip-dem",
                                  help="Skip the DEM dumping simulation (minutes per height)."),
    heights: str = typer.Option(None, "--heights",
                                help="Dumping heights H_t [m], comma-separated "
                                     "(default: the thesis's 7.33,6.33,6.00,5.50,5.33,5.00,4.90)."),
    impact: str = typer.Option("thesis-triangular", "--impact",
                               help="Impact model driving the truck vibration tables when the "
                                    "DEM is skipped."),
    seeds: str = typer.Option(None, "--seeds",
                              help="DEM seed ensemble at every height: a count N (seeds "
                                   "1..N) or a list 1,2,3; one full two-pass run per seed; "
                                   "the tables add the 95 % interval of the mean "
                                   "(default: one run, seed 1)."),
    executor: str = typer.Option("serial", "--executor",
                                 help="Where the ensemble members run: serial, processes or "
                                      "dask (with --seeds)."),
    scheduler: str = typer.Option(None, "--scheduler",
                                  help="Address of a running dask scheduler (with "
                                       "--executor dask)."),
    workers: int = typer.Option(None, "--workers",
                                help="Worker processes of the ensemble members (with "
                                     "--seeds; default: as many as members to run, at most "
                                     "the CPU count).", parser=WORKERS),
    coupling: str = typer.Option("one-way", "--coupling",
                                 help="DEM and truck coupling: one-way (the thesis's chain, "
                                      "fixed body), two-way (the body on the truck's "
                                      "suspension, the response recorded in the run) or "
                                      "both; two-way and both also write "
                                      "coupling_comparison.csv (pass peaks, cushioning, "
                                      "seat/lumbar/cervical r.m.s., VDV, S_ed at every "
                                      "height; DEM only; with --seeds the means over the "
                                      "seeds, their 95 % intervals and whether the "
                                      "difference exceeds the seed scatter).",
                                 parser=option_parser(parse_choice, COUPLINGS, "--coupling")),
):
    """Recompute the thesis's tables (Ali 2016) and write a comparison with them."""
    from hislo.console import plain_console, styled

    from hislo.reporting.reproduce import reproduce_thesis

    from hislo.impact import impact_options
    from hislo.study.options_cli import check_out_dir

    console = plain_console()
    hs = parse_heights(heights)
    impact_options(impact, {})  # an unknown model is named before any table is computed
    seed_list = _check_seeds(seeds, skip_dem, executor, scheduler, workers)
    from hislo.reporting.reproduce import check_coupling

    check_coupling(coupling, skip_dem, seed_list)
    check_out_dir(out)
    with console.status("reproducing the thesis ...") as status:
        def progress(msg):
            status.update(msg)
            console.print(styled("• ", msg, "cyan"))

        paths = reproduce_thesis(out, hs, skip_dem=skip_dem, impact_model=impact,
                                 progress=progress, seeds=seed_list, executor=executor,
                                 workers=workers, scheduler=scheduler, coupling=coupling)
    console.print(styled(f"wrote {len(paths)} files to {out}", style="green"))
    _print_comparison(console, out / "comparison_vs_thesis.csv")
    if coupling != "one-way":
        for line in coupling_lines(out / "coupling_comparison.csv"):
            console.print(line)


def _check_seeds(seeds, skip_dem: bool, executor: str, scheduler, workers=None):
    """The ensemble's seeds (None: one run), the options checked before any work."""
    if seeds is None:
        if executor != "serial" or scheduler is not None:
            raise InputError("--executor", executor, "serial without --seeds",
                             "--executor and --scheduler place the DEM seed ensemble (--seeds)")
        if workers is not None:
            raise InputError("--workers", workers, "only with --seeds",
                             "--workers is the worker count of the DEM seed ensemble")
        return None
    from hislo.study.dem_ensemble import parse_seeds

    if skip_dem:
        raise InputError("--seeds", seeds, "not with --skip-dem",
                         "the seeds are those of the DEM dumping simulation")
    if executor not in ("serial", "processes", "dask"):
        raise InputError("--executor", executor, "serial, processes or dask")
    if scheduler is not None and executor != "dask":
        raise InputError("--scheduler", scheduler, "only with --executor dask")
    return parse_seeds(seeds)


COUPLING_SHOWN = {"pass1_peak_dynamic_force_kN": "pass-1 impact peak (dynamic, 0.1 s mean)",
                  "cushioning_percent": "cushioning of pass 2 by the first pass's rock",
                  "seat_rms_z_m_s2": "seat vertical r.m.s. over the load",
                  "a8_m_s2": "operator's daily exposure A(8)",
                  "vdv8_m_s1_75": "daily vibration dose value VDV(8)",
                  "s_ed_MPa": "spinal dose S_ed (ISO 2631-5)"}
"""The figures of ``coupling_comparison.csv`` the console sums up, in a planner's words."""


def coupling_lines(path: Path) -> list[str]:
    """What the two-way coupling changes, one line per height and shown figure: one-way
    and two-way value (the means with ``--seeds``), the difference and whether it is
    more than the seed scatter (``difference_beyond_scatter``)."""
    from hislo.io import read_csv_columns

    cols = read_csv_columns(path) if Path(path).is_file() else {}
    lines = []
    for i, q in enumerate(cols.get("quantity", [])):
        if q not in COUPLING_SHOWN or cols["two_way"][i] == "":
            continue
        unit = cols["unit"][i].replace("m/s2", "m/s²").replace("m/s1.75", "m/s^1.75")
        fig = lambda c: f"{float(cols[c][i]):.4g} {unit}" if cols[c][i] != "" else "not run"
        diff = cols["difference_percent"][i]
        lines.append(f"H_t = {float(cols['dumping_distance_Ht_m'][i]):.2f} m, "
                     f"{COUPLING_SHOWN[q]}: one-way {fig('one_way')}, two-way "
                     f"{fig('two_way')}" + (f" ({float(diff):+.1f} %" if diff else " (")
                     + _scatter_words(cols, i) + ")")
    return lines


def _scatter_words(cols: dict, i: int) -> str:
    """'; more than / within the seed scatter (n seeds)', or why there is no verdict."""
    sep = "; " if cols["difference_percent"][i] else ""
    if "difference_beyond_scatter" not in cols:
        return sep + "one seed each: may lie inside the seed scatter"
    n, beyond = cols["n"][i], cols["difference_beyond_scatter"][i]
    if beyond == "":
        return sep + f"{n} seed(s): no interval"
    words = "more than" if beyond == "True" else "within"
    return sep + f"{words} the seed scatter, 95 % interval of {n} seeds"


def _print_comparison(console, path: Path) -> None:
    from rich.table import Table

    from hislo.io import read_csv_columns

    cols = read_csv_columns(path)
    if not cols:
        return
    worst: dict[str, float] = {}
    for t, p in zip(cols["table"], cols["difference_percent"]):
        if p != "":
            worst[t] = max(worst.get(t, 0.0), abs(float(p)))
    table = Table(title="hislo against the thesis (largest |difference| per table)")
    table.add_column("table")
    table.add_column("cells", justify="right")
    table.add_column("max |difference| [%]", justify="right")
    for t in dict.fromkeys(cols["table"]):
        table.add_row(t, str(cols["table"].count(t)), f"{worst.get(t, 0.0):.2f}")
    console.print(table)
