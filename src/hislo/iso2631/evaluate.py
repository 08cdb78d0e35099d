"""Whole-body vibration evaluation of a three-axis seat record (ISO 2631-1/-5, 2002/44/EC).

:func:`evaluate` takes a seat-pan record (x, y, z) [m/s^2] and returns a frozen
:class:`WbvResult`; ``.to_dict()`` gives the JSON layout of ``hislo wbv evaluate --json``.
Defaults are a seated operator's seat pan for health: Wd on x and y, Wk on z,
k = 1.4, 1.4, 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hislo.errors import InputError
from hislo.iso2631 import exposure as ex
from hislo.iso2631 import metrics as m
from hislo.iso2631.weighting import apply_weighting, weighting_parameters

AXES = ("x", "y", "z")
SEAT_WEIGHTINGS = ("Wd", "Wd", "Wk")
"""ISO 2631-1 Table 1 / 7.2.2: seat surface x, y, z for health."""


@dataclass(frozen=True)
class AxisResult:
    """ISO 2631-1 quantities of one axis (values without the k factor).

    Attributes
    ----------
    weighting : str
    k_health, k_comfort : float
    a_w_m_s2 : float
        Weighted r.m.s. (Eq. 1).
    mtvv_m_s2 : float
        MTVV, linear 1 s running r.m.s. (Eqs. 2, 4).
    mtvv_exp_m_s2 : float
        MTVV with exponential 1 s integration (Eq. 3).
    vdv_m_s1_75 : float
        VDV over the record (Eq. 5).
    crest_factor : float
        max|a_w| / a_w (6.2.1).
    peak_weighted_m_s2 : float
        max|a_w(t)|.
    additional_methods : dict
        Rules of 6.3.3 that call for MTVV/VDV (see :func:`metrics.additional_methods_needed`).
    """

    weighting: str
    k_health: float
    k_comfort: float
    a_w_m_s2: float
    mtvv_m_s2: float
    mtvv_exp_m_s2: float
    vdv_m_s1_75: float
    crest_factor: float
    peak_weighted_m_s2: float
    additional_methods: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"weighting": self.weighting, "k_health": self.k_health,
                "k_comfort": self.k_comfort, "a_w_m_s2": self.a_w_m_s2,
                "mtvv_m_s2": self.mtvv_m_s2, "mtvv_exp_m_s2": self.mtvv_exp_m_s2,
                "vdv_m_s1_75": self.vdv_m_s1_75, "crest_factor": self.crest_factor,
                "peak_weighted_m_s2": self.peak_weighted_m_s2,
                "additional_methods": dict(self.additional_methods)}


@dataclass(frozen=True)
class WbvResult:
    """Evaluation of one seat record for an exposure duration.

    Attributes
    ----------
    axes : dict of str to AxisResult
    duration_s : float
        Length of the record [s].
    exposure_s : float
        Daily exposure the record stands for [s].
    a_v_m_s2 : float
        Vector sum with the health k factors (Eq. 10).
    a_v_comfort_m_s2 : float
        Vector sum with the comfort k factors.
    a_health_m_s2 : float
        Worst axis, max k a_w (7.2.3 and 2002/44/EC); ``health_axis`` names it.
    vdv_health_m_s1_75 : float
        Worst axis k VDV over the record; ``vdv_axis`` names it.
    a8_m_s2 : float
        A(8) of ``a_health`` for ``exposure_s``.
    vdv8_m_s1_75 : float
        Worst-axis VDV scaled to ``exposure_s``.
    zone, zone_b2 : str
        Annex B caution zone (Eq. B.1 and Eq. B.2 forms): below / within / above.
    zone_vdv : str
        VDV(exposure) against 8.5 - 17 m/s^1.75.
    comfort : str
        Annex C reaction(s) for ``a_v_comfort``.
    eu : EuAssessment
    spinal : SpinalResult or None
        ISO 2631-5:2018 (vertical) if computed.
    """

    axes: dict
    duration_s: float
    exposure_s: float
    fs_hz: float
    a_v_m_s2: float
    a_v_comfort_m_s2: float
    a_health_m_s2: float
    health_axis: str
    vdv_health_m_s1_75: float
    vdv_axis: str
    a8_m_s2: float
    vdv8_m_s1_75: float
    zone: str
    zone_b2: str
    zone_vdv: str
    comfort: str
    eu: ex.EuAssessment
    spinal: object | None = None
    method: str = "fft"

    def to_dict(self) -> dict:
        """The ``hislo wbv evaluate --json`` layout (SI values; EU times in hours)."""
        lo1, hi1 = ex.hgcz_bounds(self.exposure_s, "B.1")
        lo2, hi2 = ex.hgcz_bounds(self.exposure_s, "B.2")
        out = {
            "axes": {a: r.to_dict() for a, r in self.axes.items()},
            "a_v_m_s2": self.a_v_m_s2,
            "a8_m_s2": self.a8_m_s2,
            "vdv8_m_s1_75": self.vdv8_m_s1_75,
            "zone": self.zone,
            "eu_2002_44": self.eu.to_dict(),
            "a_v_comfort_m_s2": self.a_v_comfort_m_s2,
            "a_health_m_s2": self.a_health_m_s2, "health_axis": self.health_axis,
            "vdv_health_m_s1_75": self.vdv_health_m_s1_75, "vdv_axis": self.vdv_axis,
            "zone_b2": self.zone_b2, "zone_vdv": self.zone_vdv,
            "hgcz_bounds_m_s2": {"B.1": [lo1, hi1], "B.2": [lo2, hi2]},
            "comfort": self.comfort,
            "duration_s": self.duration_s, "exposure_s": self.exposure_s,
            "fs_hz": self.fs_hz, "method": self.method,
            "iso2631_5": self.spinal.to_dict() if self.spinal is not None else None,
        }
        return out


def sample_rate_from_time(time_s) -> float:
    """Sample rate [Hz] of a uniformly sampled time column; errors name the row.

    Every step must be within 50 % of the median step, and every time within a quarter
    step of the uniform grid t_0 + i dt with dt = (t_last - t_0)/(n - 1) (this tolerates
    times printed with few decimals, and catches slow drift).
    """
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise InputError("time_s", f"{t.size} value(s)", "at least two sample times")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"time_s[{bad[0]}]", t[bad[0]], "finite times [s]")
    step = np.diff(t)
    bad = np.flatnonzero(step <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        kind = "duplicated" if step[bad[0]] == 0 else "decreasing"
        raise InputError(f"time_s[{i}]", float(t[i]),
                         f"times strictly increasing (it is {kind}: previous {t[i - 1]!r})")
    dt_med = float(np.median(step))
    bad = np.flatnonzero(np.abs(step - dt_med) > 0.5 * dt_med)
    if bad.size:
        i = int(bad[0]) + 1
        raise InputError(f"time_s[{i}]", float(t[i]),
                         f"a constant step of about {dt_med:.6g} s (the step before it is "
                         f"{step[i - 1]:.6g} s: not uniform sampling)",
                         "resample the record to a constant rate first")
    dt = (t[-1] - t[0]) / (t.size - 1)
    dev = np.abs(t - (t[0] + dt * np.arange(t.size)))
    bad = np.flatnonzero(dev > 0.25 * dt)
    if bad.size:
        i = int(bad[0])
        raise InputError(f"time_s[{i}]", float(t[i]),
                         f"uniform sampling within a quarter step of {dt:.6g} s",
                         "resample the record to a constant rate first")
    return 1.0 / dt


def _as_record(accel_m_s2) -> np.ndarray:
    a = np.asarray(accel_m_s2, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < 2:
        raise InputError("accel_m_s2", f"shape {a.shape}", "shape (n, 3) with n >= 2 (x, y, z)")
    bad = np.argwhere(~np.isfinite(a))
    if bad.size:
        r, c = bad[0]
        raise InputError(f"accel_m_s2[{r}, {AXES[c]}]", a[r, c], "finite accelerations")
    return a


def _check_triplet(name, values) -> tuple:
    vals = tuple(values)
    if len(vals) != 3:
        raise InputError(name, vals, "three values, for x, y and z")
    return vals


def evaluate(accel_m_s2, fs_hz: float | None = None, time_s=None,
             exposure_s: float | None = None, weightings=SEAT_WEIGHTINGS,
             k_health=ex.K_HEALTH_SEATED, k_comfort=ex.K_COMFORT_SEATED,
             method: str = "fft", remove_mean: bool = True, spinal: bool = True,
             spinal_options: dict | None = None) -> WbvResult:
    """Evaluate a seat record to ISO 2631-1, ISO 2631-5:2018 and Directive 2002/44/EC.

    Parameters
    ----------
    accel_m_s2 : array_like, shape (n, 3)
        Seat-pan acceleration x, y, z [m/s^2], uniformly sampled; axis 0 is time.
    fs_hz : float, optional
        Sample rate [Hz]; give this or ``time_s``.
    time_s : array_like, shape (n,), optional
        Sample times [s] (checked uniform, see :func:`sample_rate_from_time`).
    exposure_s : float, optional
        Daily exposure the record stands for [s] (default: the record's duration).
    weightings : 3 str
        Weighting per axis (default Wd, Wd, Wk).
    k_health, k_comfort : 3 floats
        Multiplying factors per axis (default 1.4, 1.4, 1 and 1, 1, 1).
    method : {"fft", "filter"}
        Weighting realisation (see :func:`~hislo.iso2631.weighting.apply_weighting`).
    remove_mean : bool
        Subtract each axis' mean first (a DC-coupled sensor's gravity is not vibration and
        would give a start-up transient).
    spinal : bool
        Also compute ISO 2631-5:2018 on z; ``spinal_options`` go to
        :func:`~hislo.iso2631.spinal.evaluate_spinal` (sex, days_per_year, years, ...).

    Returns
    -------
    WbvResult
    """
    a = _as_record(accel_m_s2)
    if time_s is not None:
        t = np.asarray(time_s, dtype=float)
        if t.shape != (a.shape[0],):
            raise InputError("time_s", f"shape {t.shape}", f"shape ({a.shape[0]},)")
        rate = sample_rate_from_time(t)
        if fs_hz is not None and abs(rate - fs_hz) > 1e-6 * fs_hz:
            raise InputError("fs_hz", fs_hz, f"the rate of time_s ({rate:.6g} Hz) or omitted")
        fs_hz = rate
    if fs_hz is None or not (math.isfinite(fs_hz) and fs_hz > 0):
        raise InputError("fs_hz", fs_hz, "a sample rate > 0 Hz (or give time_s)")
    weightings = _check_triplet("weightings", weightings)
    k_health = _check_triplet("k_health", k_health)
    k_comfort = _check_triplet("k_comfort", k_comfort)
    for w in weightings:
        weighting_parameters(w)
    if remove_mean:
        a = a - a.mean(axis=0)
    duration = a.shape[0] / fs_hz
    exposure = duration if exposure_s is None else float(exposure_s)
    ex._positive("exposure_s", exposure)
    aw = np.empty_like(a)
    for j, w in enumerate(weightings):
        aw[:, j] = apply_weighting(a[:, j], fs_hz, w, method)
    axes = {}
    for j, axis in enumerate(AXES):
        axes[axis] = axis_result(aw[:, j], fs_hz, weightings[j], k_health[j], k_comfort[j])
    sp = None
    if spinal:
        from hislo.iso2631.spinal import evaluate_spinal

        sp = evaluate_spinal(a[:, 2], fs_hz, daily_s=exposure, **(spinal_options or {}))
    return assemble_result(axes, duration, exposure, fs_hz, k_health, k_comfort, sp, method)


def axis_result(aw: np.ndarray, fs_hz: float, weighting: str, k_health: float,
                k_comfort: float) -> AxisResult:
    """ISO 2631-1 quantities of one weighted axis [m/s^2]."""
    a_w = m.rms(aw)
    mt = m.mtvv(aw, fs_hz, 1.0, "linear")
    v = m.vdv(aw, fs_hz)
    cf = m.crest_factor(aw)
    return AxisResult(
        weighting=weighting, k_health=float(k_health), k_comfort=float(k_comfort),
        a_w_m_s2=a_w, mtvv_m_s2=mt, mtvv_exp_m_s2=m.mtvv(aw, fs_hz, 1.0, "exponential"),
        vdv_m_s1_75=v, crest_factor=cf, peak_weighted_m_s2=float(np.max(np.abs(aw))),
        additional_methods=m.additional_methods_needed(a_w, mt, v, cf, aw.shape[0] / fs_hz))


def assemble_result(axes: dict, duration_s: float, exposure_s: float, fs_hz: float,
                    k_health, k_comfort, spinal=None, method: str = "fft") -> WbvResult:
    """Combine per-axis results into a :class:`WbvResult` (shared by the streaming path)."""
    a_w = [axes[a].a_w_m_s2 for a in AXES]
    v = [axes[a].vdv_m_s1_75 for a in AXES]
    ka = np.asarray(k_health) * np.asarray(a_w)
    kv = np.asarray(k_health) * np.asarray(v)
    ia, iv = int(np.argmax(ka)), int(np.argmax(kv))
    a_health, vdv_health = float(ka[ia]), float(kv[iv])
    eu = ex.eu_assessment(a_health, vdv_health, duration_s, exposure_s, AXES[ia], AXES[iv])
    a_v_comfort = m.vector_sum(a_w, k_comfort)
    return WbvResult(
        axes=axes, duration_s=duration_s, exposure_s=exposure_s, fs_hz=float(fs_hz),
        a_v_m_s2=m.vector_sum(a_w, k_health), a_v_comfort_m_s2=a_v_comfort,
        a_health_m_s2=a_health, health_axis=AXES[ia], vdv_health_m_s1_75=vdv_health,
        vdv_axis=AXES[iv], a8_m_s2=eu.a8_m_s2, vdv8_m_s1_75=eu.vdv8_m_s1_75,
        zone=ex.hgcz_zone(a_health, exposure_s, "B.1"),
        zone_b2=ex.hgcz_zone(a_health, exposure_s, "B.2"),
        zone_vdv=ex.vdv_zone(eu.vdv8_m_s1_75), comfort=ex.comfort_label(a_v_comfort),
        eu=eu, spinal=spinal, method=method)


def evaluate_response(response, point: str = "seat", resample_hz: float | None = None,
                      **options) -> WbvResult:
    """Evaluate one point of a :class:`hislo.signals.Response` (simulated record).

    Parameters
    ----------
    response : hislo.signals.Response
        Accelerations at named points [m/s^2], ``time_s`` [s].
    point : str
        Which point (``"seat"`` by default).
    resample_hz : float, optional
        Interpolate linearly onto a uniform grid at this rate [Hz] first (for solver output
        with a variable step); without it the time must be uniform.
    **options
        Passed to :func:`evaluate` (``exposure_s``, ``weightings``, ``k_health`` ...).
    """
    from hislo.errors import did_you_mean

    if point not in response.accel_m_s2:
        raise InputError("point", point, "a point of the response",
                         did_you_mean(point, response.accel_m_s2))
    t = np.asarray(response.time_s, dtype=float)
    a = np.asarray(response.accel_m_s2[point], dtype=float)
    if resample_hz is None:
        return evaluate(a, time_s=t, **options)
    if not (math.isfinite(resample_hz) and resample_hz > 0):
        raise InputError("resample_hz", resample_hz, "a sample rate > 0 Hz")
    grid = t[0] + np.arange(int(math.floor((t[-1] - t[0]) * resample_hz)) + 1) / resample_hz
    au = np.column_stack([np.interp(grid, t, a[:, j]) for j in range(3)])
    return evaluate(au, fs_hz=float(resample_hz), **options)
