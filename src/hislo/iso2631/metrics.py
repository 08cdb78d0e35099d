"""ISO 2631-1 evaluation quantities of a frequency-weighted record (clause 6).

All functions take the *weighted* acceleration a_w(t) [m/s^2] (axis 0 is time, uniformly
sampled at ``fs_hz``) and integrate with the rectangle rule over the samples, dt = 1/fs.
"""

from __future__ import annotations

import math

import numpy as np

from hislo.errors import InputError

#: ISO 2631-1 6.2.2 / 6.3.3 thresholds above which the basic method is not sufficient
CREST_FACTOR_LIMIT = 9.0
MTVV_RATIO_LIMIT = 1.5
VDV_RATIO_LIMIT = 1.75


def _as_weighted(aw_m_s2) -> np.ndarray:
    aw = np.asarray(aw_m_s2, dtype=float)
    if aw.ndim == 0 or aw.shape[0] == 0:
        raise InputError("weighted acceleration", f"shape {aw.shape}",
                         "at least one sample along axis 0")
    return aw


def rms(aw_m_s2) -> float | np.ndarray:
    """Weighted r.m.s. a_w = [(1/T) sum a_w^2 dt]^(1/2) [m/s^2] (ISO 2631-1 Eq. 1)."""
    aw = _as_weighted(aw_m_s2)
    out = np.sqrt(np.mean(aw * aw, axis=0))
    return float(out) if out.ndim == 0 else out


def running_rms_linear(aw_m_s2, fs_hz: float, tau_s: float = 1.0) -> np.ndarray:
    """Running r.m.s. with linear integration, ISO 2631-1 Eq. 2 [m/s^2].

    a_w(t0) = [ (1/tau) integral_{t0-tau}^{t0} a_w^2(t) dt ]^(1/2), evaluated at every sample
    t0 >= tau (full windows only). A record shorter than tau gives one value: its r.m.s.

    Returns
    -------
    ndarray, shape (n - N + 1,) or (n - N + 1, m)
        N = round(tau fs) samples per window; element i is the window ending at sample
        i + N - 1.
    """
    aw = _as_weighted(aw_m_s2)
    n_win = max(1, int(round(tau_s * fs_hz)))
    if aw.shape[0] < n_win:
        return np.sqrt(np.mean(aw * aw, axis=0, keepdims=True))
    sq = aw * aw
    csum = np.concatenate([np.zeros((1,) + sq.shape[1:]), np.cumsum(sq, axis=0)], axis=0)
    window = (csum[n_win:] - csum[:-n_win]) / n_win
    return np.sqrt(np.maximum(window, 0.0))


def running_rms_exponential(aw_m_s2, fs_hz: float, tau_s: float = 1.0) -> np.ndarray:
    """Running r.m.s. with exponential integration, ISO 2631-1 Eq. 3 [m/s^2].

    a_w(t0) = [ (1/tau) integral_{-inf}^{t0} a_w^2(t) exp((t - t0)/tau) dt ]^(1/2), the
    integral taken over the samples (signal zero before the record):
    y[k] = exp(-dt/tau) y[k-1] + (dt/tau) a_w[k]^2.
    """
    from scipy.signal import lfilter

    aw = _as_weighted(aw_m_s2)
    dt = 1.0 / fs_hz
    alpha = math.exp(-dt / tau_s)
    y = lfilter([dt / tau_s], [1.0, -alpha], aw * aw, axis=0)
    return np.sqrt(np.maximum(y, 0.0))


def mtvv(aw_m_s2, fs_hz: float, tau_s: float = 1.0, integration: str = "linear"):
    """Maximum transient vibration value MTVV = max a_w(t0) [m/s^2] (ISO 2631-1 Eq. 4).

    ``integration`` is ``"linear"`` (Eq. 2, the default and the value hislo reports) or
    ``"exponential"`` (Eq. 3); tau = 1 s ("slow") as the standard recommends.
    """
    if integration == "linear":
        run = running_rms_linear(aw_m_s2, fs_hz, tau_s)
    elif integration == "exponential":
        run = running_rms_exponential(aw_m_s2, fs_hz, tau_s)
    else:
        raise InputError("integration", integration, "'linear' or 'exponential'")
    out = np.max(run, axis=0)
    return float(out) if np.ndim(out) == 0 else out


def vdv(aw_m_s2, fs_hz: float):
    """Fourth-power vibration dose value VDV = [integral a_w^4 dt]^(1/4) [m/s^1.75] (Eq. 5)."""
    aw = _as_weighted(aw_m_s2)
    out = (np.sum(aw ** 4, axis=0) / fs_hz) ** 0.25
    return float(out) if np.ndim(out) == 0 else out


def crest_factor(aw_m_s2):
    """Crest factor = max|a_w(t)| / a_w [-] of the weighted signal (ISO 2631-1 6.2.1).

    Returns 0 for an all-zero record.
    """
    aw = _as_weighted(aw_m_s2)
    peak = np.max(np.abs(aw), axis=0)
    r = np.sqrt(np.mean(aw * aw, axis=0))
    out = np.where(r > 0, peak / np.where(r > 0, r, 1.0), 0.0)
    return float(out) if np.ndim(out) == 0 else out


def additional_methods_needed(a_w_m_s2: float, mtvv_m_s2: float, vdv_m_s1_75: float,
                              crest: float, duration_s: float) -> dict[str, bool]:
    """Which of the standard's rules call for MTVV or VDV to be reported (ISO 2631-1 6.3.3).

    Returns
    -------
    dict
        ``crest_factor_above_9``, ``mtvv_ratio_above_1_5`` (MTVV/a_w > 1.5),
        ``vdv_ratio_above_1_75`` (VDV/(a_w T^1/4) > 1.75) and ``any``.
    """
    if a_w_m_s2 > 0:
        mtvv_ratio = mtvv_m_s2 / a_w_m_s2
        vdv_ratio = vdv_m_s1_75 / (a_w_m_s2 * duration_s ** 0.25)
    else:
        mtvv_ratio = vdv_ratio = 0.0
    flags = {
        "crest_factor_above_9": bool(crest > CREST_FACTOR_LIMIT),
        "mtvv_ratio_above_1_5": bool(mtvv_ratio > MTVV_RATIO_LIMIT),
        "vdv_ratio_above_1_75": bool(vdv_ratio > VDV_RATIO_LIMIT),
    }
    flags["any"] = any(flags.values())
    return flags


def vector_sum(values, k) -> float:
    """Vibration total value a_v = (sum k_i^2 a_i^2)^(1/2) (ISO 2631-1 Eq. 10).

    For r.m.s. values [m/s^2], e.g. k = (1.4, 1.4, 1) for health on a seat pan and
    (1, 1, 1) for comfort.
    """
    v = np.asarray(values, dtype=float)
    kk = np.asarray(k, dtype=float)
    if v.shape != kk.shape:
        raise InputError("k", kk.tolist(), f"one factor per axis ({v.size})")
    return float(np.sqrt(np.sum((kk * v) ** 2)))
