"""The two-way case: the DEM run with the body on the truck's suspension (issue 17.3).

With the ``dem`` impact model and its option ``coupling = "two-way"`` (``hislo run
--impact dem --impact-options '{"coupling": "two-way"}'``, or ``settings`` with
``coupling = "two-way"``), :func:`hislo.study.case.run_case` does not compute the
response from the force history afterwards: this layer, which may import both the
dumping and the vibration packages, builds the scenario's truck as the coupled body
(:func:`hislo.vibration.coupled.truck_body_for`), runs the DEM with it
(:func:`hislo.dumping.impact.dem_run`) and takes the response recorded during the run
(``DumpResult.response``). No mass schedule is applied: the rock reaches the truck
through the contacts only, so nothing is counted twice (docs/cosimulation.md).

After the DEM's last sample the rock is at rest on the body; the truck goes on ringing
under it. As the one-way chain holds the DEM's last force sample for a longer record
(:func:`hislo.study.case.response_until_decayed`), the coupled truck is carried on here
with the rock rigid on it (:class:`hislo.vibration.carry.CarriedTail`: its mass,
centroid and inertia added to the load body, its weight the load), at its own coupling
interval, until the exposure point's response has decayed
(:data:`hislo.study.case.DECAY_FRACTION`). (A run without the rock's state at its end
holds the last wrench instead.)
"""

from __future__ import annotations

import copy
import time

import numpy as np

from hislo.errors import InputError
from hislo.signals import Response
from hislo.study.case import (DECAY_FRACTION, DECAY_TAIL_MAX_S, _longer_force, decay_ratio,
                              exposure_point, loading_times)


def is_two_way(settings) -> bool:
    """Whether a case of ``settings`` (RunSettings) is a two-way coupled DEM run: the
    ``dem`` model with ``coupling = "two-way"`` as its option or in its ``settings``."""
    return settings.impact_model == "dem" and "two-way" in _given(settings.impact_options)


COUPLING_CHOICES = ("one-way", "two-way")
"""``--coupling`` of ``hislo run`` and ``hislo optimise`` (the DEM runs of the command)."""

COUPLING_HELP = ("How the DEM runs are coupled to the truck (a choice, no unit): one-way "
                 "(the default: the body is held fixed while the rock lands and its force "
                 "history is put on the truck model afterwards, the rock's mass added pass "
                 "by pass, as in the thesis) or two-way (the body moves on the truck's "
                 "suspension while the rock lands: the rock's contacts push the truck, the "
                 "body's motion acts back on the rock, and the seat's response is the one "
                 "recorded during the DEM run; slower, docs/cosimulation.md).")
"""The words of ``--coupling`` common to the commands (each adds where two-way applies)."""


def _given(options: dict) -> set[str]:
    """The couplings an impact-options dict names (``coupling``, ``settings.coupling``)."""
    dem = options.get("settings") or {}
    inner = dem.get("coupling") if isinstance(dem, dict) else getattr(dem, "coupling", None)
    return {c for c in (options.get("coupling"), inner) if c is not None}


def with_coupling(settings, coupling: str | None, option: str = "--coupling"):
    """``settings`` (RunSettings) with the ``--coupling`` option applied, checked before
    any work.

    ``None`` (not given) leaves the settings as they are. With the ``dem`` impact model
    the coupling becomes its ``coupling`` option (as ``--impact-options '{"coupling":
    "two-way"}'`` does); an analytic model is one-way by nature, so ``one-way`` changes
    nothing and ``two-way`` is refused.

    Raises
    ------
    InputError
        ``two-way`` with another impact model than ``dem``; a coupling that contradicts
        the one in the impact options; two-way with a vibration model other than
        ``multibody`` without options.
    """
    if coupling is not None and coupling not in COUPLING_CHOICES:
        raise InputError(option, coupling, " or ".join(COUPLING_CHOICES))
    if coupling is None or (coupling == "one-way" and settings.impact_model != "dem"):
        check_coupling(settings)
        return settings
    if settings.impact_model != "dem":
        raise InputError(option, coupling, f"one-way with --impact {settings.impact_model} "
                         "(two-way needs --impact dem)",
                         "an analytic impact model gives the force on a fixed body only; "
                         "the two-way run is a DEM run with the body on the truck's "
                         "suspension: --impact dem --coupling two-way")
    other = _given(settings.impact_options) - {coupling}
    if other:
        raise InputError(option, coupling, f"{other.pop()}, as --impact-options says, or "
                         "leave the coupling out of one of the two")
    from dataclasses import replace

    new = replace(settings, impact_options={**settings.impact_options, "coupling": coupling})
    check_coupling(new)
    return new


