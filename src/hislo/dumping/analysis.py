"""From DEM pass records to a ForceHistory, per-pass figures and the momentum-flux check.

Sign convention (:class:`hislo.signals.ForceHistory`): the engine's trackers give the
force the particles exert ON the body; the load reported here is (F_x, F_y, −F_z), i.e.
vertical load positive when pressing down, horizontal components as exerted on the body
in truck axes (x forward, y left).

Static and dynamic parts. The static part is the weight of the material that has
*arrived* in the body, g·M_arrived(t): a particle counts from the first scan at which its
downward speed has fallen below half the largest it reached after leaving the dipper (it
has been stopped by the floor, a wall or the pile); once every particle is at rest this
is exactly the weight of the material at rest. The dynamic part is total − static: the
momentum the stream gives up on arrival plus the ringing of the bed. This is the same
split as the momentum-flux model (F = (1+e) ṁ v + g M), so the two compare directly.
``at_rest_kg`` (speed below ``settled_speed_m_s``) is reported alongside.

Momentum flux driven by the DEM's own discharge (``momentum_flux_from_discharge``): each
particle's crossing of the rim plane z_p = C (time t_c, vertical speed u_c), made in free
fall before it was stopped — or, for the particles stopped above it on a pile that has
risen above the rim (second pass), its crossing of the discharge plane z_p = z_d at the
open door's tip — is carried down to the pile
surface h_s(t_c) measured under the dipper by free fall, arriving at t_a = t_c + τ with
speed v = √(u_c² + 2 g (z_p − h_s)); F(t) = (1 + e) Σ m_i v_i δ(t − t_a,i)
(binned on the force samples and averaged over ``peak_window_s``) + g M(t), with e the
material's ``stream_restitution`` (physics notes §2.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hislo.dumping.passes import PassRecord
from hislo.dumping.settings import DumpSettings
from hislo.signals import ForceHistory, PassInfo
from hislo.units import GRAVITY_M_S2


@dataclass(frozen=True)
class PassFigures:
    """Per-pass results, times global [s], forces [N] (vertical, downward positive).

    The force figures, one definition each (docs/impact.md "Force figures"):
    ``peak_dynamic_N`` / ``peak_total_N`` are the largest dynamic / total load after the
    door opened, the total smoothed by a centred moving mean of ``peak_window_s``
    (:func:`smoothed_loads_N`); ``peak_dynamic_raw_N`` / ``raw_peak_total_N`` the same
    without smoothing, at the engine's output resolution (``record_interval_s`` means);
    ``static_after_N`` the load once the pass has settled (mean of its last 0.2 s; on a
    body that swings, two-way, less the rock's inertia m a_z: its weight,
    :func:`body_inertia_N`).
    """

    index: int
    door_open_s: float
    first_contact_s: float | None  # load 2 % of the pass weight above its pre-door level
    peak_s: float
    peak_dynamic_N: float
    peak_total_N: float
    raw_peak_total_N: float
    shovel_done_s: float | None
    settled_s: float | None
    static_after_N: float
    weight_in_body_N: float
    mf_peak_dynamic_N: float
    mf_peak_total_N: float
    mass_kg: float
    spilled_kg: float = 0.0
    retained_in_dipper_kg: float = 0.0
    dipper_hoist_m: float = 0.0  # largest hoist of the dipper while it dumped
    peak_dynamic_raw_N: float = float("nan")  # unsmoothed, output resolution


def moving_average(a: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over ``window`` samples (edges: shorter windows)."""
    if window <= 1:
        return np.asarray(a, float).copy()
    a = np.asarray(a, float)
    c = np.cumsum(np.r_[0.0, a])
    n = len(a)
    lo = np.clip(np.arange(n) - window // 2, 0, n)
    hi = np.clip(lo + window, 0, n)
    lo = np.clip(hi - window, 0, n)
    return (c[hi] - c[lo]) / (hi - lo)


def _window(settings: DumpSettings, time_s: np.ndarray) -> int:
    return window_samples(settings.peak_window_s, time_s)


def window_samples(window_s: float, time_s: np.ndarray) -> int:
    """Samples in a moving-mean window of ``window_s`` on the samples ``time_s`` (>= 1)."""
    dt = float(np.median(np.diff(time_s))) if len(time_s) > 1 else 1.0
    return max(1, int(round(window_s / dt)))


def smoothed_loads_N(time_s: np.ndarray, total_N: np.ndarray, static_N: np.ndarray,
                     window_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The smoothed vertical total and dynamic loads the peaks are taken on [N].

    total_s = centred moving mean of the total over ``window_s``; dynamic_s = total_s −
    static (the static part, the weight of the material arrived, is not smoothed: it
    only rises). ``window_s`` = 0 returns the loads as they are. The one definition of
    ``peak_dynamic_force_kN`` for the DEM (docs/impact.md "Force figures").
    """
    total_s = moving_average(total_N, window_samples(window_s, time_s)) if window_s > 0 \
        else np.asarray(total_N, float).copy()
    return total_s, total_s - static_N


def _static_series(rec: PassRecord, t: np.ndarray) -> np.ndarray:
    s = rec.scan
    return GRAVITY_M_S2 * np.interp(t, s["time_s"], s["arrived_kg"])


def body_inertia_N(rec: PassRecord, t: np.ndarray) -> np.ndarray:
    """m(t) a_z(t): the inertia of the arrived rock on a body that swings (two-way: the
    body on the truck's suspension), from the body's recorded heave (``meta
    ["body_offset_z_m"]``, second differences on the record's grid); zeros for a fixed
    body [N]. The rock at rest on the swinging body loads it with m (g + a_z): its weight
    is the load less this."""
    z = rec.meta.get("body_offset_z_m")
    if z is None or len(z) != len(t) or len(t) < 3:
        return np.zeros(len(t))
    a = np.gradient(np.gradient(np.asarray(z, float), t, edge_order=2), t, edge_order=2)
    return _static_series(rec, t) / GRAVITY_M_S2 * a


def open_tip_z_m(scenario, geometry_scale: float = 1.0) -> float:
    """Height of the open door's tip above the lowest floor point: the discharge plane [m]."""
    import math

    sh = scenario.shovel
    return scenario.dump_height_m - sh.door_length_m * geometry_scale * (
        math.sin(min(sh.door_open_angle_rad, math.pi / 2)) - math.sin(sh.door_closed_angle_rad))


def momentum_flux_from_discharge(rec: PassRecord, scenario, settings: DumpSettings,
                                 prior_mass_kg: float) -> tuple[np.ndarray, np.ndarray]:
    """Momentum-flux force of the pass's own discharge history on its force samples.

    Returns
    -------
    dynamic_N, static_N : arrays on ``rec.time_s`` (vertical, downward positive) [N]
    """
    e = scenario.material.stream_restitution
    t = rec.time_s
    z_d = open_tip_z_m(scenario, settings.geometry_scale)
    arrive = np.where(np.isnan(rec.arrive_t), np.inf, rec.arrive_t)
    # the rim crossing counts only when made in free fall, before the sphere was stopped
    rim = rec.is_new & np.isfinite(rec.rim_t) & np.isfinite(rec.rim_vz) & (rec.rim_t <= arrive)
    door = rec.is_new & ~rim & np.isfinite(rec.exit_t) & np.isfinite(rec.exit_vz)
    tc = np.r_[rec.rim_t[rim], rec.exit_t[door]]
    uc = np.maximum(-np.r_[rec.rim_vz[rim], rec.exit_vz[door]], 0.0)
    # the discharge plane rises with the dipper where it was hoisted (DumpSettings.hoist)
    lift_t = np.asarray(rec.meta.get("lift_t_s", [0.0, 1.0]), float)
    lift_z = np.asarray(rec.meta.get("lift_m", [0.0, 0.0]), float)
    z_door = z_d + np.interp(rec.exit_t[door], lift_t, lift_z)
    plane = np.r_[np.full(rim.sum(), scenario.truck.body_depth_m), z_door]
    m = np.r_[rec.masses_kg[rim], rec.masses_kg[door]]
    s = rec.scan
    h_s = np.interp(tc, s["time_s"], s["surface_m"])
    drop = np.maximum(plane - h_s, 0.0)
    v = np.sqrt(uc ** 2 + 2 * GRAVITY_M_S2 * drop)
    tau = (v - uc) / GRAVITY_M_S2
    ta = tc + tau
    edges = np.r_[t[0] - 0.5 * (t[1] - t[0]), 0.5 * (t[1:] + t[:-1]), t[-1] + 0.5 * (t[-1] - t[-2])]
    width = np.diff(edges)
    momentum, _ = np.histogram(ta, bins=edges, weights=(1 + e) * m * v)
    mass_in, _ = np.histogram(ta, bins=edges, weights=m)
    dyn = moving_average(momentum / width, _window(settings, t))
    static = GRAVITY_M_S2 * (prior_mass_kg + np.cumsum(mass_in))
    return dyn, static


def pass_figures(rec: PassRecord, scenario, settings: DumpSettings,
                 prior_mass_kg: float) -> PassFigures:
    """First contact, peak, settle time, static load and the momentum-flux check of a pass."""
    t = rec.time_s
    total = -rec.force_N["body"][:, 2]
    static = _static_series(rec, t)
    total_s, dyn_s = smoothed_loads_N(t, total, static, settings.peak_window_s)
    pre = (t <= rec.door_open_s) & (t > rec.door_open_s - 0.1)
    base = float(np.mean(total[pre])) if pre.any() else 0.0
    pass_weight = GRAVITY_M_S2 * rec.masses_kg[rec.is_new].sum()
    rise = np.flatnonzero((t > rec.door_open_s) & (total_s - base > 0.02 * pass_weight))
    first = float(t[rise[0]]) if rise.size else None
    win = t > rec.door_open_s
    i = int(np.argmax(np.where(win, dyn_s, -np.inf)))
    j = int(np.argmax(np.where(win, total_s, -np.inf)))
    tail = t >= t[-1] - 0.2
    mf_dyn, mf_static = momentum_flux_from_discharge(rec, scenario, settings, prior_mass_kg)
    in_body = rec.scan["arrived_kg"][-1]
    return PassFigures(rec.index, rec.door_open_s, first, float(t[i]), float(dyn_s[i]),
                       float(total_s[j]), float(np.max(np.where(win, total, -np.inf))),
                       rec.done_s, rec.settled_s,
                       float(np.mean((total - body_inertia_N(rec, t))[tail])),
                       GRAVITY_M_S2 * in_body, float(np.max(mf_dyn)),
                       float(np.max(moving_average(mf_dyn + mf_static, 1))),
                       float(rec.masses_kg[rec.is_new].sum()),
                       float(rec.scan["spilled_kg"][-1]) if "spilled_kg" in rec.scan else 0.0,
                       float(rec.scan["in_dipper_kg"][-1]),
                       float(np.max(rec.meta.get("lift_m", [0.0]))),
                       float(np.max(np.where(win, total - static, -np.inf))))


def force_history(records: list[PassRecord], scenario, settings: DumpSettings,
                  fill_settle_s: float = 0.0) -> ForceHistory:
    """One ForceHistory over all passes, the swing between them shown as a flat stretch.

    Before pass 1 (the load settling in the dipper) and during each swing the body carries
    the weight of what is already in it; those stretches are represented by their end
    samples (nothing is integrated there).
    """
    ts, stat, dyn, infos = [], [], [], []
    prior = 0.0
    for k, rec in enumerate(records):
        t = rec.time_s
        load = rec.force_N["body"] * np.array([1.0, 1.0, -1.0])
        s = np.zeros_like(load)
        s[:, 2] = _static_series(rec, t)
        if k == 0 and t[0] > 0:
            ts.append(np.array([0.0]))
            stat.append(np.zeros((1, 3)))
            dyn.append(np.zeros((1, 3)))
        elif k > 0:  # swing: flat at the settled load of the previous pass
            prev_t = ts[-1][-1]
            start = t[0] + 0.02  # the first 20 ms of a fresh system build its contacts
            if start > prev_t + 2e-3:
                last_t = ts[-1]
                tail = last_t >= last_t[-1] - 0.1
                s_end = stat[-1][tail].mean(axis=0, keepdims=True)
                d_end = dyn[-1][tail].mean(axis=0, keepdims=True)
                ts.append(np.array([prev_t + 1e-3, start - 1e-3]))
                stat.append(np.repeat(s_end, 2, axis=0))
                dyn.append(np.repeat(d_end, 2, axis=0))
        keep = t > (ts[-1][-1] if ts else -np.inf)
        ts.append(t[keep])
        stat.append(s[keep])
        dyn.append((load - s)[keep])
        f = pass_figures(rec, scenario, settings, prior)
        infos.append(PassInfo(rec.index, rec.door_open_s, f.shovel_done_s or rec.end_s, f.mass_kg,
                              f.first_contact_s, f.peak_s, f.peak_dynamic_N, f.settled_s,
                              f.peak_dynamic_raw_N, f.peak_total_N, f.static_after_N))
        prior += f.mass_kg
    torque = np.concatenate([r.torque_N_m for r in records])
    return ForceHistory(np.concatenate(ts), np.concatenate(stat), np.concatenate(dyn), "dem",
                        np.zeros(3), tuple(infos),
                        meta={"fill_settle_s": fill_settle_s,
                              "peak_window_s": settings.peak_window_s,
                              "torque_about_floor_centre_N_m": torque,
                              "sign": "z downward positive; x, y as exerted on the body"})


def discharge_duration_s(res, pass_index: int) -> float:
    """Time between 10 % and 90 % of the pass mass crossing the rim, over 0.8 [s]."""
    rec = res.records[pass_index - 1]
    sel = rec.is_new & np.isfinite(rec.rim_t)
    if sel.sum() < 10:
        return float("nan")
    order = np.argsort(rec.rim_t[sel])
    t = rec.rim_t[sel][order]
    cm = np.cumsum(rec.masses_kg[sel][order]) / rec.masses_kg[rec.is_new].sum()
    return float((np.interp(0.9, cm, t) - np.interp(0.1, cm, t)) / 0.8)


def cushioning_percent(pass1_peak: float, pass2_peak: float) -> float:
    """Reduction of the pass-2 dynamic peak against pass 1, 100 (P₁ − P₂)/P₁ [%]."""
    return 100.0 * (pass1_peak - pass2_peak) / pass1_peak if pass1_peak > 0 else float("nan")


def run_figures(result) -> dict[str, float]:
    """Every per-run figure of a DEM run, named with its unit (kN, s, kg, %).

    The one place the run's figures get their names: ``hislo dem run --seeds`` members,
    ``hislo run --impact dem --seeds`` and the thesis tables of ``hislo reproduce thesis``
    read them (docs/impact.md "Force figures"). Per pass k: ``pass<k>_peak_dynamic_force_kN``
    (after the ``peak_window_s`` moving mean), ``pass<k>_peak_dynamic_force_raw_kN``,
    ``pass<k>_peak_total_force_kN``, ``pass<k>_peak_total_force_raw_kN``,
    ``pass<k>_momentum_flux_peak_dynamic_force_kN`` / ``..._total_force_kN`` (the
    momentum flux of the pass's own discharge), ``pass<k>_discharge_duration_s``,
    ``pass<k>_mass_kg``, the timeline ``pass<k>_first_contact_s``, ``_peak_s``,
    ``_shovel_done_s``, ``_settled_s`` (NaN where not reached) and, for k >= 2,
    ``pass<k>_static_load_kN``; then ``cushioning_percent`` (two passes or more),
    ``static_load_kN`` (after pass 1), ``spilled_kg`` and ``fill_porosity``.

    Parameters
    ----------
    result : hislo.dumping.runner.DumpResult
    """
    nan = lambda v: float("nan") if v is None else float(v)
    figs = result.figures
    row: dict[str, float] = {}
    for f in figs:
        p = f"pass{f.index}_"
        row.update({p + "peak_dynamic_force_kN": f.peak_dynamic_N / 1e3,
                    p + "peak_dynamic_force_raw_kN": f.peak_dynamic_raw_N / 1e3,
                    p + "peak_total_force_kN": f.peak_total_N / 1e3,
                    p + "peak_total_force_raw_kN": f.raw_peak_total_N / 1e3,
                    p + "momentum_flux_peak_dynamic_force_kN": f.mf_peak_dynamic_N / 1e3,
                    p + "momentum_flux_peak_total_force_kN": f.mf_peak_total_N / 1e3,
                    p + "discharge_duration_s": discharge_duration_s(result, f.index),
                    p + "mass_kg": f.mass_kg,
                    p + "first_contact_s": nan(f.first_contact_s), p + "peak_s": f.peak_s,
                    p + "shovel_done_s": nan(f.shovel_done_s), p + "settled_s": nan(f.settled_s)})
        if f.index > 1:
            row[p + "static_load_kN"] = f.static_after_N / 1e3
    if len(figs) >= 2:
        row["cushioning_percent"] = cushioning_percent(figs[0].peak_dynamic_N,
                                                       figs[1].peak_dynamic_N)
    row["static_load_kN"] = figs[0].static_after_N / 1e3
    row["spilled_kg"] = figs[-1].spilled_kg
    row["fill_porosity"] = result.fill.porosity
    return {k: float(v) for k, v in row.items()}
