"""DEM seed ensembles: one full dumping run per seed, on the study executors, resumable.

A DEM figure is one draw of a random process (the fill's random placement, then chaotic
contact dynamics): two seeds of the same case differ by as much as the effects one wants
to see (issue 15). :func:`run_dem_ensemble` runs the case once per seed, each member a
complete :func:`hislo.dumping.runner.run_dumping` with its own settled fill, and reports
every per-run figure with its spread (:mod:`hislo.study.ensemble`).

Layering: this module is in the study layer because it uses the study executors;
``hislo.dumping`` must not import ``hislo.study``. ``hislo dem run --seeds`` (in
:mod:`hislo.dumping.cli`) imports it inside the command: the CLI is the top layer and may
import every layer.

Output folder layout (``out_dir``)::

    seed_<n>/              the member's run (passes.csv, force_history.csv, summary.json,
                           work/ with its fill, checkpoints and finished passes)
    seed_<n>/member.json   the member's row and the hash of its inputs, written atomically
                           by the worker when the member has finished
    ensemble_members.csv   one row a seed: ``seed`` and every per-run figure
    ensemble_summary.csv   quantity, unit, n, mean, std, ci95_low, ci95_high, min, max, note

With ``run_dir`` a member's run goes to ``run_dir/seed_<n>/`` instead (only its
``member.json`` in ``seed_<n>/``): the runs of another ensemble, resumed there.

Resume: a member whose ``member.json`` exists for the same inputs is not recomputed (after
a kill -9 too: the file is complete or absent); an interrupted member resumes from its own
``work/`` checkpoints. Both tables are rewritten (atomically) each time a member finishes.

Per-run figures (:func:`member_row`): :func:`hislo.dumping.analysis.run_figures`, the
names and definitions of docs/impact.md "Force figures" (``pass<k>_peak_dynamic_force_kN``
after the ``peak_window_s`` moving mean, ``pass<k>_peak_dynamic_force_raw_kN`` at the 1 ms
output resolution, ``static_load_kN`` once pass 1 has settled, ``cushioning_percent``,
discharge durations, timeline, mass, spill and fill porosity).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from hislo.errors import InputError, SimulationError
from hislo.provenance import input_hash
from hislo.study.ensemble import ensemble_summary, rows_to_columns, write_ensemble_tables

MEMBER_FILE = "member.json"
MAX_SEEDS = 1000

#: DumpSettings fields that do not change a member's numbers (output and threads only).
NOT_IN_KEY = ("n_threads", "checkpoint_interval_s", "vtk_interval_s", "write_vtk", "write_pngs")


def parse_seeds(text: str | int) -> tuple[int, ...]:
    """Seeds of an ensemble from ``--seeds``: ``"1,2,3"`` (a list) or ``"8"`` (seeds 1..8).

    Raises
    ------
    InputError
        Not a count or a comma-separated list of distinct integers >= 0, or more than
        :data:`MAX_SEEDS` members.
    """
    raw = str(text).strip()
    allowed = (f"a count N (seeds 1..N, 1 <= N <= {MAX_SEEDS}) or a comma-separated list of "
               "distinct seeds >= 0, e.g. 8 or 1,2,3")
    try:
        parts = [int(p) for p in raw.split(",")] if raw else []
    except ValueError:
        raise InputError("--seeds", text, allowed) from None
    if "," not in raw and len(parts) == 1:
        if not 1 <= parts[0] <= MAX_SEEDS:
            raise InputError("--seeds", text, allowed)
        return tuple(range(1, parts[0] + 1))
    if not parts or min(parts) < 0 or len(set(parts)) != len(parts) or len(parts) > MAX_SEEDS:
        raise InputError("--seeds", text, allowed)
    return tuple(parts)


# -- one member ---------------------------------------------------------------------------

def member_row(seed: int, result) -> dict:
    """``seed`` and every per-run figure of one member
    (:func:`hislo.dumping.analysis.run_figures`: the names and definitions shared with
    ``passes.csv``, ``summary.json`` and the thesis tables).

    Parameters
    ----------
    seed : int
    result : hislo.dumping.runner.DumpResult
    """
    from hislo.dumping.analysis import run_figures

    return {"seed": int(seed), **run_figures(result)}


def cushioning_percent(pass1_peak: float, pass2_peak: float) -> float:
    """Reduction of the pass-2 dynamic peak against pass 1, 100 (P₁ − P₂)/P₁ [%]
    (:func:`hislo.dumping.analysis.cushioning_percent`)."""
    from hislo.dumping.analysis import cushioning_percent as cushioning

    return cushioning(pass1_peak, pass2_peak)


def member_key(scenario_dict: dict, settings_dict: dict, body, case=None) -> str:
    """Hash of everything a member's numbers depend on (the seed included; a whole
    case's RunSettings too, where the member is one)."""
    key = {"scenario": scenario_dict,
           "settings": {k: v for k, v in settings_dict.items() if k not in NOT_IN_KEY},
           "body": None if body is None else [body.vertices_m.tolist(), body.faces.tolist()]}
    if case is not None:
        key["case"] = case
    return input_hash(key)


