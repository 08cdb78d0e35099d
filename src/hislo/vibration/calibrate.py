"""Calibration of a multibody model to target r.m.s. accelerations.

The shipped CAT 793D set is fitted to Aouad & Frimpong (2013) as tabulated by Ali (2016),
Table 5.4 (seat, lumbar and cervical r.m.s. in x, y, z for passes 1 and 2), under *their*
loading case: the point load of eq. 1.1, F_0 = 1 MN, from a 10 m dump. The thesis states
neither the pulse's duration nor the r.m.s. window, so hislo assumes (and records in the
calibration file):

* the ``aouad-point`` force of :mod:`hislo.impact`: a 1 MN half-sine at each pass's first
  contact whose width is *fitted* (bounded 5-200 ms), its impact part only (eq. 1.1 has no
  weight term);
* r.m.s. over a window of :data:`RMS_WINDOW_S` seconds from each pass's first contact;
* the material of pass 1 at rest in the body during pass 2 (mass scheduling).

Fitted parameters move only within stated physical bounds (:data:`AOUAD_PARAMETERS`); the
seated human's vertical Boileau-Rakheja parameters are not fitted.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hislo.errors import InputError

RMS_WINDOW_S = 5.0
"""R.m.s. window after each pass's first contact [s] (assumed: the thesis gives none)."""

LOAD = "dynamic"
"""Load applied in the thesis's loading cases: the impact part only (eq. 1.1 and eq. 3.32
have no weight term, and the ADAMS runs of Ali 2016 used those functions)."""

CAB_MOUNTS = ("cab_mount_front_left", "cab_mount_front_right", "cab_mount_rear_left",
              "cab_mount_rear_right")


@dataclass(frozen=True)
class FitParameter:
    """One fitted value written to every key of ``keys`` (dotted model names with an axis
    component, e.g. ``elements.seat_suspension.stiffness_N_m[z]``), searched in log space
    between ``lower`` and ``upper`` (SI)."""

    name: str
    keys: tuple[str, ...]
    lower: float
    upper: float
    log: bool = True
    note: str = ""

    def __post_init__(self):
        if not 0 < self.lower < self.upper if self.log else not self.lower < self.upper:
            raise InputError(f"fit parameter {self.name}", (self.lower, self.upper),
                             "lower < upper (and > 0 for a log-scaled parameter)")


@dataclass(frozen=True)
class Target:
    """Target r.m.s. [m/s²] at a point, axis and pass (1-based), with a weight."""

    point: str
    axis: str
    pass_index: int
    rms_m_s2: float
    weight: float = 1.0


def _mounts(attr: str, axes: str) -> tuple[str, ...]:
    return tuple(f"elements.{m}.{attr}[{a}]" for m in CAB_MOUNTS for a in axes)


AOUAD_PARAMETERS: tuple[FitParameter, ...] = (
    FitParameter("cab_mount_kz_N_m", _mounts("stiffness_N_m", "z"), 2e5, 3e7,
                 note="rubber/viscoelastic cab isolator, per mount"),
    FitParameter("cab_mount_cz_N_s_m", _mounts("damping_N_s_m", "z"), 5e2, 1e5),
    FitParameter("cab_mount_kxy_N_m", _mounts("stiffness_N_m", "xy"), 1e5, 2e7),
    FitParameter("cab_mount_cxy_N_s_m", _mounts("damping_N_s_m", "xy"), 2e2, 1e5),
    FitParameter("seat_kz_N_m", ("elements.seat_suspension.stiffness_N_m[z]",), 5e3, 3e6,
                 note="from a soft air suspension (~1.5 Hz) to a locked-out seat on its pedestal"),
    FitParameter("seat_cz_N_s_m", ("elements.seat_suspension.damping_N_s_m[z]",), 2e1, 1e4),
    FitParameter("seat_kxy_N_m", ("elements.seat_suspension.stiffness_N_m[x]",
                                  "elements.seat_suspension.stiffness_N_m[y]"), 5e3, 2e6),
    FitParameter("seat_cxy_N_s_m", ("elements.seat_suspension.damping_N_s_m[x]",
                                    "elements.seat_suspension.damping_N_s_m[y]"), 1e2, 2e4),
    FitParameter("strut_front_kz_N_m", ("elements.strut_front_left.stiffness_N_m[z]",
                                        "elements.strut_front_right.stiffness_N_m[z]"),
                 8e5, 8e6, note="linearised gas spring, empty to loaded"),
    FitParameter("strut_front_cz_N_s_m", ("elements.strut_front_left.damping_N_s_m[z]",
                                          "elements.strut_front_right.damping_N_s_m[z]"),
                 2e4, 6e5),
    FitParameter("strut_rear_kz_N_m", ("elements.strut_rear_left.stiffness_N_m[z]",
                                       "elements.strut_rear_right.stiffness_N_m[z]"),
                 8e5, 1e7),
    FitParameter("strut_rear_cz_N_s_m", ("elements.strut_rear_left.damping_N_s_m[z]",
                                         "elements.strut_rear_right.damping_N_s_m[z]"),
                 2e4, 8e5),
    FitParameter("body_pad_kz_N_m", tuple(f"elements.body_pad_front_{s}.stiffness_N_m[z]"
                                          for s in ("left", "right")), 1e7, 1e9,
                 note="rubber pads between dump body and frame"),
    FitParameter("body_pad_cz_N_s_m", tuple(f"elements.body_pad_front_{s}.damping_N_s_m[z]"
                                            for s in ("left", "right")), 1e3, 1e6),
    FitParameter("load_origin_x_m", ("load_origin_m[x]",), 0.0, 3.0, log=False,
                 note="body floor centre ahead of the rear axle (estimate 1.32 m)"),
    FitParameter("pulse_width_s", ("force.pulse_width_s",), 0.005, 0.2,
                 note="duration of Aouad & Frimpong's 1 MN point load (eq. 1.1 gives none)"),
)


