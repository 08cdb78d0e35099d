"""Shift recordings: find the loading shocks (passes) and their share of the exposure.

A shock is a run of the Wk-weighted vertical acceleration |a_wz(t)| above a threshold; runs
closer than ``min_gap_s`` are one shock (one shovel pass rings for a second or two), and the
shock's window extends ``pre_s`` before and ``post_s`` after it. The default threshold is
``threshold_factor`` times the median 1 s running r.m.s. of a_wz, a robust estimate of the
background (travel, idling) vibration because shocks occupy a small part of a shift.

For each shock: time, unweighted and weighted peak, VDV of the window alone and its share
of the record's fourth-power dose VDV_z^4 (the VDV is a fourth-power sum, so shares add up).
The exposure *without* shocks is the record with the shock windows cut out, taken to fill the
same daily exposure: A(8) from its r.m.s., VDV scaled by (T_exposure / T_remaining)^(1/4).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hislo.errors import InputError
from hislo.iso2631 import exposure as ex
from hislo.iso2631.evaluate import SEAT_WEIGHTINGS, _as_record
from hislo.iso2631.metrics import running_rms_linear
from hislo.iso2631.weighting import apply_weighting


@dataclass(frozen=True)
class Shock:
    """One loading shock found in a record (times from the record's start)."""

    index: int
    start_s: float
    end_s: float
    peak_time_s: float
    peak_m_s2: float
    peak_weighted_m_s2: float
    vdv_m_s1_75: float
    vdv4_share: float
    mtvv_m_s2: float


@dataclass(frozen=True)
class ExposureSummary:
    """Exposure of a record (or its quiet part) for the daily exposure duration.

    a_w_axes_m_s2 / vdv_axes_m_s1_75 without k; a_health and A(8) worst-axis with k;
    vdv8 worst-axis k VDV scaled to the exposure; duration_s is the time evaluated.
    """

    duration_s: float
    a_w_axes_m_s2: tuple[float, float, float]
    vdv_axes_m_s1_75: tuple[float, float, float]
    a_health_m_s2: float
    a8_m_s2: float
    vdv8_m_s1_75: float
    a8_status: str
    vdv_status: str


@dataclass(frozen=True)
class ShiftAnalysis:
    """Shocks of a shift record and the exposure with and without them."""

    shocks: tuple[Shock, ...]
    threshold_m_s2: float
    background_rms_m_s2: float
    exposure_s: float
    with_shocks: ExposureSummary
    without_shocks: ExposureSummary

    @property
    def shock_vdv4_share(self) -> float:
        """Fraction of the record's z fourth-power dose inside the shock windows [-]."""
        return float(sum(s.vdv4_share for s in self.shocks))

    def to_dict(self) -> dict:
        return {"threshold_m_s2": self.threshold_m_s2,
                "background_rms_m_s2": self.background_rms_m_s2,
                "exposure_s": self.exposure_s, "n_shocks": len(self.shocks),
                "shock_vdv4_share": self.shock_vdv4_share,
                "shocks": [asdict(s) for s in self.shocks],
                "with_shocks": asdict(self.with_shocks),
                "without_shocks": asdict(self.without_shocks)}


def find_shock_windows(aw_z_m_s2, fs_hz: float, threshold_m_s2: float, min_gap_s: float = 3.0,
                       pre_s: float = 0.5, post_s: float = 2.0) -> list[tuple[int, int]]:
    """Sample windows [start, stop) of the shocks in a weighted vertical record.

    Samples with |a_wz| > threshold closer than ``min_gap_s`` are grouped; each group is
    widened by ``pre_s`` / ``post_s`` [s] and overlapping windows are merged.
    """
    aw = np.abs(np.asarray(aw_z_m_s2, dtype=float))
    idx = np.flatnonzero(aw > threshold_m_s2)
    if idx.size == 0:
        return []
    gap = int(round(min_gap_s * fs_hz))
    breaks = np.flatnonzero(np.diff(idx) > gap)
    firsts = np.concatenate([[idx[0]], idx[breaks + 1]])
    lasts = np.concatenate([idx[breaks], [idx[-1]]])
    pre, post = int(round(pre_s * fs_hz)), int(round(post_s * fs_hz))
    windows: list[tuple[int, int]] = []
    for f, l in zip(firsts, lasts):
        s, e = max(0, int(f) - pre), min(aw.size, int(l) + post + 1)
        if windows and s <= windows[-1][1]:
            windows[-1] = (windows[-1][0], e)
        else:
            windows.append((s, e))
    return windows


def _summary(aw: np.ndarray, fs_hz: float, exposure_s: float, k) -> ExposureSummary:
    duration = aw.shape[0] / fs_hz
    a_w = np.sqrt(np.mean(aw * aw, axis=0))
    v = (np.sum(aw ** 4, axis=0) / fs_hz) ** 0.25
    kk = np.asarray(k, dtype=float)
    a_health = float(np.max(kk * a_w))
    a8 = ex.a8_m_s2(a_health, exposure_s)
    vdv8 = ex.vdv_for_duration(float(np.max(kk * v)), duration, exposure_s)
    return ExposureSummary(duration_s=duration, a_w_axes_m_s2=tuple(map(float, a_w)),
                           vdv_axes_m_s1_75=tuple(map(float, v)), a_health_m_s2=a_health,
                           a8_m_s2=a8, vdv8_m_s1_75=vdv8, a8_status=ex.eu_status_a8(a8),
                           vdv_status=ex.eu_status_vdv(vdv8))


def analyse_shift(accel_m_s2, fs_hz: float, exposure_s: float | None = None,
                  threshold_m_s2: float | None = None, threshold_factor: float = 6.0,
                  min_gap_s: float = 3.0, pre_s: float = 0.5, post_s: float = 2.0,
                  weightings=SEAT_WEIGHTINGS, k=ex.K_HEALTH_SEATED,
                  method: str = "fft") -> ShiftAnalysis:
    """Find the loading shocks of a seat record and the exposure with and without them.

    Parameters
    ----------
    accel_m_s2 : array_like, shape (n, 3)
        Seat x, y, z [m/s^2] (mean removed here).
    fs_hz : float
    exposure_s : float, optional
        Daily exposure [s] (default: the record's length).
    threshold_m_s2 : float, optional
        Absolute threshold on |a_wz| [m/s^2]; default ``threshold_factor`` x the median
        1 s running r.m.s. of a_wz.
    min_gap_s, pre_s, post_s : float
        Grouping gap and window margins [s].
    """
    a = _as_record(accel_m_s2)
    a = a - a.mean(axis=0)
    aw = np.column_stack([apply_weighting(a[:, j], fs_hz, w, method)
                          for j, w in enumerate(weightings)])
    n = aw.shape[0]
    duration = n / fs_hz
    exposure = duration if exposure_s is None else float(exposure_s)
    background = float(np.median(running_rms_linear(aw[:, 2], fs_hz, 1.0)))
    if threshold_m_s2 is None:
        if not (threshold_factor > 0 and math.isfinite(threshold_factor)):
            raise InputError("threshold_factor", threshold_factor, "a number > 0")
        threshold = threshold_factor * background
    else:
        if not (threshold_m_s2 > 0 and math.isfinite(threshold_m_s2)):
            raise InputError("threshold_m_s2", threshold_m_s2, "an acceleration > 0 m/s^2")
        threshold = float(threshold_m_s2)
    if threshold <= 0:     # all-zero record
        threshold = math.inf
    windows = find_shock_windows(aw[:, 2], fs_hz, threshold, min_gap_s, pre_s, post_s)
    dose4_total = float(np.sum(aw[:, 2] ** 4) / fs_hz)
    shocks = []
    keep = np.ones(n, dtype=bool)
    for i, (s, e) in enumerate(windows):
        seg_w, seg = aw[s:e, 2], a[s:e, 2]
        ip = int(np.argmax(np.abs(seg_w)))
        dose4 = float(np.sum(seg_w ** 4) / fs_hz)
        shocks.append(Shock(
            index=i, start_s=s / fs_hz, end_s=e / fs_hz, peak_time_s=(s + ip) / fs_hz,
            peak_m_s2=float(np.max(np.abs(seg))), peak_weighted_m_s2=float(abs(seg_w[ip])),
            vdv_m_s1_75=dose4 ** 0.25,
            vdv4_share=dose4 / dose4_total if dose4_total > 0 else 0.0,
            mtvv_m_s2=float(np.max(running_rms_linear(seg_w, fs_hz, 1.0)))))
        keep[s:e] = False
    quiet = aw[keep] if keep.any() else aw[:0]
    with_s = _summary(aw, fs_hz, exposure, k)
    without = _summary(quiet, fs_hz, exposure, k) if quiet.shape[0] > 0 else \
        ExposureSummary(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 0.0, 0.0,
                        ex.eu_status_a8(0.0), ex.eu_status_vdv(0.0))
    return ShiftAnalysis(shocks=tuple(shocks), threshold_m_s2=float(threshold),
                         background_rms_m_s2=background, exposure_s=exposure,
                         with_shocks=with_s, without_shocks=without)