def seed_payload(scenario_dict: dict, settings, seed: int, folder, body=None,
                 case: dict | None = None, run_dir=None, figures=None) -> dict:
    """The payload of the member of ``seed`` in ``folder`` (:func:`run_member`): the
    settings with the member's seed and the key it is resumed by (:func:`member_key`), one
    definition for every study that runs members (an ensemble, the DEM sensitivity study).

    ``run_dir`` (default ``folder``) is where the member's DEM run goes: another
    ensemble's member folder with the same run is resumed there, not recomputed (the
    folder does not change the numbers: not in the key). ``figures`` (a module-level
    function of the member's CaseResult returning ``{name: value}``) adds figures to a
    case member's row."""
    s = settings.model_copy(update={"seed": int(seed)}).model_dump(mode="json")
    return {"scenario": scenario_dict, "settings": s, "out_dir": str(folder),
            "key": member_key(scenario_dict, s, body, case), "body": body, "case": case,
            "run_dir": None if run_dir is None else str(run_dir), "figures": figures}


def run_member(payload: dict) -> dict:
    """Worker entry point: run one member and write its ``member.json`` (atomic).

    Parameters
    ----------
    payload : dict
        ``{"scenario": scenario dict, "settings": DumpSettings dict (with the member's
        seed), "out_dir": member folder, "key": member_key, "body": PartMesh or None,
        "case": RunSettings dict or None, "run_dir": folder of the DEM run or None (the
        member folder), "figures": function or None}`` (:func:`seed_payload`). With
        ``case`` the member is a whole case (``hislo run --impact dem --seeds``): the
        vibration and exposure stages run on the member's force history and their columns
        join the row (:func:`case_columns`).

    Returns
    -------
    dict
        ``{"seed", "key", "row", "wall_s"}`` (also the content of ``member.json``).
    """
    from hislo.dumping.runner import run_dumping
    from hislo.dumping.settings import DumpSettings
    from hislo.io import write_json_atomic
    from hislo.scenario import scenario_from_dict

    scenario = scenario_from_dict(payload["scenario"], "ensemble scenario")
    settings = DumpSettings(**payload["settings"])
    out = Path(payload["out_dir"])
    run = Path(payload.get("run_dir") or out)
    res = run_dumping(scenario, settings, run, progress=False, body=payload.get("body"),
                      coupled_body=_coupled_body(scenario, settings, payload.get("case")))
    row = member_row(settings.seed, res)
    if payload.get("case") is not None:
        cols = case_columns(scenario, payload["case"], payload["settings"], run,
                            payload.get("figures"))
        row.update({k: v for k, v in cols.items() if k not in row})  # the run's own first
    record = {"seed": settings.seed, "key": payload["key"], "row": row, "wall_s": res.wall_s}
    write_json_atomic(out / MEMBER_FILE, record)
    return record


def _coupled_body(scenario, settings, case_settings: dict | None):
    """The truck as the coupled body of a two-way member (None one-way), recording the
    case's response points: the member's case resumes this run and takes its record
    (:func:`hislo.study.coupling.two_way_stages`)."""
    if settings.coupling != "two-way":
        return None
    from hislo.study.case import RunSettings
    from hislo.vibration.coupled import DEFAULT_POINTS, truck_body_for

    points = DEFAULT_POINTS if case_settings is None else \
        RunSettings.from_dict(case_settings).points
    return truck_body_for(scenario, settings, points=points)


def member_case_settings(case_settings: dict, dem_settings: dict, out_dir) -> "RunSettings":
    """The RunSettings of a member's case: the DEM impact model on the member's own
    settings (its seed) and folder (the finished run resumes there)."""
    from dataclasses import replace

    from hislo.study.case import RunSettings

    rs = RunSettings.from_dict(case_settings)
    opts = {**rs.impact_options, "settings": dict(dem_settings), "out_dir": str(out_dir)}
    return replace(rs, impact_model="dem", impact_options=opts)


def case_columns(scenario, case_settings: dict, dem_settings: dict, out_dir,
                 figures=None) -> dict:
    """The response and exposure columns (:mod:`hislo.study.columns`) of a member's case;
    the force columns are the member's own figures already. ``figures(case)`` (optional)
    adds the figures it names that are not columns (None as NaN)."""
    from hislo.study.case import run_case
    from hislo.study.columns import BY_NAME, case_row

    case = run_case(scenario, member_case_settings(case_settings, dem_settings, out_dir))
    cols = {k: v for k, v in case_row(case).items()
            if k not in BY_NAME or BY_NAME[k].stage != "impact"}
    if figures is not None:
        cols.update({k: math.nan if v is None else v for k, v in figures(case).items()
                     if k not in cols})
    return cols


