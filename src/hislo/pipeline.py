"""The main job: scenario -> impact -> truck and seat response -> the operator's shift exposure.

``run_case(scenario, settings)`` returns a :class:`CaseResult`; ``hislo run`` (see
:mod:`hislo.study.cli`) adds the optimum loading plan and writes the report. Each stage is
called through one small function of this module (:func:`impact_stage`,
:func:`response_stage`, :func:`exposure_stage`), so a stage's implementation is switched in
one place. A stage whose package is not installed raises :class:`StageUnavailable`, naming
it: hislo never fills a missing stage with made-up numbers.

Shift exposure (ISO 2631-1 Annex B, Directive 2002/44/EC Annex B): one truck load is
simulated over ``T_load = max(shift.loading_window_s, end of the last sub-pass + 3 s)``;
the seat record of that load stands for ``shift.loads_per_shift × T_load`` of the day, the
rest of the shift (``shift_duration_s`` minus that) is hauling and queuing at the
``shift.haul_a_w_*`` levels (their VDV estimated, eVDV = 1.4 a_w T^¼, ISO 2631-1 6.3.3).
The weighted r.m.s. of the load is that of the simulated record: the truck is taken as
still (no engine or idling vibration is modelled) between the passes inside the window.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from hislo.errors import HisloError, InputError

STAGES = ("impact", "response", "exposure")
"""The stages in order; ``RunSettings.upto`` stops after one of them."""

_STAGE_MODULES = {
    "impact": ("hislo.impact", "compute_force", "impact force on the truck body"),
    "response": ("hislo.vibration", "truck_response", "truck and seat vibration"),
    "exposure": ("hislo.iso2631", "evaluate", "operator exposure (ISO 2631-1, EU 2002/44/EC)"),
}

SETTLE_TAIL_S = 3.0
"""Time kept after the last sub-pass for the body and seat to settle [s]."""


class StageUnavailable(HisloError):
    """A stage of the main job is not installed (or failed to import)."""

    def __init__(self, stage: str, reason: str):
        module, func, words = _STAGE_MODULES[stage]
        self.stage = stage
        super().__init__(
            f"the {stage} stage ({words}: {module}.{func}) is not available in this "
            f"installation: {reason}. hislo does not make up numbers for a missing stage; "
            f"run only the stages before it (sweep: --upto "
            f"{STAGES[max(0, STAGES.index(stage) - 1)]}) or install the missing part")


def stage_function(stage: str):
    """The callable that implements ``stage`` (raises :class:`StageUnavailable`)."""
    module, func, _ = _STAGE_MODULES[stage]
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise StageUnavailable(stage, f"cannot import {module} ({exc})") from None
    fn = getattr(mod, func, None)
    if fn is None:
        raise StageUnavailable(stage, f"{module} has no {func}()")
    return fn


def stage_status() -> dict[str, str | None]:
    """``{stage: None if available else the reason}`` for every stage."""
    out = {}
    for stage in STAGES:
        try:
            stage_function(stage)
            out[stage] = None
        except StageUnavailable as exc:
            out[stage] = str(exc)
    return out


@dataclass(frozen=True)
class RunSettings:
    """How a case is computed (explicit: no global settings).

    Attributes
    ----------
    impact_model : str
        Name of an impact model (``hislo.impact.available_models()``).
    impact_options : dict
        Options of that model (e.g. ``{"restitution": 0.2}``).
    sample_rate_hz : float
        Sample rate of the force history and the response [Hz].
    points : tuple of str
        Response points; the exposure is evaluated at ``seat``.
    upto : str
        Last stage computed (``impact``, ``response`` or ``exposure``).
    spinal : bool
        Also compute ISO 2631-5:2018 on the seat's vertical record.
    """

    impact_model: str = "thesis-triangular"
    impact_options: dict = field(default_factory=dict)
    sample_rate_hz: float = 2000.0
    points: tuple[str, ...] = ("seat", "lumbar", "cervical")
    upto: str = "exposure"
    spinal: bool = False

    def __post_init__(self):
        if self.upto not in STAGES:
            raise InputError("upto", self.upto, ", ".join(STAGES))
        if not (np.isfinite(self.sample_rate_hz) and 100.0 <= self.sample_rate_hz <= 1e5):
            raise InputError("sample_rate_hz", self.sample_rate_hz, "100 to 100000 Hz")

    def as_dict(self) -> dict:
        return {"impact_model": self.impact_model, "impact_options": dict(self.impact_options),
                "sample_rate_hz": self.sample_rate_hz, "points": list(self.points),
                "upto": self.upto, "spinal": self.spinal}

    @classmethod
    def from_dict(cls, d: dict) -> "RunSettings":
        d = dict(d)
        d["points"] = tuple(d.get("points", cls.points))
        return cls(**d)


def check_impact_settings(settings: RunSettings) -> None:
    """Fail early on an unknown impact model or option (before any case is computed)."""
    import inspect

    stage_function("impact")
    from hislo.errors import did_you_mean
    from hislo.impact import get_model

    impl = get_model(settings.impact_model)
    allowed = [n for n, p in inspect.signature(impl.force_history).parameters.items()
               if p.kind == p.KEYWORD_ONLY]
    for key in settings.impact_options:
        if key not in allowed:
            raise InputError(f"{settings.impact_model} option", key,
                             "one of " + (", ".join(allowed) or "(no options)"),
                             did_you_mean(key, allowed) if allowed else None)


# -- timing of one load -----------------------------------------------------------------

def loading_times(scenario) -> dict[str, float]:
    """Shovel cycle and truck loading times of the plan [s].

    Uses the pass timing of the impact models (:func:`hislo.impact.schedule`, thesis
    eq. 3.1/3.32): a pass of M + 1 sub-passes dumps for (M + 1) ε, and the shovel swings,
    digs and returns for ``plan.swing_time_s`` between passes.

    Returns
    -------
    dict
        ``shovel_cycle_time_s`` = (M + 1) ε + swing time (one pass);
        ``truck_loading_time_s`` = passes × cycle (truck under the shovel);
        ``dumping_end_s`` = end of the last sub-pass on the record's time axis;
        ``load_record_s`` = T_load, the record evaluated per load.
    """
    plan = scenario.plan
    cycle = (plan.sub_passes + 1) * plan.dump_duration_s + plan.swing_time_s
    subs = _schedule(scenario)
    end = subs[-1].start_s + subs[-1].duration_s
    return {"shovel_cycle_time_s": cycle, "truck_loading_time_s": plan.passes * cycle,
            "dumping_end_s": end,
            "load_record_s": max(scenario.shift.loading_window_s, end + SETTLE_TAIL_S)}


def _schedule(scenario):
    try:
        from hislo.impact import schedule
    except ImportError as exc:
        raise StageUnavailable("impact", f"cannot import hislo.impact ({exc})") from None
    return schedule(scenario)


# -- the stages -------------------------------------------------------------------------

def impact_stage(scenario, settings: RunSettings):
    """Force of the rock on the truck body over one load (a ForceHistory) [N]."""
    compute_force = stage_function("impact")
    t = loading_times(scenario)
    tail = t["load_record_s"] - t["dumping_end_s"]
    return compute_force(scenario, model=settings.impact_model,
                         sample_rate_hz=settings.sample_rate_hz, tail_s=tail,
                         **settings.impact_options)


def response_stage(force, scenario, settings: RunSettings):
    """Accelerations of the truck and operator points under ``force`` (a Response)."""
    truck_response = stage_function("response")
    kwargs = {"points": tuple(settings.points)}
    try:
        import inspect

        if "scenario" in inspect.signature(truck_response).parameters:
            kwargs["scenario"] = scenario
    except (TypeError, ValueError):
        pass
    return truck_response(force, **kwargs)


@dataclass(frozen=True)
class ShiftExposure:
    """The operator's exposure over a shift, from the seat record of one load.

    Attributes
    ----------
    loading : WbvResult
        ISO 2631-1 evaluation of the seat record of one load.
    daily : DailyExposure
        A(8) and VDV(8) of the whole shift (loading + hauling/queuing).
    loading_s, haul_s : float
        Daily durations of the two periods [s].
    zone : str
        ISO 2631-1 Annex B caution zone (Eq. B.1) of the daily A(8) taken over 8 h.
    eu : dict
        Directive 2002/44/EC status of A(8) and VDV(8).
    """

    loading: Any
    daily: Any
    loading_s: float
    haul_s: float
    zone: str
    eu: dict

    def summary(self) -> dict:
        d = self.daily
        return {"a8_m_s2": d.a8_m_s2, "a8_axis": d.a8_axis, "vdv8_m_s1_75": d.vdv8_m_s1_75,
                "vdv8_axis": d.vdv8_axis, "zone": self.zone, "eu_2002_44": self.eu,
                "a8_axes_m_s2": list(d.a8_axes_m_s2),
                "vdv8_axes_m_s1_75": list(d.vdv8_axes_m_s1_75),
                "vdv_estimated_for_haul": d.vdv_estimated,
                "loading_period_s": self.loading_s, "haul_period_s": self.haul_s,
                "loading_a_w_m_s2": {a: r.a_w_m_s2 for a, r in self.loading.axes.items()},
                "loading_vdv_m_s1_75": {a: r.vdv_m_s1_75 for a, r in self.loading.axes.items()},
                "loading_crest_factor": {a: r.crest_factor
                                         for a, r in self.loading.axes.items()},
                "loading_mtvv_m_s2": {a: r.mtvv_m_s2 for a, r in self.loading.axes.items()},
                "iso2631_5_loading": (self.loading.spinal.to_dict()
                                      if self.loading.spinal is not None else None)}


def shift_periods(scenario, load_record_s: float) -> tuple[float, float]:
    """Daily loading and hauling durations [s] for a load record of ``load_record_s``."""
    sh = scenario.shift
    loading = sh.loads_per_shift * load_record_s
    if loading > sh.shift_duration_s + 1e-9:
        raise InputError("shift.loads_per_shift", sh.loads_per_shift,
                         f"at most {int(sh.shift_duration_s // load_record_s)} loads of "
                         f"{load_record_s:.1f} s in a shift of {sh.shift_duration_s / 3600:.2f} h",
                         "lower loads_per_shift or lengthen shift_duration_s")
    return loading, sh.shift_duration_s - loading


def seat_record_over_window(response, window_s: float):
    """The seat record, padded with a still seat (zero acceleration) to ``window_s`` [s].

    A record shorter than the loading window (the DEM stops when the rock has settled)
    stands for the whole window, the truck being still for the rest of it (the same
    assumption as between the passes); a longer record is kept whole.
    """
    t = np.asarray(response.time_s, dtype=float)
    a = np.asarray(response.accel_m_s2["seat"], dtype=float)
    dt = (t[-1] - t[0]) / (t.size - 1)
    missing = int(np.floor((t[0] + window_s - t[-1]) / dt + 1e-9))
    if missing <= 0:
        return t, a
    t_pad = t[-1] + dt * np.arange(1, missing + 1)
    return np.concatenate([t, t_pad]), np.vstack([a, np.zeros((missing, 3))])


def exposure_stage(response, scenario, settings: RunSettings) -> ShiftExposure:
    """A(8), VDV(8), zone and EU status of the shift from the seat record of one load."""
    evaluate = stage_function("exposure")
    from hislo.iso2631 import ExposurePeriod, daily_exposure, hgcz_zone

    if "seat" not in response.accel_m_s2:
        raise InputError("points", list(response.points), "a response that includes 'seat'")
    time_s, seat = seat_record_over_window(response, scenario.shift.loading_window_s)
    loading_s, haul_s = shift_periods(scenario, float(time_s[-1] - time_s[0]))
    exposure = loading_s if loading_s > 0 else 1.0
    res = evaluate(seat, time_s=time_s, exposure_s=exposure, spinal=settings.spinal)
    sh = scenario.shift
    periods = []
    if loading_s > 0:
        periods.append(ExposurePeriod.from_result("loading", res, loading_s))
    if haul_s > 0:
        periods.append(ExposurePeriod("hauling and queuing", haul_s,
                                      (sh.haul_a_w_x_m_s2, sh.haul_a_w_y_m_s2,
                                       sh.haul_a_w_z_m_s2)))
    daily = daily_exposure(periods)
    zone = hgcz_zone(daily.a8_m_s2, 8 * 3600.0, "B.1")
    return ShiftExposure(res, daily, loading_s, haul_s, zone, daily.eu())


# -- one case ---------------------------------------------------------------------------

@dataclass(frozen=True)
class CaseResult:
    """Scenario + force + response + exposure of one loading case.

    Stages not computed (``settings.upto``) are ``None``.
    """

    scenario: Any
    settings: RunSettings
    force: Any
    response: Any = None
    exposure: ShiftExposure | None = None
    times: dict = field(default_factory=dict)
    timings_s: dict = field(default_factory=dict)

    def impact_summary(self) -> dict:
        f = self.force
        passes = [{"pass": p.index, "peak_dynamic_force_kN": p.peak_dynamic_N / 1e3,
                   "peak_time_s": p.peak_s, "mass_kg": p.mass_kg} for p in f.passes]
        out = {"model": f.model, "peak_force_kN": f.peak_dynamic_N() / 1e3,
               "peak_total_force_kN": f.peak_total_N() / 1e3,
               "dynamic_impulse_kN_s": f.impulse_Ns("dynamic") / 1e3, "passes": passes}
        if len(passes) >= 2 and passes[0]["peak_dynamic_force_kN"] > 0:
            p1, p2 = passes[0]["peak_dynamic_force_kN"], passes[1]["peak_dynamic_force_kN"]
            out["cushioning_second_pass_percent"] = 100.0 * (p1 - p2) / p1
        return out

    def summary(self) -> dict:
        """JSON-ready summary (``summary.json`` layout, without the recommendation)."""
        out = {"impact": self.impact_summary(), "timing": dict(self.times),
               "settings": self.settings.as_dict()}
        if self.response is not None:
            out["response"] = {p: {"rms_m_s2": self.response.rms_m_s2(p).tolist(),
                                   "peak_abs_m_s2": np.max(np.abs(a), axis=0).tolist()}
                               for p, a in self.response.accel_m_s2.items()}
        if self.exposure is not None:
            out["exposure"] = self.exposure.summary()
        return out


def run_case(scenario, settings: RunSettings | None = None, progress=None) -> CaseResult:
    """Compute one case through the stages up to ``settings.upto``.

    Parameters
    ----------
    scenario : hislo.scenario.Scenario
    settings : RunSettings, optional
    progress : callable(str), optional
        Called with a plain-words message as each stage starts.
    """
    settings = settings or RunSettings()
    say = progress or (lambda msg: None)
    timings = {}
    upto = STAGES.index(settings.upto)
    times = loading_times(scenario)
    t0 = time.perf_counter()
    say(f"dumping {scenario.plan.passes} passes into the {scenario.truck.name} "
        f"({settings.impact_model} impact model)")
    force = impact_stage(scenario, settings)
    timings["impact"] = time.perf_counter() - t0
    response = exposure = None
    if upto >= 1:
        t0 = time.perf_counter()
        say("shaking the truck and the operator's seat")
        response = response_stage(force, scenario, settings)
        timings["response"] = time.perf_counter() - t0
    if upto >= 2:
        t0 = time.perf_counter()
        say("adding up the operator's shift exposure (ISO 2631-1, EU 2002/44/EC)")
        exposure = exposure_stage(response, scenario, settings)
        timings["exposure"] = time.perf_counter() - t0
    return CaseResult(scenario, settings, force, response, exposure, times, timings)


# -- the row of a sweep -----------------------------------------------------------------

IMPACT_COLUMNS = ("peak_force_kN", "first_pass_peak_force_kN", "last_pass_peak_force_kN",
                  "peak_total_force_kN", "dynamic_impulse_kN_s", "shovel_cycle_time_s",
                  "truck_loading_time_s")
RESPONSE_COLUMNS = ("seat_rms_x_m_s2", "seat_rms_y_m_s2", "seat_rms_z_m_s2",
                    "seat_peak_z_m_s2")
EXPOSURE_COLUMNS = ("loading_a_w_x_m_s2", "loading_a_w_y_m_s2", "loading_a_w_z_m_s2",
                    "loading_vdv_z_m_s1_75", "a8_m_s2", "vdv8_m_s1_75", "zone",
                    "eu_a8_status", "eu_vdv_status")


def output_columns(upto: str) -> tuple[str, ...]:
    """Output columns (name with unit) of a sweep row computed up to stage ``upto``."""
    cols = IMPACT_COLUMNS
    if STAGES.index(upto) >= 1:
        cols += RESPONSE_COLUMNS
    if STAGES.index(upto) >= 2:
        cols += EXPOSURE_COLUMNS
    return cols


def case_row(result: CaseResult) -> dict[str, Any]:
    """The output cells of one case (see :func:`output_columns`), SI with unit in the name."""
    f = result.force
    peaks = [p.peak_dynamic_N for p in f.passes] or [f.peak_dynamic_N()]
    row = {"peak_force_kN": f.peak_dynamic_N() / 1e3,
           "first_pass_peak_force_kN": peaks[0] / 1e3,
           "last_pass_peak_force_kN": peaks[-1] / 1e3,
           "peak_total_force_kN": f.peak_total_N() / 1e3,
           "dynamic_impulse_kN_s": f.impulse_Ns("dynamic") / 1e3,
           "shovel_cycle_time_s": result.times["shovel_cycle_time_s"],
           "truck_loading_time_s": result.times["truck_loading_time_s"]}
    if result.response is not None:
        rms = result.response.rms_m_s2("seat")
        row.update(seat_rms_x_m_s2=float(rms[0]), seat_rms_y_m_s2=float(rms[1]),
                   seat_rms_z_m_s2=float(rms[2]),
                   seat_peak_z_m_s2=float(np.max(np.abs(result.response.accel_m_s2["seat"][:, 2]))))
    if result.exposure is not None:
        ex = result.exposure
        ax = ex.loading.axes
        row.update(loading_a_w_x_m_s2=ax["x"].a_w_m_s2, loading_a_w_y_m_s2=ax["y"].a_w_m_s2,
                   loading_a_w_z_m_s2=ax["z"].a_w_m_s2,
                   loading_vdv_z_m_s1_75=ax["z"].vdv_m_s1_75,
                   a8_m_s2=ex.daily.a8_m_s2, vdv8_m_s1_75=ex.daily.vdv8_m_s1_75, zone=ex.zone,
                   eu_a8_status=ex.eu["a8_status"], eu_vdv_status=ex.eu["vdv_status"])
    return {k: (float(v) if isinstance(v, (np.floating, int)) and not isinstance(v, bool)
                else v) for k, v in row.items()}


def evaluate_case(payload: dict) -> dict:
    """Worker entry point of a sweep: build the case's scenario and compute its row.

    Parameters
    ----------
    payload : dict
        ``{"base": scenario dict, "updates": {dotted path: value}, "settings": dict}``.

    Returns
    -------
    dict
        ``{"inputs": {dotted path: SI value used}, "outputs": {column: value}}``.
    """
    from hislo.scenario import scenario_from_dict

    base = scenario_from_dict(payload["base"], "sweep base scenario")
    scenario = base.with_updates(payload["updates"]) if payload["updates"] else base
    settings = RunSettings.from_dict(payload["settings"])
    result = run_case(scenario, settings)
    return {"inputs": {p: read_field(scenario, p) for p in payload["updates"]},
            "outputs": case_row(result)}


def read_field(scenario, path: str):
    """Value of the dotted field ``path`` of ``scenario`` (SI), the derived H_t for plan
    heights left empty."""
    node = scenario
    for part in path.split("."):
        node = getattr(node, part)
    if node is None and path.startswith("plan."):
        node = getattr(scenario, path.split(".", 1)[1], None)
    return node


# -- the main job: `hislo run` ----------------------------------------------------------

ANALYTIC_MODELS = ("thesis-triangular", "aouad-point", "momentum-flux")
"""Impact models compared on the first pass in the report."""

NOTES = (
    "One truck load is simulated; its seat record stands for every load of the shift "
    "(shift.loads_per_shift loads); the rest of the shift is hauling and queuing at the "
    "shift.haul_a_w_* levels, whose VDV is estimated (eVDV = 1.4 a_w T^1/4, ISO 2631-1 "
    "6.3.3).",
    "Between the passes the truck is taken as still: engine and idling vibration are not "
    "modelled inside the loading window.",
    "Health basis: the highest of 1.4 a_wx, 1.4 a_wy, a_wz (ISO 2631-1 7.2.3, Directive "
    "2002/44/EC Annex B); the caution zone is that of Eq. B.1 for 8 h.",
    "The shovel cycle is (M + 1) ε + swing time, the pass timing of the impact models "
    "(thesis eq. 3.32); the cycle budget defaults to 10 % over the scenario's plan.",
)


def _comparison_forces(scenario, settings: RunSettings, chosen=None) -> dict:
    """The first pass with every analytic model (and the chosen one, ``chosen`` if given)."""
    compute_force = stage_function("impact")
    out = {settings.impact_model: chosen} if chosen is not None else {}
    for name in dict.fromkeys((settings.impact_model,) + ANALYTIC_MODELS):
        if name in out:
            continue
        opts = settings.impact_options if name == settings.impact_model else {}
        try:
            out[name] = compute_force(scenario, model=name,
                                      sample_rate_hz=settings.sample_rate_hz, **opts)
        except HisloError:
            continue  # a model that does not apply to this scenario is left out
    return out


def _no_cushion(scenario, settings: RunSettings):
    """The chosen model without cushioning, if it has that option (else None)."""
    import inspect

    from hislo.impact import get_model

    impl = get_model(settings.impact_model)
    if "cushioning" not in inspect.signature(impl.force_history).parameters:
        return None
    opts = {**settings.impact_options, "cushioning": False}
    return impact_stage(scenario, replace(settings, impact_options=opts))


def run_tables(case: CaseResult, comparison: dict, opt) -> dict[str, list[dict]]:
    """The small tables of the run as lists of rows (also shown in the report)."""
    f = case.force
    p1 = f.passes[0].peak_dynamic_N if f.passes else float("nan")
    passes = [{"pass": p.index, "start_s": p.start_s, "end_s": p.end_s, "mass_kg": p.mass_kg,
               "peak_time_s": p.peak_s, "peak_dynamic_force_kN": p.peak_dynamic_N / 1e3,
               "cushioning_percent": 100.0 * (p1 - p.peak_dynamic_N) / p1 if p1 else 0.0}
              for p in f.passes]
    models = []
    for name, other in comparison.items():
        pk = [p.peak_dynamic_N for p in other.passes] or [other.peak_dynamic_N()]
        models.append({"model": name, "first_pass_peak_force_kN": pk[0] / 1e3,
                       "last_pass_peak_force_kN": pk[-1] / 1e3,
                       "dynamic_impulse_kN_s": other.impulse_Ns("dynamic") / 1e3})
    response = []
    for point, a in case.response.accel_m_s2.items():
        rms = case.response.rms_m_s2(point)
        response.append({"point": point, "rms_x_m_s2": float(rms[0]), "rms_y_m_s2": float(rms[1]),
                         "rms_z_m_s2": float(rms[2]),
                         "peak_abs_z_m_s2": float(np.max(np.abs(a[:, 2])))})
    ex = case.exposure
    exposure = [{"axis": axis, "weighting": r.weighting, "k_health": r.k_health,
                 "loading_a_w_m_s2": r.a_w_m_s2, "loading_mtvv_m_s2": r.mtvv_m_s2,
                 "loading_vdv_m_s1_75": r.vdv_m_s1_75, "crest_factor": r.crest_factor,
                 "a8_m_s2": ex.daily.a8_axes_m_s2[i], "vdv8_m_s1_75": ex.daily.vdv8_axes_m_s1_75[i]}
                for i, (axis, r) in enumerate(ex.loading.axes.items())]
    sh = case.scenario.shift
    part = ex.daily.period_a8_m_s2
    periods = [{"period": "loading", "duration_s": ex.loading_s,
                **{f"a_w_{a}_m_s2": r.a_w_m_s2 for a, r in ex.loading.axes.items()},
                "partial_a8_m_s2": part.get("loading", 0.0)},
               {"period": "hauling and queuing", "duration_s": ex.haul_s,
                "a_w_x_m_s2": sh.haul_a_w_x_m_s2, "a_w_y_m_s2": sh.haul_a_w_y_m_s2,
                "a_w_z_m_s2": sh.haul_a_w_z_m_s2,
                "partial_a8_m_s2": part.get("hauling and queuing", 0.0)}]
    return {"passes": passes, "impact_models": models, "response": response,
            "exposure": exposure, "periods": periods, "plans": _plans_table(case, opt)}


def _plans_table(case: CaseResult, opt) -> list[dict]:
    sc = case.scenario
    rows = [{"plan": "scenario's plan", "dump_height_m": sc.dump_height_m,
             "sub_passes": sc.plan.sub_passes,
             "door_opening_time_s": sc.shovel.door_opening_time_s,
             "peak_force_kN": case.force.peak_dynamic_N() / 1e3,
             "objective": getattr(case.exposure.daily, opt.column, float("nan")),
             "shovel_cycle_time_s": case.times["shovel_cycle_time_s"]}]
    for label, r in (("thesis (Ali 2016): H_t = 4.90 m, M = 0", opt.thesis),
                     ("hislo's recommendation", opt.best)):
        if r is not None:
            rows.append({"plan": label, "dump_height_m": r["dump_height_m"],
                         "sub_passes": int(r["sub_passes"]),
                         "door_opening_time_s": r["door_opening_time_s"],
                         "peak_force_kN": r["peak_force_kN"], "objective": r[opt.column],
                         "shovel_cycle_time_s": r["shovel_cycle_time_s"]})
    return rows


def _rows_to_columns(rows: list[dict]) -> dict[str, list]:
    return {k: [r.get(k) for r in rows] for k in rows[0]} if rows else {}


def write_table(out_dir, name: str, columns: dict, metadata: dict | None = None) -> None:
    """``name.csv`` and ``name.parquet`` in ``out_dir`` (atomic)."""
    from pathlib import Path

    from hislo.io import write_csv_atomic, write_parquet_atomic

    out_dir = Path(out_dir)
    cols = {k: (np.asarray(v) if isinstance(v, np.ndarray) else list(v))
            for k, v in columns.items()}
    write_csv_atomic(out_dir / f"{name}.csv", cols)
    write_parquet_atomic(out_dir / f"{name}.parquet", cols, metadata)


def _seeds(settings: RunSettings) -> str:
    """The random seeds of a run, in words."""
    if settings.impact_model == "dem":
        dem = settings.impact_options.get("settings") or {}
        seed = dem.get("seed", 1) if isinstance(dem, dict) else getattr(dem, "seed", "?")
        return f"DEM particle placement seed {seed}; every other stage is deterministic"
    return "none (every stage is deterministic)"


def run_provenance(case: CaseResult, opt) -> dict:
    """Version, models, seeds and input hash of a run (report and summary.json)."""
    import platform

    from hislo.provenance import Provenance, input_hash

    prov = Provenance(model=case.settings.impact_model,
                      inputs_hash=input_hash(case.scenario.model_dump(mode="json")))
    return {"version": prov.version, "python": prov.python, "platform": platform.platform(),
            "created_utc": prov.created_utc, "scenario_hash": prov.inputs_hash,
            "impact_model": case.settings.impact_model,
            "impact_options": str(case.settings.impact_options or "defaults"),
            "response_model": case.response.model, "exposure": "ISO 2631-1:1997 + Amd 1:2010 "
            "weightings Wd/Wk, ISO 2631-1 Annex B, Directive 2002/44/EC",
            "sample_rate_hz": case.settings.sample_rate_hz,
            "seeds": _seeds(case.settings),
            "optimisation": f"grid of {len(opt.table['case'])} plans, objective "
                            f"{opt.objective}"}


def main_job(scenario, settings: RunSettings, out_dir, objective: str = "a8",
             cycle_budget_s: float | None = None, executor: str = "serial",
             workers: int | None = None, scheduler: str | None = None, console=None,
             optimise_options: dict | None = None, optimise_model: str | None = None) -> dict:
    """``hislo run``: the case, the impact-model comparison, the optimum plan, all outputs.

    Writes into ``out_dir``: ``report.html``, ``summary.json``, every table as CSV and
    Parquet (``force_history``, ``response``, ``passes``, ``impact_models``, ``exposure``,
    ``shift_periods``, ``plans``, ``candidates``, ``pareto``) and the figures as PNG.

    The loading-plan search evaluates dozens of plans; with ``optimise_model`` (default:
    the chosen model, or ``momentum-flux`` when that is the slow ``dem``) it uses another
    impact model, and the recommendation says which.

    Returns
    -------
    dict
        The ``summary.json`` content.
    """
    from pathlib import Path

    from hislo.io import write_bytes_atomic, write_json_atomic, write_text_atomic
    from hislo.reporting.report import make_figures
    from hislo.study.optimise import optimise_plan

    out = Path(out_dir)
    for stage in STAGES:
        stage_function(stage)  # name a missing stage before anything is computed
    settings = replace(settings, upto="exposure")
    with _steps(console, 6) as step:
        step("checking the loading plan and computing the impact of each pass")
        case = run_case(scenario, replace(settings, spinal=True))  # + ISO 2631-5 shocks
        step("comparing the impact models and the cushioning")
        comparison = _comparison_forces(scenario, settings, case.force)
        no_cushion = _no_cushion(scenario, settings)
        step("searching for the loading plan with the least operator exposure")
        opt = optimise_plan(scenario, _search_settings(settings, optimise_model), objective,
                            cycle_budget_s=cycle_budget_s,
                            executor=executor, workers=workers, scheduler=scheduler,
                            out_dir=out / "optimisation", progress=False,
                            **(optimise_options or {}))
        step("writing the tables")
        tables = run_tables(case, comparison, opt)
        write_table(out, "force_history", case.force.to_columns(), {"model": case.force.model})
        write_table(out, "response", case.response.to_columns(), {"model": case.response.model})
        for name in ("passes", "impact_models", "exposure", "plans"):
            write_table(out, name, _rows_to_columns(tables[name]))
        write_table(out, "shift_periods", _rows_to_columns(tables["periods"]))
        write_table(out, "candidates", opt.table)
        write_table(out, "pareto", _rows_to_columns(opt.pareto))
        step("drawing the figures")
        figures = make_figures(case, comparison, opt, no_cushion)
        for name, png in figures.items():
            write_bytes_atomic(out / f"{name}.png", png)
        step("writing summary.json and report.html")
        summary = run_summary(case, opt)
        write_json_atomic(out / "summary.json", summary)
        write_text_atomic(out / "report.html", report_html(case, opt, tables, summary, figures))
    return summary


def run_summary(case: CaseResult, opt) -> dict:
    """The ``summary.json`` content: impact, exposure, recommendation, provenance."""
    summary = case.summary()
    summary["recommendation"] = opt.recommendation()
    summary["provenance"] = run_provenance(case, opt)
    summary["scenario"] = case.scenario.name
    return summary


def report_html(case: CaseResult, opt, tables: dict, summary: dict, figures: dict) -> str:
    """The report page of a run (see :func:`hislo.reporting.report.render_report`)."""
    from hislo.reporting.report import render_report, scenario_rows
    from hislo.study.optimise import OBJECTIVES

    sc = case.scenario
    _, label, unit, _ = OBJECTIVES[opt.objective]
    context = {"title": sc.name, "scenario_name": sc.description or sc.name,
               "scenario": scenario_rows(sc), "summary": summary, "tables": tables,
               "provenance": summary["provenance"], "notes": list(NOTES),
               "objective_label": f"{label} [{unit}]"}
    return render_report(context, figures)


SLOW_MODELS = ("dem",)
"""Impact models too slow for the loading-plan search of ``hislo run``."""


def _search_settings(settings: RunSettings, optimise_model: str | None) -> RunSettings:
    """Settings of the loading-plan search (another impact model for slow ones)."""
    model = optimise_model or ("momentum-flux" if settings.impact_model in SLOW_MODELS
                               else settings.impact_model)
    if model == settings.impact_model:
        return settings
    return replace(settings, impact_model=model, impact_options={})


class _steps:
    """A rich progress bar over the steps of the main job, in plain words."""

    def __init__(self, console, total: int):
        self.console, self.total = console, total
        self.progress = None

    def __enter__(self):
        if self.console is None:
            return lambda msg: None
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                 MofNCompleteColumn(), console=self.console)
        self.progress.__enter__()
        self.task = self.progress.add_task("starting", total=self.total)
        self.n = 0

        def step(msg: str):
            if self.n:
                self.progress.advance(self.task)
            self.n += 1
            self.progress.update(self.task, description=msg)

        return step

    def __exit__(self, *exc):
        if self.progress is not None:
            if exc[0] is None:
                self.progress.update(self.task, completed=self.total, description="done")
            self.progress.__exit__(*exc)
        return False