def check_coupling(settings) -> None:
    """Refuse, before any work, a two-way case whose vibration model is not the coupled
    body's (:func:`is_two_way`; the same check the run makes when it starts)."""
    if is_two_way(settings):
        _check_vibration(settings)


def coupling_words(response: Response) -> str | None:
    """"two-way coupled (coupling interval X s)" for a response recorded in a two-way
    run (its ``meta``), None otherwise (summary.json ``vibration``, the report)."""
    meta = response.meta
    if meta.get("coupling") != "two-way":
        return None
    return f"two-way coupled (coupling interval {meta.get('coupling_dt_s', float('nan')):.3g} s)"


def _check_vibration(settings) -> None:
    """The coupled body is the scenario's multibody truck model: another vibration model
    or its options would not be what the response came from."""
    if settings.vibration_model != "multibody" or settings.vibration_options:
        raise InputError("vibration model with coupling two-way",
                         f"{settings.vibration_model} {dict(settings.vibration_options)}",
                         "multibody with no options (the coupled body is the scenario's "
                         "truck model, hislo.vibration.coupled.truck_body_for)")


def two_way_stages(scenario, settings, times: dict):
    """Force and response of a two-way coupled DEM case.

    Returns
    -------
    tuple
        (ForceHistory, Response, times, timings): the DEM's force history (its last
        sample held over the decay tail), the response recorded in the run and carried
        on over the tail, :func:`loading_times` with ``decay_ratio``, and the wall times
        of the ``impact`` (the coupled DEM run) and ``response`` (the tail) stages [s].
    """
    from hislo.dumping.impact import dem_run, dump_settings
    from hislo.vibration.carry import CarriedTail
    from hislo.vibration.coupled import truck_body_for

    _check_vibration(settings)
    opts = settings.impact_options
    dem = dump_settings(opts.get("settings"), "two-way")
    body = truck_body_for(scenario, dem, points=settings.points)
    t0 = time.perf_counter()
    grid = np.array([0.0, 1.0 / settings.sample_rate_hz])  # dem_run reads the rate only
    force, recorded, final = dem_run(scenario, grid, settings=dem, out_dir=opts.get("out_dir"),
                                     progress=bool(opts.get("progress", False)),
                                     coupled_body=body,
                                     fill_cache_dir=opts.get("fill_cache_dir"))
    timings = {"impact": time.perf_counter() - t0}
    t0 = time.perf_counter()
    response = _on_grid(recorded, force.time_s, body.model_note)
    body_end, resting = final
    tail = (CarriedTail(body_end, resting, float(force.time_s[-1])) if resting is not None
            else _HeldTail(body_end, float(force.time_s[-1])))
    point = exposure_point(settings)
    while True:
        ratio = decay_ratio(response, point) if point in response.accel_m_s2 else 0.0
        old = times["decay_tail_s"]
        if ratio <= DECAY_FRACTION or old >= DECAY_TAIL_MAX_S:
            break
        times = loading_times(scenario, 2.0 * old)
        force = _longer_force(force, scenario, settings, times, old)
        response = tail.extend(response, force.time_s)
    timings["response"] = time.perf_counter() - t0
    return force, response, {**times, "decay_ratio": ratio}, timings


