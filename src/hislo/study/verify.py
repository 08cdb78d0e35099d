"""Checking a recommendation with the DEM: seed ensembles of the recommended plan, the
scenario's plan and the runner-up, and whether the gain exceeds the scatter.

The loading-plan search (:func:`hislo.study.optimise.optimise_plan`) ranks plans with a
fast analytic impact model; :func:`verify_recommendation` runs each of three plans as a DEM
seed ensemble, one whole case a seed (DEM force, truck and seat response, shift exposure:
:func:`hislo.study.dem_ensemble.run_case_ensemble` on the study executors, resumable), and
reports for each the objective's mean and Student-t 95 % interval over the seeds
(:func:`hislo.study.ensemble.mean_interval`) and the peak dynamic load (per member the
largest of its passes' ``pass<k>_peak_dynamic_force_kN``).

**The plans.** ``recommended`` (the search's best), ``scenario`` (the plan the mine runs
now) and ``runner-up``: the best other plan the search allowed (within the budget, inside
the search model's range unless out-of-range plans were allowed) with another dumping
height or door time than the recommendation. The DEM dumps each pass in one stream (it
does not model sub-passes): a plan that differs from another only in M gets the same DEM
load, its exposure differing only by the cycle's bookkeeping, so the runner-up is taken
among the plans the DEM can tell apart. Plans that coincide are run once.

**The gain and its uncertainty.** gain = mean(scenario) − mean(recommended) of the
objective (positive: the recommendation lowers it). Its 95 % interval is Welch's
t-interval of a difference of two means with unequal variances,

    gain ± t_{0.975, ν} √(s₁²/n₁ + s₂²/n₂),   ν = (s₁²/n₁ + s₂²/n₂)² /
        ((s₁²/n₁)²/(n₁ − 1) + (s₂²/n₂)²/(n₂ − 1))   (Welch–Satterthwaite)

(``scipy.stats.t``). The members are treated as independent: the same seed gives the
same fill at two heights, but the chaotic discharge decorrelates the runs, and an
unpaired interval is the cautious choice. Verdict: ``confirmed`` when the interval lies
above 0, ``contradicted`` when it lies below 0 (the DEM finds the recommendation worse),
``not confirmed`` when it contains 0 (the gain is within the scatter), ``no interval``
with fewer than two seeds per plan.

**Cost.** Full size (``mass_scale`` = 1, the default) is what the verdict is for: a
member took 4.5–11 min wall on the shared 2-core machine (BENCHMARKS.md), so three plans
of four seeds are 12 members, one to two hours with two workers. ``mass_scale`` < 1 runs a
fraction of every pass's mass for a quick look: its loads and exposures are those of a
smaller load, comparable between the plans of that check only, never the site's figures.

Output (``out_dir``): ``H<h>m_M<m>_door<t>s/`` one ensemble folder a plan, named by it so
that a later check of the same plan resumes its members (ensemble_members.csv,
ensemble_summary.csv, seed_<n>/), ``verification.csv`` (one row a plan) and the
``verification`` block of ``recommendation.json`` / ``summary.json``.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np

from hislo.errors import InputError
from hislo.study.ensemble import CONFIDENCE, mean_interval
from hislo.units import option_parser, parse_choice, parse_quantity

VERIFY_MODELS = ("dem",)
"""Impact models a recommendation can be checked with."""
VERIFICATION_FILE = "verification.csv"
PEAK = "peak_dynamic_force_kN"

VERIFY_HELP = ("Check the recommendation with an ensemble of DEM runs (dem): the recommended "
               "plan, the scenario's plan and the runner-up, --seeds (hislo run: "
               "--verify-seeds) runs each; writes "
               "verification.csv and says whether the gain exceeds the scatter. Slow at full "
               "size: minutes per run (docs/study.md).")
SEEDS_HELP = ("Seeds of each verification ensemble: a count N (seeds 1..N) or a list 1,2,3 "
              "(with --verify).")
MASS_SCALE_HELP = ("Fraction of every pass's mass the verification runs simulate, 0 < f <= 1 "
                   "(default 1: full size). Below 1 a quick check: the loads and exposures "
                   "are those of a smaller load, comparable only between its plans.")


def _seeds(text):
    from hislo.study.dem_ensemble import parse_seeds

    return ",".join(map(str, parse_seeds(text)))


VERIFY_MODEL = option_parser(parse_choice, VERIFY_MODELS, "--verify")
VERIFY_SEEDS = option_parser(_seeds)
VERIFY_MASS_SCALE = option_parser(parse_quantity, "1", "--verify-mass-scale", what="a fraction",
                                  low=0, high=1, low_open=True)


# -- statistics ---------------------------------------------------------------------------

def welch_interval(a, b, confidence: float = CONFIDENCE) -> dict:
    """mean(a) − mean(b) and its Welch t-interval (unequal variances).

    Parameters
    ----------
    a, b : sequence of float
        Member values of two ensembles (finite).
    confidence : float
        Confidence level [-].

    Returns
    -------
    dict
        ``difference``, ``low``, ``high``, ``dof`` (Welch–Satterthwaite ν; inf when both
        spreads are 0) and ``n`` = (len(a), len(b)); NaN interval with fewer than two
        values in either.
    """
    from scipy import stats

    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = float(a.mean() - b.mean()) if a.size and b.size else math.nan
    out = {"difference": diff, "low": math.nan, "high": math.nan, "dof": math.nan,
           "n": [int(a.size), int(b.size)]}
    if a.size < 2 or b.size < 2:
        return out
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    se = math.sqrt(va + vb)
    if se == 0.0:
        return {**out, "low": diff, "high": diff, "dof": math.inf}
    dof = (va + vb) ** 2 / (va ** 2 / (a.size - 1) + vb ** 2 / (b.size - 1))
    half = float(stats.t.ppf(0.5 + confidence / 2.0, dof)) * se
    return {**out, "low": diff - half, "high": diff + half, "dof": float(dof)}


def gain_verdict(interval: dict) -> str:
    """``confirmed`` (interval above 0), ``contradicted`` (below 0), ``not confirmed``
    (contains 0) or ``no interval`` (fewer than two seeds in a plan)."""
    lo, hi = interval["low"], interval["high"]
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "no interval"
    if lo > 0:
        return "confirmed"
    if hi < 0:
        return "contradicted"
    return "not confirmed"


def member_peaks_kN(members: dict) -> list[float]:
    """Per member the largest of its passes' dynamic peaks ``pass<k>_peak_dynamic_force_kN``
    [kN] (the DEM's: not the ``pass<k>_momentum_flux_peak_dynamic_force_kN`` check)."""
    cols = [k for k in members if re.fullmatch(r"pass\d+_" + PEAK, k)]
    if not cols:
        return [math.nan] * len(members.get("seed", []))
    return [float(np.nanmax([members[c][i] for c in cols]))
            for i in range(len(members[cols[0]]))]


def plan_stats(members: dict, column: str) -> dict:
    """Objective and peak load of one ensemble: n, mean, std, 95 % interval, the values."""
    values = [float(v) for v in (member_peaks_kN(members) if column == PEAK
                                 else members[column]) if np.isfinite(v)]
    peaks = [v for v in member_peaks_kN(members) if np.isfinite(v)]
    mean, std, lo, hi = mean_interval(values)
    pm, ps, plo, phi = mean_interval(peaks)
    return {"n": len(values), "seeds": [int(s) for s in members["seed"]], "values": values,
            "mean": mean, "std": std, "ci95_low": lo, "ci95_high": hi,
            "peak_mean_kN": pm, "peak_std_kN": ps, "peak_ci95_low_kN": plo,
            "peak_ci95_high_kN": phi}


# -- the plans ----------------------------------------------------------------------------

PLAN_KEYS = ("dump_height_m", "sub_passes", "door_opening_time_s")


def _plan(row: dict) -> tuple:
    return (round(float(row["dump_height_m"]), 9), int(row["sub_passes"]),
            round(float(row["door_opening_time_s"]), 9))


def runner_up(result) -> dict | None:
    """The best other plan the search allowed, with another H_t or door time than the
    recommendation (the DEM does not model sub-passes); None if there is none."""
    col, best = result.column, result.best
    allow = result.model_range.get("allow_out_of_range", False)
    rows = [r for r in result.table.rows() if r.get("within_budget")
            and (allow or r.get("model_in_range", True))
            and _plan(r)[::2] != _plan(best)[::2]]
    return min(rows, key=lambda r: r[col]) if rows else None


def verification_plans(result) -> list[tuple[str, dict]]:
    """(role, row) of the recommended, the scenario's and the runner-up plan; a plan that
    is two of them is one entry with both roles (``recommended+scenario``)."""
    out: list[tuple[str, dict]] = []
    for role, row in (("recommended", result.best), ("scenario", result.reference),
                      ("runner-up", runner_up(result))):
        if row is None:
            continue
        same = next((i for i, (_, r) in enumerate(out) if _plan(r) == _plan(row)), None)
        if same is None:
            out.append((role, row))
        else:
            out[same] = (out[same][0] + "+" + role, out[same][1])
    return out


# -- the check ----------------------------------------------------------------------------

def check_dem_settings(dem_settings: dict | None, mass_scale: float = 1.0,
                       verify: str | None = "dem") -> dict:
    """The verification runs' DumpSettings fields, checked before any work (an unknown
    field or a value out of its bounds is an InputError naming it)."""
    from pydantic import ValidationError

    from hislo.dumping.settings import DumpSettings

    if not verify:
        raise InputError("verify", verify, "dem")

    fields = {**(dem_settings or {}), "mass_scale": mass_scale}
    try:
        DumpSettings(**fields)
    except (ValidationError, TypeError) as exc:
        raise InputError("dem_settings", dem_settings, "DumpSettings fields within their "
                         "bounds (hislo dem run --help)", str(exc).splitlines()[0]) from None
    return fields


def plan_folder(row: dict, mass_scale: float = 1.0) -> str:
    """The ensemble folder of a plan, named by it (``H6.260m_M0_door1s``, with
    ``_mass0.1`` below full size): a later check of the same plan, in whatever role,
    resumes its members."""
    h, m, door = _plan(row)
    return f"H{h:.3f}m_M{m}_door{door:g}s" + ("" if mass_scale == 1 else f"_mass{mass_scale:g}")


def dem_case_settings(result, mass_scale: float, dem_settings: dict | None):
    """The RunSettings of the verification cases: the search's vibration model and sample
    rate, the ``dem`` impact model with ``mass_scale`` and the user's DumpSettings fields,
    up to the exposure (the impact only for the peak-force objective)."""
    from hislo.study.case import RunSettings

    if not (np.isfinite(mass_scale) and 0 < mass_scale <= 1):
        raise InputError("mass_scale", mass_scale, "0 < mass_scale <= 1")
    search = RunSettings.from_dict(result.settings)
    dem = check_dem_settings(dem_settings, float(mass_scale))
    upto = "impact" if result.objective == "peak-force" else "exposure"
    return replace(search, impact_model="dem", impact_options={"settings": dem}, upto=upto)


def verify_recommendation(result, scenario, seeds="4", *, mass_scale: float = 1.0,
                          dem_settings: dict | None = None,
                          out_dir="hislo-results/optimise/verification",
                          executor: str = "serial", workers: int | None = None,
                          scheduler: str | None = None, on_member=None) -> dict:
    """Run DEM ensembles of the recommended, the scenario's and the runner-up plan.

    Parameters
    ----------
    result : OptimisationResult
        The search; its ``verification`` is set to the returned block and its
        explanation's sentences gain the check in words (``DEM check: ...``).
    scenario : Scenario
        The scenario the search ran on.
    seeds : sequence of int, or str
        Seeds of each ensemble (``"4"``: 1..4; ``"1,2"``).
    mass_scale : float
        Fraction of every pass's mass simulated (1: full size) [-].
    dem_settings : dict, optional
        Other :class:`hislo.dumping.settings.DumpSettings` fields of the members.
    out_dir : path
        One ensemble folder a plan (:func:`plan_folder`) and ``verification.csv``; a
        rerun resumes.
    executor, workers, scheduler, on_member
        As :func:`hislo.study.dem_ensemble.run_case_ensemble`.

    Returns
    -------
    dict
        The ``verification`` block (:func:`verification_block`).
    """
    from hislo.study.dem_ensemble import run_case_ensemble
    from hislo.study.recommend import plan_scenario

    settings = dem_case_settings(result, mass_scale, dem_settings)
    out = Path(out_dir)
    plans = []
    for role, row in verification_plans(result):
        folder = out / plan_folder(row, mass_scale)
        ens, _ = run_case_ensemble(plan_scenario(scenario, row), settings, seeds, folder,
                                   executor=executor, workers=workers, scheduler=scheduler,
                                   on_member=on_member)
        plans.append({"role": role, **{p: row[p] for p in PLAN_KEYS},
                      "search_value": row[result.column],
                      "search_in_range": bool(row.get("model_in_range", True)),
                      "folder": str(folder),
                      **plan_stats(ens.members, result.column)})
    block = verification_block(result, plans, mass_scale)
    write_verification(out, block)
    result.verification = block
    result.explanation.setdefault("sentences", []).extend(
        "DEM check: " + w for w in block["words"])  # the report and the console say it
    return block


def verification_block(result, plans: list[dict], mass_scale: float) -> dict:
    """The plans' statistics, each plan's gain over the scenario's with its Welch interval
    and verdict, and the verdict on the recommendation in words."""
    col = result.column
    ref = next(p for p in plans if "scenario" in p["role"].split("+"))
    for p in plans:
        if p is ref:
            p["gain"] = None
            continue
        iv = welch_interval(ref["values"], p["values"])
        p["gain"] = {**iv, "verdict": gain_verdict(iv),
                     "search_gain": ref["search_value"] - p["search_value"]}
    rec = next(p for p in plans if "recommended" in p["role"].split("+"))
    block = {"impact_model": "dem", "objective": result.objective, "column": col,
             "mass_scale": mass_scale, "confidence": CONFIDENCE,
             "search_model": result.settings.get("impact_model"),
             "interval_method": "Student-t 95 % interval of each plan's mean; gain: Welch "
                                "t-interval of the difference of the means (unequal "
                                "variances, unpaired members)",
             "plans": plans,
             "verdict": rec["gain"]["verdict"] if rec["gain"] else "same plan"}
    block["words"] = verification_words(block)
    block["verdict_words"] = _verdict_words(rec, _unit(col))
    return block


def _unit(column: str) -> str:
    from hislo.study.columns import BY_NAME

    return BY_NAME[column].unit if column in BY_NAME else "kN"


def verification_words(block: dict) -> list[str]:
    """The check in sentences: each plan's interval, then the verdict on the gain."""
    col, unit = block["column"], _unit(block["column"])
    out = []
    scale = "" if block["mass_scale"] == 1 else (
        f" at {block['mass_scale']:g} of the pass mass (a quick check: the figures are those "
        "of a smaller load, comparable only between these plans)")
    out.append(f"DEM check{scale}: {col} mean and 95 % interval over the seeds.")
    for p in block["plans"]:
        ci = (f"[{p['ci95_low']:.4g}, {p['ci95_high']:.4g}]" if np.isfinite(p["ci95_low"])
              else "(no interval: one seed)")
        g = p["gain"]
        gain = (f"; gain over the scenario's plan {g['difference']:.4g} {unit} "
                f"[{g['low']:.4g}, {g['high']:.4g}]: {g['verdict']}"
                if g and np.isfinite(g["low"]) else "")
        out.append(f"{p['role']}: H_t = {p['dump_height_m']:.3f} m, M = {int(p['sub_passes'])}: "
                   f"{p['mean']:.4g} {unit} {ci}, peak load {p['peak_mean_kN']:.4g} kN, "
                   f"n = {p['n']} seeds (the {block['search_model']} search gave "
                   f"{p['search_value']:.4g}){gain}.")
    rec = next(p for p in block["plans"] if "recommended" in p["role"].split("+"))
    out.append(_verdict_words(rec, unit))
    if any(int(p["sub_passes"]) > 0 for p in block["plans"]):
        out.append("The DEM dumps each pass in one stream (no sub-passes): a plan's M only "
                   "changes its cycle and record there.")
    return out


def _verdict_words(rec: dict, unit: str) -> str:
    g = rec["gain"]
    if g is None:
        return ("The recommendation is the scenario's plan: there is no gain to confirm; "
                "the rows above show how far the runner-up is from it.")
    iv = f"{g['difference']:.4g} {unit}, 95 % interval [{g['low']:.4g}, {g['high']:.4g}]"
    search = f"the search model predicted {g['search_gain']:.4g}"
    return {"confirmed": f"The DEM confirms the gain: {iv}, above 0 ({search}).",
            "contradicted": f"The DEM contradicts the gain: the recommended plan is worse, "
                            f"{iv} ({search}).",
            "not confirmed": f"The DEM cannot confirm the gain: {iv} contains 0, the gain is "
                             f"within the scatter of {g['n'][0]} and {g['n'][1]} seeds "
                             f"({search}); more seeds narrow the interval.",
            "no interval": f"The DEM cannot confirm the gain: one seed per plan gives no "
                           f"interval (difference {g['difference']:.4g} {unit}, {search}); "
                           "run at least two seeds."}[g["verdict"]]


def verification_rows(block: dict) -> dict[str, list]:
    """``verification.csv``: one row a plan, the unit in every column name."""
    col = block["column"]
    rows = []
    for p in block["plans"]:
        g = p["gain"] or {}
        rows.append({"role": p["role"], **{k: p[k] for k in PLAN_KEYS},
                     "n_seeds": p["n"], "seeds": " ".join(map(str, p["seeds"])),
                     "mass_scale": block["mass_scale"], f"mean_{col}": p["mean"],
                     f"std_{col}": p["std"], f"ci95_low_{col}": p["ci95_low"],
                     f"ci95_high_{col}": p["ci95_high"], f"mean_{PEAK}": p["peak_mean_kN"],
                     f"ci95_low_{PEAK}": p["peak_ci95_low_kN"],
                     f"ci95_high_{PEAK}": p["peak_ci95_high_kN"],
                     f"gain_{col}": g.get("difference", math.nan),
                     f"gain_ci95_low_{col}": g.get("low", math.nan),
                     f"gain_ci95_high_{col}": g.get("high", math.nan),
                     "gain_verdict": g.get("verdict", ""),
                     f"search_{col}": p["search_value"],
                     "search_model_in_range": p["search_in_range"], "folder": p["folder"]})
    return {k: [r[k] for r in rows] for k in rows[0]}


def write_verification(out_dir, block: dict) -> Path:
    """Write ``verification.csv`` (atomic) in ``out_dir``."""
    from hislo.io import write_csv_atomic

    return write_csv_atomic(Path(out_dir) / VERIFICATION_FILE, verification_rows(block))


def print_verification(console, block: dict) -> None:
    """The check in words on ``console`` (plain text, styled labels)."""
    from hislo.console import styled

    style = {"confirmed": "bold green", "contradicted": "bold red"}.get(block["verdict"],
                                                                       "bold yellow")
    for w in block["words"]:
        console.print(styled("DEM check", f": {w}", style if w.startswith("The DEM")
                             else "bold"))


__all__ = ["VERIFICATION_FILE", "gain_verdict", "plan_stats", "print_verification",
           "runner_up", "verification_block", "verification_plans", "verify_recommendation",
           "welch_interval", "write_verification"]