AOUAD_START: dict[str, float] = {
    "cab_mount_kz_N_m": 10911100.0, "cab_mount_cz_N_s_m": 567.589, "cab_mount_kxy_N_m": 388158.0,
    "cab_mount_cxy_N_s_m": 201.734, "seat_kz_N_m": 1366560.0, "seat_cz_N_s_m": 26.9972,
    "seat_kxy_N_m": 236898.0, "seat_cxy_N_s_m": 103.222, "strut_front_kz_N_m": 7761820.0,
    "strut_front_cz_N_s_m": 39827.7, "strut_rear_kz_N_m": 1429680.0,
    "strut_rear_cz_N_s_m": 70667.9, "body_pad_kz_N_m": 141815000.0,
    "body_pad_cz_N_s_m": 7899.89, "load_origin_x_m": 1.09677, "pulse_width_s": 0.0243795}
"""Start point of the last stage of the shipped fit. How it was reached (from the priors the
fit stalls in a low-frequency local minimum with lumbar > seat): a coarse grid over body-pad,
cab-mount and seat stiffness and pulse width; a fit with first-pass z weighted 4; one with
:func:`table_5_4_targets` weights (25); one with :func:`shipped_targets`. The last stage
(:func:`main`: :func:`shipped_targets`, 10 iterations, then :func:`finalise`) gives the
shipped overlay."""


def table_5_4_targets(weights_z_pass1: float = 25.0, weight_other: float = 1.0,
                      weight_pass2: float = 0.5) -> tuple[Target, ...]:
    """Targets from Ali (2016) Table 5.4 (Aouad & Frimpong 2013), shipped as package data."""
    rows = reference_table("table_5_4_aouad_frimpong_2013_rms")
    cols = {"x": "x_front_back_m_s2", "y": "y_right_left_m_s2", "z": "z_up_down_m_s2"}
    out = []
    for r in rows:
        p = int(r["pass"])
        for ax, c in cols.items():
            w = weights_z_pass1 if (ax == "z" and p == 1) else weight_other
            out.append(Target(r["location"], ax, p, float(r[c]),
                              w * (1.0 if p == 1 else weight_pass2)))
    return tuple(out)


def reference_table(name: str) -> list[dict[str, str]]:
    """Rows of a thesis table shipped in ``hislo/data/thesis`` (Ali 2016; see CITATION.md)."""
    import csv
    from importlib import resources

    text = (resources.files("hislo") / "data" / "thesis" / f"{name}.csv").read_text()
    return list(csv.DictReader(text.splitlines()))


