"""ISO 2631-5:2018 (vertical axis): spinal response, acceleration dose, S_ed and R factor.

Clause 5: the seat acceleration a_z(t) [m/s^2, DC-free] is mapped to the lumbar spine response
A_z(t) = F^-1[H F[a_z]] with the seat-to-spine transfer function (Formula 1); its positive
peaks between zero crossings give the dose D_z = 1.07 (sum A_z,i^6)^(1/6) (Formula 3), scaled
to a day by D_zd = D_z (t_d/t_m)^(1/6) (Formula 4) or combined over conditions (Formula 5).
Annex C: daily compressive stress S_d = m_z D_zd, the age-accumulated R factor (C.3, with the
-S_stat term that the printed worked example omits) and the Weibull probability of injury.
The 2004 edition's horizontal axes and combined S_ed over x, y, z are not part of 2018.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hislo.errors import InputError

#: Formula 1: zero (w [rad/s], zeta) and six poles
SPINE_ZERO = (34.0, 0.35)
SPINE_POLES = ((31.0, 0.21), (230.0, 0.88), (260.0, 0.80), (320.0, 0.40),
               (380.0, 0.75), (420.0, 0.65))
DOSE_FACTOR = 1.07
"""Formula 3 amplitude factor."""

#: Annex D Table D.1: IIR realisation of Formula 1 at 256 Hz (a[0] = 1)
ANNEX_D_FS_HZ = 256.0
ANNEX_D_B = (-0.000005710, 0.000020010, 0.001373900, 0.014541920, 0.025152310, -0.014242050,
             -0.044262840, -0.008888510, 0.017715720, 0.010216420, 0.002030740, 0.000055980)
ANNEX_D_A = (1.000000000, -3.323217600, 4.256126150, -1.980417270, -1.488735470, 3.329511290,
             -2.949072140, 1.653403410, -0.635677800, 0.167519420, -0.028076980, 0.002348730)

G_ANNEX_C = 9.81
"""Gravity used by Annex C for the static stress [m/s^2]."""


@dataclass(frozen=True)
class SpineModel:
    """Annex C constants of a reference person.

    m_z [MPa/(m/s^2)], age slope of the ultimate strength S_age [MPa/year], Weibull (alpha,
    beta) of Table C.1.
    """

    name: str
    m_z_MPa_per_m_s2: float
    s_age_MPa_per_year: float
    weibull_alpha: float
    weibull_beta: float


MALE = SpineModel("male (82 kg)", 0.029, 0.052, 1.613, 2.799)
FEMALE = SpineModel("female (64 kg)", 0.025, 0.039, 0.959, 3.709)
SPINE_MODELS = {"male": MALE, "female": FEMALE}


def spine_transfer(f_hz) -> np.ndarray:
    """Seat-to-spine transfer function H(j 2 pi f) of ISO 2631-5:2018 Formula 1 [-]."""
    jw = 2j * np.pi * np.asarray(f_hz, dtype=float)
    w0, z0 = SPINE_ZERO
    h = 1.0 + 2.0 * z0 * jw / w0 + (jw / w0) ** 2
    for wk, zk in SPINE_POLES:
        h = h / (1.0 + 2.0 * zk * jw / wk + (jw / wk) ** 2)
    return h


def spinal_response(az_m_s2, fs_hz: float, method: str = "fft",
                    remove_mean: bool = True) -> np.ndarray:
    """Lumbar spinal response A_z(t) [m/s^2] to the vertical seat acceleration (Formula 2).

    Parameters
    ----------
    az_m_s2 : array_like, shape (n,)
        Vertical seat acceleration [m/s^2].
    fs_hz : float
        Sample rate [Hz].
    method : {"fft", "annex-d"}
        ``"fft"``: Formula 1 on the zero-padded spectrum (any rate). ``"annex-d"``: the
        Table D.1 IIR filter, after polyphase resampling to 256 Hz; the output is then at
        256 Hz.
    remove_mean : bool
        Subtract the mean first (H(0) = 1, so gravity would pass into the response).
    """
    from scipy import fft as sfft

    a = np.asarray(az_m_s2, dtype=float)
    if a.ndim != 1 or a.size == 0:
        raise InputError("az_m_s2", f"shape {a.shape}", "a non-empty 1-D vertical record")
    if not np.all(np.isfinite(a)):
        raise InputError(f"az_m_s2[{int(np.argmax(~np.isfinite(a)))}]", "NaN/inf",
                         "finite values")
    if remove_mean:
        a = a - a.mean()
    if method == "fft":
        nfft = sfft.next_fast_len(a.size + int(math.ceil(2.0 * fs_hz)), real=True)
        spec = sfft.rfft(a, n=nfft) * spine_transfer(sfft.rfftfreq(nfft, 1.0 / fs_hz))
        return sfft.irfft(spec, n=nfft)[: a.size]
    if method == "annex-d":
        from fractions import Fraction

        from scipy.signal import lfilter, resample_poly

        ratio = Fraction(ANNEX_D_FS_HZ / fs_hz).limit_denominator(1000)
        a256 = a if ratio == 1 else resample_poly(a, ratio.numerator, ratio.denominator)
        return lfilter(ANNEX_D_B, ANNEX_D_A, a256)
    raise InputError("method", method, "'fft' or 'annex-d'")


def response_peaks(response_m_s2) -> np.ndarray:
    """Positive peaks A_z,i [m/s^2]: the maximum of each run of positive samples (clause 5.3)."""
    r = np.asarray(response_m_s2, dtype=float)
    pos = np.concatenate([[False], r > 0.0, [False]])
    edges = np.flatnonzero(np.diff(pos.astype(np.int8)))
    starts, stops = edges[::2], edges[1::2]
    if starts.size == 0:
        return np.zeros(0)
    return np.maximum.reduceat(r, starts)[: stops.size] if stops.size else np.zeros(0)


def acceleration_dose(peaks_m_s2) -> float:
    """D_z = 1.07 (sum A_z,i^6)^(1/6) [m/s^2] (Formula 3); 0 for no peak."""
    p = np.asarray(peaks_m_s2, dtype=float)
    return 0.0 if p.size == 0 else DOSE_FACTOR * float(np.sum(p ** 6)) ** (1.0 / 6.0)


def daily_dose(d_z_m_s2: float, measured_s: float, daily_s: float) -> float:
    """D_zd = D_z (t_d / t_m)^(1/6) [m/s^2] (Formula 4)."""
    if measured_s <= 0 or daily_s <= 0:
        raise InputError("measured_s/daily_s", (measured_s, daily_s), "durations > 0 s")
    return float(d_z_m_s2) * (daily_s / measured_s) ** (1.0 / 6.0)


def daily_dose_conditions(d_z_m_s2, measured_s, daily_s) -> float:
    """D_zd = [sum_j D_z,j^6 t_d,j / t_m,j]^(1/6) [m/s^2] over several conditions (Formula 5)."""
    d = np.asarray(d_z_m_s2, dtype=float)
    tm = np.asarray(measured_s, dtype=float)
    td = np.asarray(daily_s, dtype=float)
    if not (d.shape == tm.shape == td.shape) or d.size == 0:
        raise InputError("conditions", (d.shape, tm.shape, td.shape),
                         "equal, non-empty lists of doses and durations")
    if np.any(tm <= 0) or np.any(td <= 0):
        raise InputError("durations", (tm.tolist(), td.tolist()), "all > 0 s")
    return float(np.sum(d ** 6 * td / tm) ** (1.0 / 6.0))


def daily_compressive_stress_MPa(d_zd_m_s2: float, model: SpineModel = MALE) -> float:
    """S_d = m_z D_zd [MPa] (Annex C, Formula C.1)."""
    return model.m_z_MPa_per_m_s2 * float(d_zd_m_s2)


def r_factor(s_d_MPa: float, days_per_year: float = 240.0, years: int = 20,
             start_age_years: float = 20.0, model: SpineModel = MALE) -> float:
    """Risk factor R (Annex C, Formula C.3).

    R = [sum_{i=0}^{n-1} (S_d N^(1/6) / (S_u,i - S_stat))^6]^(1/6), with
    S_u,i = 6.75 - S_age (b + i) [MPa] and S_stat = m_z 9.81 [MPa].

    Parameters
    ----------
    s_d_MPa : float
        Daily compressive stress S_d [MPa].
    days_per_year : float
        N, exposure days per year.
    years : int
        n, exposure years.
    start_age_years : float
        b, age at the start of exposure [years].
    """
    if years < 1 or days_per_year <= 0:
        raise InputError("years/days_per_year", (years, days_per_year), "years >= 1, days > 0")
    s_stat = model.m_z_MPa_per_m_s2 * G_ANNEX_C
    i = np.arange(int(years))
    s_u = 6.75 - model.s_age_MPa_per_year * (start_age_years + i)
    margin = s_u - s_stat
    if np.any(margin <= 0):
        raise InputError("start_age_years + years", start_age_years + years,
                         "an age at which the ultimate strength exceeds the static stress")
    terms = (s_d_MPa * days_per_year ** (1.0 / 6.0) / margin) ** 6
    return float(np.sum(terms) ** (1.0 / 6.0))


def injury_probability(r: float, model: SpineModel = MALE) -> float:
    """P = 1 - exp(-(R/alpha)^beta) (Annex C, Formula C.5, Table C.1) [-]."""
    return 1.0 - math.exp(-((r / model.weibull_alpha) ** model.weibull_beta))


@dataclass(frozen=True)
class SpinalResult:
    """ISO 2631-5:2018 result of a vertical record.

    d_z_m_s2 over the record, d_zd_m_s2 for the daily duration, s_ed_MPa = m_z D_zd,
    r_factor and probability for the given career, n_peaks.
    """

    n_peaks: int
    d_z_m_s2: float
    d_zd_m_s2: float
    s_ed_MPa: float
    r_factor: float
    injury_probability: float
    sex: str
    days_per_year: float
    years: int
    start_age_years: float

    def to_dict(self) -> dict:
        return asdict(self)


def evaluate_spinal(az_m_s2, fs_hz: float, daily_s: float | None = None, sex: str = "male",
                    days_per_year: float = 240.0, years: int = 20,
                    start_age_years: float = 20.0, method: str = "fft") -> SpinalResult:
    """ISO 2631-5:2018 evaluation of a vertical seat record [m/s^2].

    ``daily_s`` is the daily exposure [s] (default: the record's duration).
    """
    if sex not in SPINE_MODELS:
        raise InputError("sex", sex, "'male' or 'female'")
    model = SPINE_MODELS[sex]
    a = np.asarray(az_m_s2, dtype=float)
    measured_s = a.size / fs_hz
    peaks = response_peaks(spinal_response(a, fs_hz, method))
    d_z = acceleration_dose(peaks)
    d_zd = daily_dose(d_z, measured_s, daily_s or measured_s)
    s_d = daily_compressive_stress_MPa(d_zd, model)
    r = r_factor(s_d, days_per_year, years, start_age_years, model)
    return SpinalResult(n_peaks=int(peaks.size), d_z_m_s2=d_z, d_zd_m_s2=d_zd, s_ed_MPa=s_d,
                        r_factor=r, injury_probability=injury_probability(r, model), sex=sex,
                        days_per_year=float(days_per_year), years=int(years),
                        start_age_years=float(start_age_years))
