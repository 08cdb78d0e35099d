"""Streaming ISO 2631-1 evaluation of long records (a shift at 1 kHz: 86 M samples).

:class:`StreamingEvaluator` takes the record chunk by chunk and keeps only the filter states
and running sums: memory is independent of the record length. It uses the causal
second-order-section realisation of the weightings (``method="filter"``); where the sample
rate is too low for its accuracy it up-samples inside the stream (zero-stuffing and a
windowed-sinc FIR with carried state) and evaluates the metrics at the higher rate, which
leaves the integrals (r.m.s., VDV, running r.m.s.) unchanged.

The quantities are those of :func:`hislo.iso2631.evaluate.evaluate` (a_w, MTVV linear and
exponential 1 s, VDV, crest factor, a_v, A(8), VDV(8), zones, EU), without ISO 2631-5.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator

import numpy as np

from hislo.errors import InputError
from hislo.iso2631 import exposure as ex
from hislo.iso2631.evaluate import AXES, SEAT_WEIGHTINGS, AxisResult, WbvResult, assemble_result
from hislo.iso2631.metrics import additional_methods_needed
from hislo.iso2631.weighting import (
    FILTER_TOLERANCE_DB,
    filter_upsampling_factor,
    weighting_parameters,
    weighting_sos,
)


class _AxisStream:
    """State of one axis: interpolator, weighting filter, sums and running windows."""

    def __init__(self, fs_hz: float, weighting: str, tau_s: float, tolerance_db: float):
        from scipy.signal import firwin

        weighting_parameters(weighting)
        self.weighting = weighting
        self.factor = filter_upsampling_factor(weighting, fs_hz, tolerance_db)
        self.fs = fs_hz * self.factor
        self.sos = weighting_sos(weighting, self.fs)
        self.zi = np.zeros((self.sos.shape[0], 2))
        if self.factor > 1:
            taps = 32 * self.factor + 1
            self.fir = firwin(taps, 0.95 / self.factor, window=("kaiser", 8.0)) * self.factor
            self.fir_zi = np.zeros(taps - 1)
        self.n_win = max(1, int(round(tau_s * self.fs)))
        self.tail = np.zeros(0)              # last n_win - 1 squared samples
        self.alpha = math.exp(-1.0 / (self.fs * tau_s))
        self.exp_gain = 1.0 / (self.fs * tau_s)
        self.exp_zi = np.zeros(1)
        self.sum2 = 0.0
        self.sum4 = 0.0
        self.peak = 0.0
        self.max_lin = 0.0
        self.max_exp = 0.0
        self.n = 0

    def _upsample(self, x: np.ndarray) -> np.ndarray:
        from scipy.signal import lfilter

        if self.factor == 1:
            return x
        up = np.zeros(x.size * self.factor)
        up[:: self.factor] = x
        y, self.fir_zi = lfilter(self.fir, [1.0], up, zi=self.fir_zi)
        return y

    def update(self, x: np.ndarray) -> None:
        from scipy.signal import lfilter, sosfilt

        aw, self.zi = sosfilt(self.sos, self._upsample(x), zi=self.zi)
        sq = aw * aw
        self.sum2 += float(sq.sum())
        self.sum4 += float(np.dot(sq, sq))
        if aw.size:
            self.peak = max(self.peak, float(np.max(np.abs(aw))))
        self.n += aw.size
        # linear running r.m.s. over full windows that end in this chunk
        joined = np.concatenate([self.tail, sq])
        if joined.size >= self.n_win:
            c = np.concatenate([[0.0], np.cumsum(joined)])
            win = c[self.n_win:] - c[:-self.n_win]
            self.max_lin = max(self.max_lin, float(win.max()) / self.n_win)
        self.tail = joined[-(self.n_win - 1):] if self.n_win > 1 else joined[:0]
        ye, self.exp_zi = lfilter([self.exp_gain], [1.0, -self.alpha], sq, zi=self.exp_zi)
        if ye.size:
            self.max_exp = max(self.max_exp, float(ye.max()))

    def flush(self) -> None:
        """Push the interpolator's delayed tail through (no new record time)."""
        if self.factor > 1:
            n_in = self.fir.size // self.factor + 1
            n_before = self.n
            self.update(np.zeros(n_in))
            self.n = n_before            # the flushed samples add dose, not duration

    def result(self, duration_s: float, k_health: float, k_comfort: float) -> AxisResult:
        n = max(self.n, 1)
        a_w = math.sqrt(self.sum2 / n)
        mt = math.sqrt(self.max_lin) if self.n >= self.n_win else a_w
        v = (self.sum4 / self.fs) ** 0.25
        cf = self.peak / a_w if a_w > 0 else 0.0
        return AxisResult(
            weighting=self.weighting, k_health=float(k_health), k_comfort=float(k_comfort),
            a_w_m_s2=a_w, mtvv_m_s2=mt, mtvv_exp_m_s2=math.sqrt(self.max_exp), vdv_m_s1_75=v,
            crest_factor=cf, peak_weighted_m_s2=self.peak,
            additional_methods=additional_methods_needed(a_w, mt, v, cf, duration_s))