def aouad_force(sample_rate_hz: float = 1000.0, pulse_width_s: float | None = None):
    """Aouad & Frimpong's loading case: ``aouad-point`` (1 MN half-sine at each pass's first
    contact, plus the weight step), two passes of the default scenario (P&H 4100XPC, 90.7 t
    per pass, CAT 793D). ``pulse_width_s`` default: the calibrated value."""
    from hislo.impact import compute_force
    from hislo.scenario import default_scenario

    if pulse_width_s is None:
        from hislo.vibration.models import calibration_info

        pulse_width_s = float(calibration_info().get("pulse_width_s", 0.1))
    return compute_force(default_scenario(), model="aouad-point", sample_rate_hz=sample_rate_hz,
                         pulse_width_s=pulse_width_s)


def pass_rms(response, force, point: str, window_s: float = RMS_WINDOW_S) -> np.ndarray:
    """Unweighted r.m.s. [m/s²] of x, y, z at ``point`` per pass: rows = passes."""
    rows = []
    for p in force.passes:
        t0 = p.first_contact_s if p.first_contact_s is not None else p.start_s
        rows.append(response.rms_m_s2(point, t0, t0 + window_s))
    return np.array(rows)


def pass_weighted_rms(response, force, point: str, window_s: float = RMS_WINDOW_S
                      ) -> np.ndarray:
    """ISO 2631-1 frequency-weighted r.m.s. a_w [m/s²] per pass (x, y: Wd; z: Wk).

    The whole record is weighted first (the filter sees the run-up), then the r.m.s. is taken
    over each pass window."""
    from hislo.iso2631 import apply_weighting

    fs = 1.0 / (response.time_s[1] - response.time_s[0])
    a = response.accel_m_s2[point]
    w = np.column_stack([apply_weighting(a[:, i], fs, wt) for i, wt in
                         enumerate(("Wd", "Wd", "Wk"))])
    out = []
    for p in force.passes:
        t0 = p.first_contact_s if p.first_contact_s is not None else p.start_s
        sel = (response.time_s >= t0) & (response.time_s <= t0 + window_s)
        out.append(np.sqrt(np.mean(w[sel] ** 2, axis=0)))
    return np.array(out)


def apply_parameters(model, params: tuple[FitParameter, ...], values, source: str = ""):
    """Model copy with each fitted value written to all its keys (``force.*`` keys skipped)."""
    updates = {}
    for p, v in zip(params, values):
        for k in p.keys:
            if not k.startswith("force."):
                updates[k] = float(v)
    return model.with_parameters(updates, source or None)


def force_options(params: tuple[FitParameter, ...], values) -> dict[str, float]:
    """Loading-case options among the fitted values (keys ``force.<option>``)."""
    return {k.split(".", 1)[1]: float(v) for p, v in zip(params, values) for k in p.keys
            if k.startswith("force.")}


@dataclass(frozen=True)
class CalibrationResult:
    values: dict[str, float]
    model: object
    achieved: tuple[tuple[Target, float], ...]
    cost: float
    n_evaluations: int

    def relative_errors(self) -> list[float]:
        return [a / t.rms_m_s2 - 1 for t, a in self.achieved]