def _on_grid(recorded: Response, time_s: np.ndarray, note: dict) -> Response:
    """The recorded response interpolated on the force history's grid, its ``meta`` with
    the truck model's note (calibrated, source) and ``mass_schedule`` False."""
    acc = {p: np.column_stack([np.interp(time_s, recorded.time_s, a[:, k]) for k in range(3)])
           for p, a in recorded.accel_m_s2.items()}
    return Response(time_s, acc, recorded.model, recorded.dof_labels, recorded.provenance,
                    {**note, **recorded.meta, "mass_schedule": False})


class _HeldTail:
    """The coupled body after the DEM's end, carried on with its last wrench held (the
    load at rest): a copy, advanced one coupling interval per update."""

    def __init__(self, body, t_end_s: float):
        self.body = copy.deepcopy(body)
        state = np.asarray(body.state(), float)
        self.t0_sys = float(state[0])  # the body's time at the DEM's last sample
        self.offset = t_end_s - self.t0_sys  # global = system time + offset
        self.wrench = state[-6:]
        self.t_sys = self.t0_sys

    def extend(self, response: Response, time_s: np.ndarray) -> Response:
        """``response`` continued on the longer grid ``time_s`` (a superset at its start)."""
        h = self.body.interval_s
        while self.t_sys + self.offset < time_s[-1]:
            self.t_sys += h
            self.body.update(self.t_sys, self.wrench[:3], self.wrench[3:])
        rec = self.body.response()
        keep = rec.time_s > self.t0_sys + 1e-12
        return response.continued(time_s, rec.time_s[keep] + self.offset,
                                  {p: rec.accel_m_s2[p][keep] for p in response.points})


# -- one-way against two-way (hislo reproduce thesis --coupling) ------------------------

COUPLINGS = ("one-way", "two-way", "both")
"""``--coupling`` of ``hislo reproduce thesis``: the DEM runs compared in
``coupling_comparison.csv`` (``one-way``: none, the thesis's chain alone)."""

_POINTS = ("seat", "lumbar", "cervical")
COMPARISON_QUANTITIES = (
    [("pass1_peak_dynamic_force_kN", "kN"), ("pass2_peak_dynamic_force_kN", "kN"),
     ("pass2_peak_total_force_kN", "kN"), ("static_load_kN", "kN"),
     ("cushioning_percent", "%")]
    + [(f"{p}_rms_{ax}_m_s2", "m/s2") for p in _POINTS for ax in "xyz"]
    + [("loading_a_w_z_m_s2", "m/s2"), ("loading_vdv_z_m_s1_75", "m/s1.75"),
       ("a8_m_s2", "m/s2"), ("vdv8_m_s1_75", "m/s1.75"), ("s_ed_MPa", "MPa")])
"""The figures of ``coupling_comparison.csv`` (name with unit, unit): pass peaks and
cushioning of the DEM force (docs/impact.md "Force figures"), the unweighted r.m.s. at
the operator points over the record, the seat's frequency-weighted vertical r.m.s. and
VDV of one load (ISO 2631-1), A(8), VDV(8) and ISO 2631-5 S_ed of the shift."""


def coupled_case(scenario, dem_settings, out_dir, coupling: str, fill_cache_dir=None):
    """One DEM case with ``coupling`` (``one-way``: the thesis's chain, the response of
    the force history with the mass schedule; ``two-way``: the recorded response), at
    1 kHz with ISO 2631-5, the DEM run kept (and resumed) in ``out_dir``, the settled
    fill in ``fill_cache_dir`` (default ``out_dir/work``)."""
    from hislo.study.case import RunSettings, run_case

    opts = {"settings": dem_settings.model_dump(mode="json"), "out_dir": str(out_dir),
            "coupling": coupling}
    if fill_cache_dir is not None:
        opts["fill_cache_dir"] = str(fill_cache_dir)
    return run_case(scenario, RunSettings("dem", opts, 1000.0, spinal=True))


