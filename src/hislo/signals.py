"""Data passed between the stages of hislo: frozen, labelled, SI, time along axis 0.

- :class:`ForceHistory`: the force of the rock on the truck body (impact models, DEM).
- :class:`Response`: accelerations at named points of the truck and operator (vibration).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hislo.provenance import Provenance

AXES = ("x", "y", "z")
"""Truck-body axes: x forward (towards the cab), y to the left, z up."""


def _frozen(a, ndim: int, name: str, dtype=float) -> np.ndarray:
    arr = np.array(a, dtype=dtype, copy=True)
    if arr.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {arr.shape}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class PassInfo:
    """Timing and force figures of one shovel pass in a force history (times in s from
    t = 0, vertical loads in N, downward positive).

    ``peak_dynamic_N`` is the pass's dynamic peak as the model defines it: after the
    history's smoothing window ``meta["peak_window_s"]`` (DEM: a centred moving mean),
    the model's own peak for the analytic models (no smoothing). The figures a model
    does not give are None; docs/impact.md "Force figures" has the definitions.
    """

    index: int
    start_s: float
    end_s: float
    mass_kg: float
    first_contact_s: float | None = None
    peak_s: float | None = None
    peak_dynamic_N: float | None = None
    settled_s: float | None = None
    peak_dynamic_raw_N: float | None = None  # at the model's output resolution
    peak_total_N: float | None = None  # static + dynamic, same smoothing as peak_dynamic_N
    static_load_N: float | None = None  # load once this pass's material is at rest


@dataclass(frozen=True)
class ForceHistory:
    """Force of the material on the truck body against time.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
        Sample times [s], strictly increasing.
    static_N : ndarray, shape (n, 3)
        Weight of the material at rest in the body [N], truck-body axes (z up; a weight
        pressing down on the body is a *positive* z load here: it is the load magnitude
        along -z, reported as positive downward force on the body).
    dynamic_N : ndarray, shape (n, 3)
        Impact part [N] (total minus static), same sign convention.
    point_m : ndarray, shape (3,) or (n, 3)
        Application point in truck-body axes [m] (origin: body floor centre).
    model : str
        Name of the impact model that produced it.
    passes : tuple of PassInfo
        Per-pass timing and peaks.
    provenance : Provenance
    meta : dict
        Model parameters that a reader needs (pulse width, restitution ...), SI values.

    Notes
    -----
    Sign convention: loads are reported as the downward force the rock exerts on the
    body, positive when pressing down, because that is what the thesis tabulates.
    """

    time_s: np.ndarray
    static_N: np.ndarray
    dynamic_N: np.ndarray
    model: str
    point_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    passes: tuple[PassInfo, ...] = ()
    provenance: Provenance | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        t = _frozen(self.time_s, 1, "time_s")
        if t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("time_s must be strictly increasing with at least 2 samples")
        object.__setattr__(self, "time_s", t)
        for name in ("static_N", "dynamic_N"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim == 1:
                arr = np.column_stack([np.zeros_like(arr), np.zeros_like(arr), arr])
            if arr.shape != (t.size, 3):
                raise ValueError(f"{name} must have shape ({t.size}, 3), got {arr.shape}")
            object.__setattr__(self, name, _frozen(arr, 2, name))
        object.__setattr__(self, "point_m", _frozen(self.point_m, np.ndim(self.point_m), "point_m"))

    @property
    def total_N(self) -> np.ndarray:
        """Static plus dynamic force [N], shape (n, 3)."""
        return self.static_N + self.dynamic_N

    @property
    def vertical_total_N(self) -> np.ndarray:
        """Vertical (z) total load [N], shape (n,)."""
        return self.total_N[:, 2]

    @property
    def vertical_dynamic_N(self) -> np.ndarray:
        """Vertical (z) dynamic load [N], shape (n,)."""
        return self.dynamic_N[:, 2]

    @property
    def sample_rate_hz(self) -> float:
        """Mean sample rate [Hz]."""
        return (self.time_s.size - 1) / (self.time_s[-1] - self.time_s[0])

    def peak_dynamic_N(self) -> float:
        """Largest vertical dynamic load [N]."""
        return float(np.max(self.vertical_dynamic_N))

    def peak_total_N(self) -> float:
        """Largest vertical total load [N]."""
        return float(np.max(self.vertical_total_N))

    def impulse_Ns(self, part: str = "dynamic") -> float:
        """Time integral of the vertical ``part`` ('dynamic', 'static', 'total') [N s]."""
        series = {"dynamic": self.vertical_dynamic_N, "static": self.static_N[:, 2],
                  "total": self.vertical_total_N}[part]
        return float(np.trapezoid(series, self.time_s))

    def resample(self, sample_rate_hz: float) -> "ForceHistory":
        """Linearly interpolated copy on a uniform grid of ``sample_rate_hz``."""
        n = int(np.floor((self.time_s[-1] - self.time_s[0]) * sample_rate_hz)) + 1
        t = self.time_s[0] + np.arange(n) / sample_rate_hz
        interp = lambda a: np.column_stack([np.interp(t, self.time_s, a[:, i]) for i in range(3)])
        return ForceHistory(t, interp(self.static_N), interp(self.dynamic_N), self.model,
                            self.point_m if np.ndim(self.point_m) == 1 else
                            interp(self.point_m), self.passes, self.provenance, dict(self.meta))

    def to_columns(self) -> dict[str, np.ndarray]:
        """Columns for CSV/Parquet output, names carrying their unit."""
        cols = {"time_s": self.time_s}
        for i, ax in enumerate(AXES):
            cols[f"static_{ax}_N"] = self.static_N[:, i]
            cols[f"dynamic_{ax}_N"] = self.dynamic_N[:, i]
            cols[f"total_{ax}_N"] = self.total_N[:, i]
        return cols

    def plot(self, ax=None, unit: str = "kN", label: str | None = None, total: bool = True):
        """Plot the vertical load against time on a matplotlib axis (created if None)."""
        import matplotlib.pyplot as plt

        from hislo.units import from_si

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4))
        series = self.vertical_total_N if total else self.vertical_dynamic_N
        ax.plot(self.time_s, from_si(1.0, unit) * series, label=label or self.model, lw=1.2)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{'total' if total else 'dynamic'} vertical load on body [{unit}]")
        ax.grid(True, alpha=0.3)
        return ax


@dataclass(frozen=True)
class Response:
    """Accelerations at named points of the truck and operator against time.

    Attributes
    ----------
    time_s : ndarray, shape (n,)
    accel_m_s2 : dict[str, ndarray of shape (n, 3)]
        Point name (``seat``, ``lumbar``, ``cervical``, ``cab_floor`` ...) to x, y, z
        acceleration [m/s^2] in the point's axes (x forward, y left, z up).
    model : str
    dof_labels : tuple of str
    provenance : Provenance or None
    """

    time_s: np.ndarray
    accel_m_s2: dict[str, np.ndarray]
    model: str
    dof_labels: tuple[str, ...] = ()
    provenance: Provenance | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        t = _frozen(self.time_s, 1, "time_s")
        object.__setattr__(self, "time_s", t)
        acc = {}
        for name, a in self.accel_m_s2.items():
            a = _frozen(a, 2, f"accel_m_s2[{name}]")
            if a.shape != (t.size, 3):
                raise ValueError(f"accel_m_s2[{name}] must have shape ({t.size}, 3)")
            acc[name] = a
        object.__setattr__(self, "accel_m_s2", acc)

    @property
    def points(self) -> tuple[str, ...]:
        return tuple(self.accel_m_s2)

    def continued(self, time_s: np.ndarray, tail_time_s: np.ndarray,
                  tail_accel_m_s2: dict[str, np.ndarray], meta: dict | None = None) -> "Response":
        """This response continued on the longer grid ``time_s`` (whose first samples are
        this response's ``time_s``), from tail samples taken after its end.

        The new samples are interpolated linearly between this response's last sample and
        the tail samples (``tail_time_s`` (m,) [s], ``tail_accel_m_s2``: point to (m, 3)
        [m/s^2], every point of this response). ``meta`` replaces the metadata (default:
        a copy of this response's)."""
        new_t = np.asarray(time_s, float)[self.time_s.size:]
        tt = np.concatenate([self.time_s[-1:], np.asarray(tail_time_s, float)])
        acc = {}
        for p, a in self.accel_m_s2.items():
            aa = np.vstack([a[-1:], np.asarray(tail_accel_m_s2[p], float).reshape(-1, 3)])
            ext = np.column_stack([np.interp(new_t, tt, aa[:, k]) for k in range(3)])
            acc[p] = np.vstack([a, ext])
        return Response(np.asarray(time_s, float), acc, self.model, self.dof_labels,
                        self.provenance, dict(self.meta) if meta is None else meta)

    def rms_m_s2(self, point: str, t0: float | None = None, t1: float | None = None) -> np.ndarray:
        """Unweighted r.m.s. of x, y, z at ``point`` over [t0, t1] [m/s^2], shape (3,)."""
        mask = np.ones(self.time_s.size, bool)
        if t0 is not None:
            mask &= self.time_s >= t0
        if t1 is not None:
            mask &= self.time_s <= t1
        a = self.accel_m_s2[point][mask]
        return np.sqrt(np.mean(a ** 2, axis=0))

    def plot(self, point: str | None = None, ax=None):
        """Plot x, y, z acceleration at ``point`` (default: ``seat``, else the first point)
        against time on a matplotlib axis (created if None); returns the axis."""
        import matplotlib.pyplot as plt

        if point is None:
            point = "seat" if "seat" in self.accel_m_s2 else self.points[0]
        if point not in self.accel_m_s2:
            from hislo.errors import InputError

            raise InputError("point", point, ", ".join(self.points))
        if ax is None:
            _, ax = plt.subplots(figsize=(8, 4))
        for i, axis in enumerate(AXES):
            ax.plot(self.time_s, self.accel_m_s2[point][:, i], lw=0.7, label=axis)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{point} acceleration [m/s²]")
        ax.set_title(self.model)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, ncol=3)
        return ax

    def to_columns(self) -> dict[str, np.ndarray]:
        """Columns for CSV/Parquet output: ``time_s`` and ``<point>_<axis>_m_s2``."""
        cols = {"time_s": self.time_s}
        for name, a in self.accel_m_s2.items():
            for i, ax in enumerate(AXES):
                cols[f"{name}_{ax}_m_s2"] = a[:, i]
        return cols
