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
                "loading_mtvv_m_s2": {a: r.mtvv_m_s2 for a, r in self.loading.axes.items()}}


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


def exposure_stage(response, scenario, settings: RunSettings) -> ShiftExposure:
    """A(8), VDV(8), zone and EU status of the shift from the seat record of one load."""
    evaluate = stage_function("exposure")
    from hislo.iso2631 import ExposurePeriod, daily_exposure, hgcz_zone

    if "seat" not in response.accel_m_s2:
        raise InputError("points", list(response.points), "a response that includes 'seat'")
    loading_s, haul_s = shift_periods(scenario, float(response.time_s[-1] - response.time_s[0]))
    exposure = max(loading_s, 1e-9) if loading_s > 0 else 1.0
    res = evaluate(response.accel_m_s2["seat"], time_s=response.time_s, exposure_s=exposure,
                   spinal=settings.spinal)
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


def with_settings(settings: RunSettings, **changes) -> RunSettings:
    """A copy of ``settings`` with fields replaced."""
    return replace(settings, **changes)
