"""One-third-octave band spectrum of an acceleration record (IEC 61260 base-10 bands).

Band x has the exact mid-band frequency f_m = 10^(x/10) Hz and edges f_m 10^(+-1/20); the
nominal labels are those of ISO 2631-1 Tables 3 and 4. The band r.m.s. is the sum of the
record's power spectrum (Parseval) inside the band, so the bands add up to the record's r.m.s.
The weighted spectrum applies the analog weighting to every FFT bin (not only at f_m).
"""

from __future__ import annotations

import numpy as np

from hislo.iso2631.weighting import weighting_response

NOMINAL_THIRD_OCTAVES_HZ = (
    0.02, 0.025, 0.0315, 0.04, 0.05, 0.063, 0.08, 0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4,
    0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0,
    20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0)
"""Nominal one-third-octave mid-band frequencies [Hz], band numbers -17 to 26."""


def third_octave_spectrum(accel_m_s2, fs_hz: float, weighting: str | None = None,
                          band_range=(-10, 26)) -> tuple[np.ndarray, np.ndarray]:
    """Band r.m.s. [m/s^2] of a record in one-third-octave bands.

    Parameters
    ----------
    accel_m_s2 : array_like, shape (n,) or (n, m)
        Acceleration [m/s^2], axis 0 time.
    fs_hz : float
        Sample rate [Hz].
    weighting : str, optional
        Apply this weighting to each bin first.
    band_range : (int, int)
        First and last band number x (f_m = 10^(x/10)); bands above fs/2 are dropped.

    Returns
    -------
    f_nominal_hz : ndarray, shape (b,)
    band_rms_m_s2 : ndarray, shape (b,) or (b, m)
    """
    from scipy import fft as sfft

    x = np.asarray(accel_m_s2, dtype=float)
    n = x.shape[0]
    spec = sfft.rfft(x - x.mean(axis=0), axis=0)
    f = sfft.rfftfreq(n, 1.0 / fs_hz)
    if weighting is not None:
        spec = spec * weighting_response(weighting, f).reshape((-1,) + (1,) * (x.ndim - 1))
    power = np.abs(spec) ** 2 / n ** 2
    power[1:] *= 2.0
    if n % 2 == 0:
        power[-1] /= 2.0
    bands = [b for b in range(band_range[0], band_range[1] + 1)
             if 10 ** (b / 10 + 0.05) <= fs_hz / 2]
    nominal = {b: NOMINAL_THIRD_OCTAVES_HZ[b + 17] for b in range(-17, 27)}
    rms = []
    for b in bands:
        fm = 10 ** (b / 10)
        sel = (f >= fm * 10 ** -0.05) & (f < fm * 10 ** 0.05)
        rms.append(np.sqrt(power[sel].sum(axis=0)))
    return np.array([nominal[b] for b in bands]), np.array(rms)


def band_method_a_w(band_rms_m_s2, f_nominal_hz, weighting: str) -> float:
    """a_w = [sum (W_i a_i)^2]^(1/2) from unweighted band r.m.s. (ISO 2631-1 Eq. 9).

    W_i is the weighting at each band's nominal frequency.
    """
    w = np.abs(weighting_response(weighting, np.asarray(f_nominal_hz, dtype=float)))
    a = np.asarray(band_rms_m_s2, dtype=float)
    return float(np.sqrt(np.sum((w * a) ** 2)))