def calibrate(model, force, targets: tuple[Target, ...] = (),
              params: tuple[FitParameter, ...] = AOUAD_PARAMETERS,
              window_s: float = RMS_WINDOW_S, x0: dict[str, float] | None = None,
              max_evaluations: int = 40, progress=None, load: str = LOAD) -> CalibrationResult:
    """Fit ``params`` so the r.m.s. at the targets match (least squares on log ratios).

    Parameters
    ----------
    model : MultibodyModel
        Starting model (its current values are the start point unless ``x0`` is given).
    force : ForceHistory or callable
        Loading case, or a function of the ``force.*`` fitted options returning it
        (e.g. ``lambda pulse_width_s: aouad_force(pulse_width_s=pulse_width_s)``).
    targets : tuple of Target
        Default: :func:`table_5_4_targets`.
    progress : callable, optional
        Called with (evaluation number, cost) after each evaluation.
    """
    from scipy.optimize import least_squares

    from hislo.vibration.response import truck_response

    targets = targets or table_5_4_targets()
    points = tuple(sorted({t.point for t in targets}))
    axis = {"x": 0, "y": 1, "z": 2}
    current = model.parameters()

    def start(p: FitParameter) -> float:
        if x0 and p.name in x0:
            return x0[p.name]
        if p.keys[0].startswith("force."):
            return float(np.sqrt(p.lower * p.upper)) if p.log else 0.5 * (p.lower + p.upper)
        base, comp = p.keys[0][:-1].split("[")
        return float(current[base][axis[comp]])

    lo = np.array([np.log(p.lower) if p.log else p.lower for p in params])
    hi = np.array([np.log(p.upper) if p.log else p.upper for p in params])
    s0 = np.array([np.log(start(p)) if p.log else start(p) for p in params])
    s0 = np.clip(s0, lo + 1e-6, hi - 1e-6)
    unpack = lambda s: [np.exp(v) if p.log else v for p, v in zip(params, s)]
    count = [0]

    def achieved(s):
        vals = unpack(s)
        m = apply_parameters(model, params, vals)
        fh = force(**force_options(params, vals)) if callable(force) else force
        r = truck_response(fh, m, points, load=load)
        table = {pt: pass_rms(r, fh, pt, window_s) for pt in points}
        return m, [table[t.point][t.pass_index - 1, axis[t.axis]] for t in targets]

    wts = np.sqrt(np.array([t.weight for t in targets]))
    goal = np.log([t.rms_m_s2 for t in targets])

    def residual(s):
        _, a = achieved(s)
        count[0] += 1
        res = wts * (np.log(np.maximum(a, 1e-12)) - goal)
        if progress:
            progress(count[0], float(res @ res))
        return res

    sol = least_squares(residual, s0, bounds=(lo, hi), x_scale=1.0, diff_step=1e-3,
                        max_nfev=max_evaluations, xtol=1e-6, ftol=1e-8)
    m, a = achieved(sol.x)
    vals = {p.name: float(v) for p, v in zip(params, unpack(sol.x))}
    return CalibrationResult(vals, m, tuple(zip(targets, map(float, a))), float(2 * sol.cost),
                             count[0])


def evaluate(model, force, targets: tuple[Target, ...], window_s: float = RMS_WINDOW_S,
             load: str = LOAD) -> tuple[tuple[Target, float], ...]:
    """(target, achieved r.m.s. [m/s²]) for a model under a loading case."""
    from hislo.vibration.response import truck_response

    points = tuple(sorted({t.point for t in targets}))
    r = truck_response(force, model, points, load=load)
    table = {pt: pass_rms(r, force, pt, window_s) for pt in points}
    axis = {"x": 0, "y": 1, "z": 2}
    return tuple((t, float(table[t.point][t.pass_index - 1, axis[t.axis]])) for t in targets)


ACCEPTANCE = {"seat": 0.10, "lumbar": 0.15, "cervical": 0.15}
"""Issue 5's tolerances on the first-pass vertical r.m.s. of Table 5.4 (relative)."""


def refine_pulse_width(model, width_s: float, sample_rate_hz: float = 2000.0,
                       window_s: float = RMS_WINDOW_S, span: float = 0.25) -> float:
    """Final 1-D step: the pulse width [s] that maximises the smallest margin of the
    first-pass vertical r.m.s. to :data:`ACCEPTANCE` (seat, lumbar, cervical), searched
    within ±``span`` of ``width_s`` at the shipping sample rate."""
    from scipy.optimize import minimize_scalar

    tg = tuple(t for t in table_5_4_targets() if t.axis == "z" and t.pass_index == 1)

    def worst(w):
        got = evaluate(model, aouad_force(sample_rate_hz, w), tg, window_s)
        return max(abs(a / t.rms_m_s2 - 1) / ACCEPTANCE[t.point] for t, a in got)

    res = minimize_scalar(worst, bounds=(width_s * (1 - span), width_s * (1 + span)),
                          method="bounded", options={"xatol": 1e-5})
    return float(res.x)