def case_figures(case) -> dict:
    """:data:`COMPARISON_QUANTITIES` of one case (None where the case has none)."""
    imp = case.impact_summary()
    passes = imp["passes"]
    out = {q: None for q, _ in COMPARISON_QUANTITIES}
    for k, p in enumerate(passes[:2], start=1):
        out[f"pass{k}_peak_dynamic_force_kN"] = p["peak_dynamic_force_kN"]
        if k == 2:
            out["pass2_peak_total_force_kN"] = p["peak_total_force_kN"]
    out["static_load_kN"] = passes[0]["static_load_kN"] if passes else None
    out["cushioning_percent"] = imp.get("cushioning_percent")
    for p in _POINTS:
        if p in case.response.accel_m_s2:
            for ax, v in zip("xyz", case.response.rms_m_s2(p)):
                out[f"{p}_rms_{ax}_m_s2"] = float(v)
    ex = case.exposure.summary()
    out["loading_a_w_z_m_s2"] = ex["loading_a_w_m_s2"].get("z")
    out["loading_vdv_z_m_s1_75"] = ex["loading_vdv_m_s1_75"].get("z")
    out["a8_m_s2"], out["vdv8_m_s1_75"] = ex["a8_m_s2"], ex["vdv8_m_s1_75"]
    spinal = ex.get("iso2631_5_loading") or {}
    out["s_ed_MPa"] = spinal.get("s_ed_MPa")
    return out


def coupling_comparison(out_dir, scenarios: dict, dem_settings, coupling: str = "both",
                        progress=None, seeds=None, executor: str = "serial",
                        workers: int | None = None, scheduler: str | None = None):
    """``coupling_comparison.csv``: one-way and two-way side by side at every height.

    Parameters
    ----------
    out_dir : Path
        The table goes here. One seed: the one-way runs in ``dem_Ht_<h>m/`` (those of
        the thesis's DEM tables, resumed), the two-way runs in ``dem_Ht_<h>m_two_way/``,
        the settled fill shared in ``dem_fill_cache/`` (as :func:`hislo.dumping.
        reproduce.thesis_dem_tables` keeps it). With ``seeds``: see
        :func:`coupling_ensemble`.
    scenarios : dict
        ``{H_t [m]: Scenario}`` of the thesis's case at each height.
    dem_settings : DumpSettings
        Of every run (its ``seed`` the one run's; with ``seeds`` replaced by each
        member's).
    coupling : str
        ``two-way`` (the two-way column only) or ``both``.
    seeds : sequence of int, or str, optional
        ``--seeds`` (``"8"`` = 1..8, ``"1,2,3"``): a seed ensemble of whole cases per
        coupling and height (:func:`coupling_ensemble`), the columns the means and their
        intervals (:func:`seed_comparison_row`). None: one run per coupling and height,
        seed ``dem_settings.seed`` (a single pair's difference may lie inside the seed
        spread, docs/cosimulation.md).
    executor, workers, scheduler
        Where the ensemble members run (:func:`hislo.study.executors.make_executor`).

    Returns
    -------
    Path
        Columns ``dumping_distance_Ht_m``, ``quantity``, ``unit``, ``one_way``,
        ``two_way``, ``difference_percent`` (two-way against one-way); with ``seeds``
        then :data:`SEED_COLUMNS`.
    """
    from pathlib import Path

    if coupling not in ("two-way", "both"):
        raise InputError("--coupling", coupling, "two-way or both for the comparison")
    say = progress or (lambda msg: None)
    runs = ("one-way", "two-way") if coupling == "both" else ("two-way",)
    out = Path(out_dir)
    if seeds is not None:
        place = {"executor": executor, "workers": workers, "scheduler": scheduler}
        return _seed_comparison(out, scenarios, dem_settings, runs, seeds, place, say)
    cols = {k: [] for k in BASE_COLUMNS}
    for h in sorted(scenarios, reverse=True):
        figs = {}
        for c in runs:
            say(f"DEM {c} at H_t = {h:.2f} m (coupling comparison)")
            folder = out / (f"dem_Ht_{h:.2f}m" + ("_two_way" if c == "two-way" else ""))
            case = coupled_case(scenarios[h], dem_settings, folder, c,
                                out / "dem_fill_cache")  # the thesis tables' fill
            figs[c] = case_figures(case)
        for q, unit in COMPARISON_QUANTITIES:
            one, two = figs.get("one-way", {}).get(q), figs["two-way"].get(q)
            diff = (100.0 * (two - one) / one if one not in (None, 0) and two is not None
                    else None)
            for k, v in zip(cols, (h, q, unit, one, two, diff)):
                cols[k].append(v)
    return _write_comparison(out, cols)