def run_case_ensemble(scenario, settings, seeds, out_dir, *, executor: str = "serial",
                      workers: int | None = None, scheduler: str | None = None,
                      on_member=None, run_dir=None, figures=None):
    """``hislo run --impact dem --seeds``: one whole case per seed (DEM, truck and seat,
    shift exposure), tabulated as :func:`run_dem_ensemble` does, in ``out_dir``.

    Parameters
    ----------
    scenario : Scenario
    settings : hislo.study.case.RunSettings
        The run's settings (impact model ``dem``; its ``settings`` option the members'
        DumpSettings, the seed replaced by each member's).
    seeds : sequence of int, or str
        As :func:`run_dem_ensemble`.
    run_dir, figures
        As :func:`run_dem_ensemble` (where the members' DEM runs go; figures added to
        each member's row).

    Returns
    -------
    EnsembleResult, RunSettings
        The ensemble, and the settings of the first seed's case (its run resumes from
        ``out_dir/seed_<first>``, or ``run_dir/seed_<first>``: the main job reports that
        member in full).
    """
    from hislo.dumping.settings import DumpSettings

    if settings.impact_model != "dem":
        raise InputError("--seeds", str(seeds), "only with --impact dem",
                         "the analytic impact models have no random input")
    from hislo.study.coupling import check_coupling, is_two_way

    check_coupling(settings)  # a two-way case's vibration model, before any member
    dem = settings.impact_options.get("settings") or {}
    dem = dem if isinstance(dem, DumpSettings) else DumpSettings(**dict(dem))
    if is_two_way(settings):  # each member a two-way DEM run (run_member)
        dem = dem.model_copy(update={"coupling": "two-way"})
    case = {**settings.as_dict(), "spinal": True}
    case["impact_options"] = {k: v for k, v in case["impact_options"].items()
                              if k not in ("settings", "out_dir")}  # the member's own
    res = run_dem_ensemble(scenario, dem, seeds, out_dir, executor=executor, workers=workers,
                           scheduler=scheduler, on_member=on_member, case_settings=case,
                           run_dir=run_dir, figures=figures)
    first = res.seeds[0]
    member = dem.model_copy(update={"seed": first}).model_dump(mode="json")
    runs = Path(out_dir if run_dir is None else run_dir)
    return res, member_case_settings(case, member, runs / f"seed_{first}")


def load_member(folder: Path, key: str) -> dict | None:
    """The finished member in ``folder`` (its ``member.json``), or None if not finished.

    Raises
    ------
    InputError
        ``member.json`` was written for other inputs (another scenario or settings).
    """
    path = folder / MEMBER_FILE
    if not path.is_file():
        return None
    record = json.loads(path.read_text(encoding="utf-8"))
    if record.get("key") != key:
        raise InputError("out", str(folder.parent), "a new folder, or the folder of an ensemble "
                         "with the same scenario and settings",
                         f"{path} holds a member of another run: choose another --out to "
                         "keep it, or give --fresh to delete it and start over")
    return record


# -- the ensemble -------------------------------------------------------------------------

@dataclass
class EnsembleResult:
    """Outcome of :func:`run_dem_ensemble`.

    Attributes
    ----------
    seeds : tuple of int
    members, summary : dict of str to list
        The two tables as columns (``ensemble_members.csv``, ``ensemble_summary.csv``).
    computed, resumed : list of int
        Seeds computed in this call / taken finished from ``out_dir``.
    wall_s : dict of int to float
        Wall-clock time of each member's run [s] (as recorded when it was computed).
    """

    seeds: tuple[int, ...]
    members: dict[str, list]
    summary: dict[str, list]
    computed: list[int] = field(default_factory=list)
    resumed: list[int] = field(default_factory=list)
    wall_s: dict[int, float] = field(default_factory=dict)
    out_dir: Path | None = None
    files: list[Path] = field(default_factory=list)