class StreamingEvaluator:
    """Evaluate a three-axis seat record chunk by chunk (ISO 2631-1, 2002/44/EC).

    Parameters
    ----------
    fs_hz : float
        Sample rate [Hz].
    weightings, k_health, k_comfort :
        As in :func:`~hislo.iso2631.evaluate.evaluate`.
    dc_offset_m_s2 : 3 floats, optional
        Offset subtracted from every sample [m/s^2] (e.g. gravity on z). Default: the mean
        of the first chunk, so a DC-coupled sensor gives no start-up transient; the
        weightings' band-limiting high-pass removes any remaining DC.
    tau_s : float
        Running r.m.s. integration time [s] (MTVV), 1 s.

    Examples
    --------
    >>> ev = StreamingEvaluator(1000.0)
    >>> for chunk in chunks:           # arrays of shape (m, 3), m/s^2
    ...     ev.update(chunk)
    >>> res = ev.result(exposure_s=8 * 3600)
    """

    def __init__(self, fs_hz: float, weightings=SEAT_WEIGHTINGS, k_health=ex.K_HEALTH_SEATED,
                 k_comfort=ex.K_COMFORT_SEATED, dc_offset_m_s2=None, tau_s: float = 1.0,
                 tolerance_db: float = FILTER_TOLERANCE_DB):
        if not (math.isfinite(fs_hz) and fs_hz > 0):
            raise InputError("fs_hz", fs_hz, "a sample rate > 0 Hz")
        self.fs_hz = float(fs_hz)
        self.weightings = tuple(weightings)
        self.k_health = tuple(k_health)
        self.k_comfort = tuple(k_comfort)
        self.offset = None if dc_offset_m_s2 is None else np.asarray(dc_offset_m_s2, float)
        self.axes = [_AxisStream(self.fs_hz, w, tau_s, tolerance_db) for w in self.weightings]
        self.n_samples = 0
        self._done = False

    def update(self, chunk_m_s2) -> None:
        """Add the next samples, shape (m, 3) [m/s^2]; errors name the absolute row."""
        if self._done:
            raise InputError("update", "after result()", "update() before result() only")
        a = np.asarray(chunk_m_s2, dtype=float)
        if a.ndim != 2 or a.shape[1] != 3:
            raise InputError("chunk", f"shape {a.shape}", "shape (m, 3): x, y, z")
        if a.shape[0] == 0:
            return
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            r, c = bad[0]
            raise InputError(f"accel_m_s2[{self.n_samples + r}, {AXES[c]}]", a[r, c],
                             "finite accelerations")
        if self.offset is None:
            self.offset = a.mean(axis=0)
        a = a - self.offset
        for j, axis in enumerate(self.axes):
            axis.update(np.ascontiguousarray(a[:, j]))
        self.n_samples += a.shape[0]

    def result(self, exposure_s: float | None = None) -> WbvResult:
        """Finish the stream and return the evaluation (call once)."""
        if self.n_samples < 2:
            raise InputError("record", f"{self.n_samples} sample(s)", "at least two samples")
        if not self._done:
            for axis in self.axes:
                axis.flush()
            self._done = True
        duration = self.n_samples / self.fs_hz
        exposure = duration if exposure_s is None else float(exposure_s)
        axes = {a: s.result(duration, self.k_health[j], self.k_comfort[j])
                for j, (a, s) in enumerate(zip(AXES, self.axes))}
        return assemble_result(axes, duration, exposure, self.fs_hz, self.k_health,
                               self.k_comfort, None, "filter-streaming")


