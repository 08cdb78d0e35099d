"""Mass-flow profiles of a (sub-)pass, as piecewise-linear shapes on t/ε ∈ [0, 1].

Each profile is normalised so that the mass flow integrates to the sub-pass mass; its
cumulative integral (mass delivered) is evaluated exactly.
"""

from __future__ import annotations

import numpy as np


def profile_points(plan) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints (x = t/ε, relative rate) of the plan's mass-flow profile."""
    if plan.mass_flow_profile == "uniform":
        x, y = [0.0, 1.0], [1.0, 1.0]
    elif plan.mass_flow_profile == "trapezoidal":
        r = plan.ramp_fraction
        x, y = ([0.0, r, 1.0 - r, 1.0], [0.0, 1.0, 1.0, 0.0]) if r < 0.5 else \
            ([0.0, 0.5, 1.0], [0.0, 1.0, 0.0])
    else:
        x, y = zip(*plan.user_profile)
    x, y = np.asarray(x, float), np.asarray(y, float)
    area = np.trapezoid(y, x)
    return x, y / area


def rate(x_pts, y_pts, x: np.ndarray) -> np.ndarray:
    """Normalised rate at ``x`` = t/ε (zero outside [0, 1), so that back-to-back
    sub-passes never overlap at their shared instant) [1 per unit x]."""
    inside = (x >= 0) & (x < 1)
    return np.where(inside, np.interp(x, x_pts, y_pts), 0.0)


def cumulative(x_pts, y_pts, x: np.ndarray) -> np.ndarray:
    """Exact integral of the piecewise-linear rate from 0 to ``x`` (0 before, 1 after)."""
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    seg_area = 0.5 * (y_pts[1:] + y_pts[:-1]) * np.diff(x_pts)
    cum = np.concatenate([[0.0], np.cumsum(seg_area)])
    k = np.clip(np.searchsorted(x_pts, x, side="right") - 1, 0, len(x_pts) - 2)
    dx = x - x_pts[k]
    slope = (y_pts[k + 1] - y_pts[k]) / (x_pts[k + 1] - x_pts[k])
    return cum[k] + y_pts[k] * dx + 0.5 * slope * dx ** 2