BASE_COLUMNS = ("dumping_distance_Ht_m", "quantity", "unit", "one_way", "two_way",
                "difference_percent")
"""The columns of ``coupling_comparison.csv`` (one seed: each run's value; with seeds:
the means over the seeds)."""

SEED_COLUMNS = ("n", "one_way_ci95_low", "one_way_ci95_high", "two_way_ci95_low",
                "two_way_ci95_high", "difference_ci95_low", "difference_ci95_high",
                "difference_beyond_scatter")
"""The columns ``--seeds`` adds after :data:`BASE_COLUMNS` (:func:`seed_comparison_row`)."""

COUPLING_WORDS = {"one-way": "one-way (body held fixed while the rock lands, as in the "
                             "thesis)",
                  "two-way": "two-way (body riding on the truck's suspension while the "
                             "rock lands)"}
"""How the progress lines name each coupling."""


def _write_comparison(out, cols: dict):
    from hislo.io import write_csv_atomic

    return write_csv_atomic(out / "coupling_comparison.csv", cols, digits=6)


def _seed_comparison(out, scenarios: dict, dem_settings, runs, seeds, place: dict, say):
    """The comparison over seed ensembles (:func:`coupling_comparison` with ``seeds``)."""
    from hislo.study.dem_ensemble import parse_seeds

    seeds = parse_seeds(seeds) if isinstance(seeds, (str, int)) else tuple(seeds)
    cols = {k: [] for k in BASE_COLUMNS + SEED_COLUMNS}
    for h in sorted(scenarios, reverse=True):
        members = {c: coupling_ensemble(scenarios[h], dem_settings, seeds, out, h, c, place,
                                        say).members for c in runs}
        for q, unit in COMPARISON_QUANTITIES:
            one = members["one-way"].get(q, ()) if "one-way" in members else None
            row = seed_comparison_row(one, members["two-way"].get(q, ()))
            for k, v in zip(cols, (h, q, unit, *row)):
                cols[k].append(v)
    return _write_comparison(out, cols)


def coupling_ensemble(scenario, dem_settings, seeds, out, height_m: float, coupling: str,
                      place: dict | None = None, say=None):
    """The seed ensemble of whole cases (:func:`coupled_case`'s settings) of one coupling
    at one height (:func:`hislo.study.dem_ensemble.run_case_ensemble`: resumable, on the
    study executors), each member's row with :data:`COMPARISON_QUANTITIES`
    (:func:`case_figures`).

    Folders in ``out``: ``dem_Ht_<h>m_two_way/`` (``seed_<n>/`` each member's two-way
    run and ``member.json``, ``ensemble_members.csv``, ``ensemble_summary.csv``);
    ``dem_Ht_<h>m_one_way/`` (the tables and each member's ``seed_<n>/member.json``): a
    one-way member's DEM run is the thesis tables' member of the same seed,
    ``dem_Ht_<h>m/seed_<n>/`` (:func:`hislo.reporting.reproduce.dem_ensemble_tables`),
    resumed there (same scenario and DumpSettings: its finished passes are reloaded), and
    the member adds the truck and seat response with the mass schedule and the shift's
    exposure. Its record is its own: the thesis member's row has the DEM figures only,
    and the case's settings are part of a case member's key.

    Returns
    -------
    hislo.study.dem_ensemble.EnsembleResult
    """
    from hislo.study.case import RunSettings
    from hislo.study.dem_ensemble import run_case_ensemble

    say = say or (lambda msg: None)
    tag = f"dem_Ht_{height_m:.2f}m"
    dem = dem_settings.model_copy(update={"coupling": coupling}).model_dump(mode="json")
    settings = RunSettings("dem", {"settings": dem, "coupling": coupling}, 1000.0,
                           spinal=True)
    runs = out / tag if coupling == "one-way" else None
    where = (f"; the DEM runs of the thesis tables ({tag}/seed_<n>/) reused where "
             "finished, the truck and seat response added" if runs is not None else "")
    say(f"coupling comparison at H_t = {height_m:.2f} m, {COUPLING_WORDS[coupling]}: "
        f"{len(seeds)} seeds ({', '.join(map(str, seeds))}){where}")
    res, _ = run_case_ensemble(scenario, settings, seeds,
                               out / f"{tag}_{coupling.replace('-', '_')}",
                               on_member=_member_words(height_m, coupling, len(seeds), say),
                               run_dir=runs, figures=case_figures, **(place or {}))
    return res