def evaluate_stream(chunks: Iterable, fs_hz: float, exposure_s: float | None = None,
                    progress=None, **options) -> WbvResult:
    """Evaluate an iterable of (m, 3) chunks [m/s^2]; ``progress(n_samples)`` after each."""
    ev = StreamingEvaluator(fs_hz, **options)
    for chunk in chunks:
        ev.update(chunk)
        if progress is not None:
            progress(ev.n_samples)
    return ev.result(exposure_s)


def iter_array_chunks(accel_m_s2, chunk_samples: int = 1 << 20) -> Iterator[np.ndarray]:
    """Chunks of an (n, 3) array or memory map (e.g. ``np.load(path, mmap_mode="r")``)."""
    a = accel_m_s2
    for i in range(0, a.shape[0], chunk_samples):
        yield np.asarray(a[i:i + chunk_samples], dtype=float)


def iter_csv_chunks(path, time_column: str = "time_s",
                    columns=("x_m_s2", "y_m_s2", "z_m_s2"), unit: str | None = None,
                    block_bytes: int = 64 << 20) -> tuple[float, Iterator[np.ndarray]]:
    """Stream a large CSV record: returns (fs_hz, iterator of (m, 3) chunks [m/s^2]).

    The sample rate comes from the first block; every later time is checked against the
    uniform grid (within a quarter step) and a failure names the data row.
    """
    import pyarrow as pa
    import pyarrow.csv as pacsv

    from hislo.errors import DataFileError
    from hislo.iso2631.records import (
        _accel_factor,
        _header,
        _pick_columns,
        _time_factor,
        comment_lines,
    )

    path = str(path)
    header = _header(path)
    time_column, columns = _pick_columns(header, time_column, tuple(columns), path)
    names = [time_column, *columns]
    factors = np.array([_accel_factor(c, unit, path) for c in columns])
    tf = _time_factor(time_column, path)
    reader = pacsv.open_csv(
        path, read_options=pacsv.ReadOptions(block_size=block_bytes,
                                                skip_rows=comment_lines(path)),
        convert_options=pacsv.ConvertOptions(include_columns=names,
                                             column_types={n: pa.float64() for n in names}))
    first = reader.read_next_batch()
    t0 = first.column(time_column).to_numpy(zero_copy_only=False) * tf
    if t0.size < 2:
        raise DataFileError(f"{path}: fewer than two data rows in the first block")
    from hislo.iso2631.evaluate import sample_rate_from_time

    fs = sample_rate_from_time(t0)
    dt = 1.0 / fs

    def batches():
        row = 0
        batch = first
        while True:
            t = batch.column(time_column).to_numpy(zero_copy_only=False) * tf
            dev = np.abs(t - (t0[0] + dt * (row + np.arange(t.size))))
            bad = np.flatnonzero(~(dev <= 0.25 * dt))
            if bad.size:
                raise DataFileError(f"{path}: data row {row + bad[0] + 1}, column "
                                    f"{time_column!r}: {t[bad[0]]!r} is off the uniform "
                                    f"{fs:.6g} Hz grid (or NaN)")
            a = np.column_stack([batch.column(c).to_numpy(zero_copy_only=False)
                                 for c in columns]) * factors
            bad = np.argwhere(~np.isfinite(a))
            if bad.size:
                r, c = bad[0]
                raise DataFileError(f"{path}: data row {row + r + 1}, column "
                                    f"{columns[c]!r}: NaN or missing value")
            row += t.size
            yield a
            try:
                batch = reader.read_next_batch()
            except StopIteration:
                return

    return fs, batches()