def write_calibration(result: CalibrationResult, params: tuple[FitParameter, ...],
                      path: str | Path, window_s: float = RMS_WINDOW_S) -> Path:
    """Write the overlay TOML that :func:`hislo.vibration.models.load_model` applies."""
    from hislo.io import write_text_atomic
    from hislo.vibration.models import data_path, read_toml

    base = read_toml(data_path("cat_793d.toml"))
    axis = {"x": 0, "y": 1, "z": 2}
    updated: dict[str, list] = {}
    names: dict[str, list[str]] = {}
    for p in params:
        for k in p.keys:
            if k.startswith("force."):
                continue
            key, comp = k[:-1].split("[")
            if key not in updated:
                node = base if "." in key else base["model"]
                for part in key.split("."):
                    node = node[part]
                updated[key] = list(node["value"])
            updated[key][axis[comp]] = result.values[p.name]
            names.setdefault(key, []).append(f"{p.name} [{p.lower:g}, {p.upper:g}]")
    lines = ["# Calibration overlay of cat_793d.toml, written by hislo.vibration.calibrate.",
             "# Fitted to Ali (2016) Table 5.4 = Aouad & Frimpong (2013) r.m.s., passes 1-2.",
             "", "[calibration]",
             'target = "Ali (2016) Table 5.4 (Aouad & Frimpong 2013): seat, lumbar, cervical r.m.s. x, y, z, passes 1 and 2"',
             'loading_case = "aouad-point (hislo.impact): 1 MN half-sine of pulse_width_s at each pass first contact (fitted), impact part only (load = dynamic: eq. 1.1 has no weight term); passes 31.28 s apart (default scenario)"',
             f'load = "{LOAD}"',
             f"pulse_width_s = {result.values.get('pulse_width_s', 0.1):.6g}",
             f"rms_window_s = {window_s}",
             'rms_window = "from each pass first contact, unweighted, per axis"',
             'mass_schedule = "pass 1 material at rest in the body during pass 2"',
             'procedure = "least squares on weighted log ratios (calibrate.shipped_targets), from calibrate.AOUAD_START, then a 1-D refinement of pulse_width_s at 2 kHz (calibrate.refine_pulse_width); python -m hislo.vibration.calibrate reruns it"',
             'acceptance = "issue 5: first-pass z within 10 % (seat), 15 % (lumbar, cervical)"', "",
             "[calibration.achieved_m_s2]"]
    for t, a in result.achieved:
        lines.append(f'"{t.point}.{t.axis}.pass{t.pass_index}" = {{ value = {a:.4f}, '
                     f'target = {t.rms_m_s2}, weight = {t.weight} }}')
    lines += ["", "[parameters]"]
    for key, vec in updated.items():
        src = ("calibrated to Ali (2016) Table 5.4 by hislo.vibration.calibrate within bounds: "
               + "; ".join(names[key]))
        val = "[" + ", ".join(f"{v:.6g}" for v in vec) + "]"
        lines.append(f'"{key}" = {{ value = {val}, source = "{src}" }}')
    return write_text_atomic(path, "\n".join(lines) + "\n")


def shipped_targets() -> tuple[Target, ...]:
    """Table 5.4 targets as weighted for the shipped fit: first-pass z 25 (cervical z 75,
    the hardest: the human chain moves m3 about as much as m2), others 1, pass 2 x 0.5."""
    out = []
    for t in table_5_4_targets():
        if t.point == "cervical" and t.axis == "z" and t.pass_index == 1:
            t = Target(t.point, t.axis, t.pass_index, t.rms_m_s2, 3 * t.weight)
        out.append(t)
    return tuple(out)


def finalise(res: CalibrationResult, sample_rate_hz: float = 2000.0) -> CalibrationResult:
    """Refine the pulse width (:func:`refine_pulse_width`) and re-evaluate every target at
    the shipping sample rate."""
    w = refine_pulse_width(res.model, res.values["pulse_width_s"], sample_rate_hz)
    values = {**res.values, "pulse_width_s": w}
    achieved = evaluate(res.model, aouad_force(sample_rate_hz, w),
                        tuple(t for t, _ in res.achieved))
    return CalibrationResult(values, res.model, achieved, res.cost, res.n_evaluations)


def main(out: str | None = None) -> None:  # pragma: no cover - run by hand
    """Refit the shipped set: ``python -m hislo.vibration.calibrate``."""
    from hislo.vibration.models import data_path, load_model

    model = load_model("cat-793d", calibrated=False)
    force = lambda pulse_width_s: aouad_force(1000.0, pulse_width_s)
    res = calibrate(model, force, shipped_targets(), x0=AOUAD_START, max_evaluations=10,
                    progress=lambda n, c: print(f"  evaluation {n}: cost {c:.4f}")
                    if n % 10 == 0 else None)
    res = finalise(res)
    for t, a in res.achieved:
        print(f"{t.point:9s} {t.axis} pass {t.pass_index}: {a:6.3f} m/s² (target {t.rms_m_s2})")
    print(res.values)
    write_calibration(res, AOUAD_PARAMETERS, out or data_path("cat_793d_calibration.toml"))


if __name__ == "__main__":  # pragma: no cover
    import sys

    main(sys.argv[1] if len(sys.argv) > 1 else None)