def _member_words(height_m: float, coupling: str, count: int, say):
    """The progress line of each finished member: its pass-1 peak and seat r.m.s."""
    done = []

    def said(record: dict, how: str) -> None:
        done.append(record["seed"])
        row = record["row"]
        when = ("kept from an earlier run" if how == "resumed" else
                f"finished in {record.get('wall_s', float('nan')) / 60:.1f} min")
        say(f"H_t = {height_m:.2f} m {coupling}, seed {record['seed']} {when} "
            f"({len(done)} of {count}): pass-1 dynamic peak "
            f"{row.get('pass1_peak_dynamic_force_kN', float('nan')):.0f} kN, seat vertical "
            f"r.m.s. {row.get('seat_rms_z_m_s2', float('nan')):.2f} m/s2")
    return said


def seed_comparison_row(one_way, two_way) -> tuple:
    """The comparison of one quantity over the seeds: the columns from ``one_way`` on.

    Parameters
    ----------
    one_way, two_way : sequence of float, or None
        The members' values (``one_way`` None: not run); NaN (a figure a member lacks)
        left out.

    Returns
    -------
    tuple
        ``one_way``, ``two_way`` (the means), ``difference_percent`` (100 (mean₂ −
        mean₁)/mean₁), ``n`` (the members with a value; the smaller count where the two
        couplings differ), each mean's Student-t 95 % interval
        (:func:`hislo.study.ensemble.mean_interval`), the Welch 95 % interval of mean₂ −
        mean₁ in the quantity's unit (:func:`hislo.study.verify.welch_interval`) and
        ``difference_beyond_scatter`` (True where that interval excludes 0; None without
        an interval: fewer than two seeds, or no one-way run). NaN where undefined.
    """
    from hislo.study.ensemble import mean_interval
    from hislo.study.verify import welch_interval

    nan = float("nan")
    two = _finite(two_way)
    m2, _, lo2, hi2 = mean_interval(two)
    if one_way is None:
        return (nan, m2, nan, int(two.size), nan, nan, lo2, hi2, nan, nan, None)
    one = _finite(one_way)
    m1, _, lo1, hi1 = mean_interval(one)
    pct = 100.0 * (m2 - m1) / m1 if np.isfinite(m1) and m1 != 0 and np.isfinite(m2) else nan
    iv = (welch_interval(two, one) if one.size and two.size
          else {"low": nan, "high": nan})
    lo, hi = iv["low"], iv["high"]
    beyond = bool(lo > 0 or hi < 0) if np.isfinite(lo) and np.isfinite(hi) else None
    return (m1, m2, pct, int(min(one.size, two.size)), lo1, hi1, lo2, hi2, lo, hi, beyond)


def _finite(values) -> np.ndarray:
    """The finite numbers of a member column (None and NaN left out)."""
    v = np.array([x for x in (values or ()) if x is not None], dtype=float)
    return v[np.isfinite(v)]