def run_dem_ensemble(scenario, settings=None, seeds: Sequence[int] | str = (1,),
                     out_dir: str | os.PathLike = "hislo-results/ensemble", *,
                     executor: str = "serial", workers: int | None = None,
                     scheduler: str | None = None, body=None,
                     on_member: Callable[[dict, str], None] | None = None,
                     case_settings: dict | None = None, run_dir=None,
                     figures=None) -> EnsembleResult:
    """Run ``scenario`` once per seed with the DEM and tabulate the members and their spread.

    Parameters
    ----------
    scenario : hislo.scenario.Scenario
    settings : hislo.dumping.settings.DumpSettings, optional
        Every member's settings; its ``seed`` is replaced by the member's.
    seeds : sequence of int, or str
        The seeds, or ``--seeds`` text (:func:`parse_seeds`).
    out_dir : path
        The ensemble folder (layout in the module docstring); resumes when it exists.
    executor, workers, scheduler
        Study executor (``serial``, ``processes``, ``dask``), its worker count (default:
        as many as members to compute, at most the CPU count) and the address of an existing
        dask scheduler (:func:`hislo.study.executors.make_executor`).
    body : PartMesh, optional
        The user's own body mesh.
    on_member : callable(record, how), optional
        Called as each member is known, ``how`` = ``"computed"`` or ``"resumed"``.
    case_settings : dict, optional
        RunSettings (as a dict) of a whole case per member (:func:`run_case_ensemble`).
    run_dir : path, optional
        Where the members' DEM runs go, ``run_dir/seed_<n>`` (default ``out_dir/seed_<n>``,
        beside ``member.json``): the folders of another ensemble of the same runs, resumed
        there and not recomputed (``hislo reproduce thesis --coupling both --seeds``: the
        one-way cases on the thesis tables' members).
    figures : callable, optional
        With ``case_settings``: a module-level function of the member's CaseResult whose
        figures join the row where the row has no figure of that name
        (:func:`case_columns`).

    Raises
    ------
    SimulationError
        A member failed; the finished members are kept and written, a rerun computes
        only the missing ones.
    """
    from hislo.dumping.settings import DumpSettings
    from hislo.scenario import scenario_to_dict

    seeds = parse_seeds(seeds) if isinstance(seeds, str) else _check_seeds(seeds)
    settings = settings or DumpSettings()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scen = scenario_to_dict(scenario)
    payloads, records = {}, {}
    for seed in seeds:
        runs = None if run_dir is None else Path(run_dir) / f"seed_{seed}"
        payloads[seed] = seed_payload(scen, settings, seed, out / f"seed_{seed}", body,
                                      case_settings, runs, figures)
        records[seed] = load_member(out / f"seed_{seed}", payloads[seed]["key"])
    result = EnsembleResult(seeds, {}, {}, out_dir=out)
    for seed in seeds:
        if records[seed] is not None:
            result.resumed.append(seed)
            _notify(on_member, records[seed], "resumed")
    todo = [s for s in seeds if records[s] is None]
    errors = _compute_members(todo, payloads, records, result, out, executor, workers,
                              scheduler, on_member)
    _tabulate(result, records, out)
    if errors:
        raise SimulationError(f"{len(errors)} of {len(seeds)} ensemble members failed ("
                              + "; ".join(f"seed {s}: {e}" for s, e in sorted(errors.items()))
                              + f"). The {len(seeds) - len(errors)} finished members are kept "
                              f"in {out}; run the same command again to compute the others")
    return result


def _check_seeds(seeds: Sequence[int]) -> tuple[int, ...]:
    seeds = tuple(int(s) for s in seeds)
    if not seeds or min(seeds) < 0 or len(set(seeds)) != len(seeds):
        raise InputError("seeds", list(seeds), "one or more distinct integers >= 0")
    return seeds


def _notify(on_member, record: dict, how: str) -> None:
    if on_member is not None:
        on_member(record, how)


def _compute_members(todo, payloads, records, result, out, executor, workers, scheduler,
                     on_member) -> dict[int, str]:
    """Run the members in ``todo``; rewrite the tables as each finishes. Returns errors."""
    from hislo.study.executors import make_executor

    errors: dict[int, str] = {}
    if not todo:
        return errors
    if workers is None:
        workers = max(1, min(len(todo), os.cpu_count() or 1))
    with make_executor(executor, workers, scheduler) as ex:
        items = ((seed, payloads[seed]) for seed in todo)
        for seed, outcome in ex.map_unordered(run_member, items):
            if not outcome["ok"]:
                errors[seed] = f"{outcome['error_type']}: {outcome['error']}"
                continue
            records[seed] = outcome["value"]
            result.computed.append(seed)
            _notify(on_member, records[seed], "computed")
            _tabulate(result, records, out)
    return errors


def _tabulate(result: EnsembleResult, records: dict, out: Path) -> None:
    """Members and summary of the finished members, in ``result`` and on disk (atomic)."""
    rows = [records[s]["row"] for s in result.seeds if records.get(s) is not None]
    result.wall_s = {s: records[s].get("wall_s", math.nan) for s in result.seeds
                     if records.get(s) is not None}
    if not rows:
        return
    result.members = rows_to_columns(rows)
    result.summary = ensemble_summary(result.members)
    result.files = list(write_ensemble_tables(out, rows))


__all__ = ["EnsembleResult", "MEMBER_FILE", "case_columns", "cushioning_percent",
           "load_member", "member_key", "member_row", "parse_seeds", "run_case_ensemble",
           "run_dem_ensemble", "run_member", "seed_payload"]
