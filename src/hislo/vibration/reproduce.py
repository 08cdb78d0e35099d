"""Reproduce the thesis's vibration tables (Ali 2016, Tables 5.4, 5.5, 6.8-6.9; Figs. 6.21-6.22).

All r.m.s. values are *computed* by hislo's calibrated CAT 793D model; the thesis's numbers
appear only in the reference columns (read from the package copy of its tables).

* ``table_5_4_aouad_frimpong_2013_rms.csv`` — Aouad & Frimpong's loading case
  (``aouad-point``: 1 MN, 0.1 s half-sine per pass), seat/lumbar/cervical, passes 1-2.
* ``table_5_5_rms_new_vs_aouad.csv`` — the thesis's eq. 3.32 at H_t = 10 m, pass 1, against
  Aouad & Frimpong (Table 5.4, pass 1).
* ``tables_6_8_6_9_seat_rms.csv`` — seat vertical r.m.s. of pass 1 for each dumping height,
  driven by the chosen impact model (or the DEM's force histories) and the % reduction
  against Aouad & Frimpong's 3.56 m/s².

Conventions (also in the calibration file): r.m.s. over :data:`~hislo.vibration.calibrate.
RMS_WINDOW_S` s from each pass's first contact; the impact (dynamic) part of the load, as
the thesis's force functions have no weight term (a column with the total load is added for
Table 6.8); ISO 2631-1 weighted values a_w (Wd for x, y; Wk for z) in extra columns after
the reference columns.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hislo.io import write_csv_atomic, write_png_atomic
from hislo.vibration.calibrate import (LOAD, RMS_WINDOW_S, aouad_force, pass_rms,
                                       pass_weighted_rms, reference_table)

LOCATIONS = ("cervical", "lumbar", "seat")
AXES = ("x", "y", "z")
T54_COLS = ("x_front_back_m_s2", "y_right_left_m_s2", "z_up_down_m_s2")
AOUAD_SEAT_Z_M_S2 = 3.560
"""Seat vertical r.m.s. of Aouad & Frimpong (2013), pass 1 (Ali 2016 Tables 5.4, 6.9) [m/s²]."""


def _rms_tables(force, model=None, window_s=RMS_WINDOW_S, load=LOAD):
    from hislo.vibration.response import truck_response

    r = truck_response(force, model, LOCATIONS, load=load)
    plain = {p: pass_rms(r, force, p, window_s) for p in LOCATIONS}
    try:
        weighted = {p: pass_weighted_rms(r, force, p, window_s) for p in LOCATIONS}
    except ImportError:  # ISO 2631 module not installed
        weighted = {p: np.full_like(plain[p], np.nan) for p in LOCATIONS}
    return plain, weighted


def table_5_4(out_dir: Path, model=None, sample_rate_hz: float = 2000.0) -> Path:
    """Aouad & Frimpong's case through hislo's model: location, pass, x, y, z r.m.s."""
    force = aouad_force(sample_rate_hz)
    plain, weighted = _rms_tables(force, model)
    ref = {(r["location"], int(r["pass"])): r for r in
           reference_table("table_5_4_aouad_frimpong_2013_rms")}
    cols: dict[str, list] = {"location": [], "pass": [], **{c: [] for c in T54_COLS},
                             "a_wx_Wd_m_s2": [], "a_wy_Wd_m_s2": [], "a_wz_Wk_m_s2": [],
                             **{f"thesis_{c}": [] for c in T54_COLS}}
    for loc in LOCATIONS:
        for p in range(1, len(force.passes) + 1):
            cols["location"].append(loc)
            cols["pass"].append(p)
            for i, c in enumerate(T54_COLS):
                cols[c].append(round(float(plain[loc][p - 1, i]), 3))
                cols[f"thesis_{c}"].append(float(ref[(loc, p)][c]) if (loc, p) in ref else np.nan)
            for i, c in enumerate(("a_wx_Wd_m_s2", "a_wy_Wd_m_s2", "a_wz_Wk_m_s2")):
                cols[c].append(round(float(weighted[loc][p - 1, i]), 3))
    return write_csv_atomic(Path(out_dir) / "table_5_4_aouad_frimpong_2013_rms.csv", cols)


def thesis_scenario(height_m: float):
    """Default scenario (P&H 4100XPC into CAT 793D, thesis plan) at dumping height H_t [m];
    the shovel's reach and the door clearance are not checked (10 m is Aouad's case)."""
    from hislo.scenario import default_scenario

    return default_scenario().with_updates({"plan.dump_height_m": float(height_m),
                                            "plan.check_clearance": False,
                                            "shovel.dump_height_max_m": None})


def table_5_5(out_dir: Path, model=None, impact_model: str = "thesis-triangular",
              sample_rate_hz: float = 2000.0) -> Path:
    """Eq. 3.32 at H_t = 10 m through hislo's model vs Aouad & Frimpong (pass 1)."""
    from hislo.impact import compute_force

    force = compute_force(thesis_scenario(10.0), model=impact_model,
                          sample_rate_hz=sample_rate_hz)
    plain, weighted = _rms_tables(force, model)
    ref = {r["location"]: r for r in reference_table("table_5_4_aouad_frimpong_2013_rms")
           if r["pass"] == "1"}
    thesis_new = {(r["location"], r["axis"]): float(r["new_model_m_s2"])
                  for r in reference_table("table_5_5_rms_new_vs_aouad")}
    cols: dict[str, list] = {"location": [], "axis": [], "new_model_m_s2": [],
                             "aouad_frimpong_2013_m_s2": [], "percent_difference": [],
                             "a_w_m_s2": [], "thesis_new_model_m_s2": []}
    for loc in LOCATIONS:
        for i, ax in enumerate(AXES):
            new = float(plain[loc][0, i])
            old = float(ref[loc][T54_COLS[i]])
            cols["location"].append(loc)
            cols["axis"].append(ax)
            cols["new_model_m_s2"].append(round(new, 3))
            cols["aouad_frimpong_2013_m_s2"].append(old)
            cols["percent_difference"].append(round(abs(new - old) / old * 100, 2))
            cols["a_w_m_s2"].append(round(float(weighted[loc][0, i]), 3))
            cols["thesis_new_model_m_s2"].append(thesis_new.get((loc, ax), np.nan))
    return write_csv_atomic(Path(out_dir) / "table_5_5_rms_new_vs_aouad.csv", cols)


def seat_rms_by_height(heights_m, impact_model="thesis-triangular", force_histories=None,
                       model=None, sample_rate_hz: float = 2000.0) -> dict[str, np.ndarray]:
    """Pass-1 peak load and seat r.m.s. (impact load, total load, ISO Wk) per height."""
    from hislo.impact import compute_force
    from hislo.vibration.response import truck_response

    out = {k: [] for k in ("height_m", "peak_kN", "rms", "rms_total", "a_wz")}
    for h in heights_m:
        force = (force_histories or {}).get(h)
        if force is None:
            force = compute_force(thesis_scenario(h), model=impact_model,
                                  sample_rate_hz=sample_rate_hz)
        p1 = force.passes[0] if force.passes else None
        sel = np.ones(force.time_s.size, bool) if p1 is None else \
            (force.time_s >= p1.start_s) & (force.time_s <= p1.end_s + 1e-9)
        peak = p1.peak_dynamic_N if (p1 and p1.peak_dynamic_N) else \
            float(np.max(force.vertical_dynamic_N[sel]))
        r = truck_response(force, model, ("seat",), load=LOAD)
        rt = truck_response(force, model, ("seat",), load="total")
        out["height_m"].append(float(h))
        out["peak_kN"].append(peak / 1e3)
        out["rms"].append(float(pass_rms(r, force, "seat")[0, 2]))
        out["rms_total"].append(float(pass_rms(rt, force, "seat")[0, 2]))
        try:
            out["a_wz"].append(float(pass_weighted_rms(r, force, "seat")[0, 2]))
        except ImportError:
            out["a_wz"].append(np.nan)
    return {k: np.array(v) for k, v in out.items()}


def tables_6_8_6_9(out_dir: Path, heights_m, impact_model="thesis-triangular",
                   force_histories=None, model=None) -> tuple[Path, dict]:
    """Seat vertical r.m.s. per dumping height and % reduction against 3.56 m/s²."""
    res = seat_rms_by_height(heights_m, impact_model, force_histories, model)
    thesis = {float(r["dumping_distance_Ht_m"]): float(r["seat_vertical_rms_m_s2"])
              for r in reference_table("tables_6_8_6_9_seat_rms")}
    cols = {
        "dumping_distance_Ht_m": [round(h, 3) for h in res["height_m"]],
        "pass1_peak_kN": [round(p, 1) for p in res["peak_kN"]],
        "seat_vertical_rms_m_s2": [round(v, 3) for v in res["rms"]],
        "aouad_frimpong_2013_rms_m_s2": [AOUAD_SEAT_Z_M_S2] * len(res["rms"]),
        "percent_reduction": [round((AOUAD_SEAT_Z_M_S2 - v) / AOUAD_SEAT_Z_M_S2 * 100, 2)
                              for v in res["rms"]],
        "seat_a_wz_Wk_m_s2": [round(v, 3) for v in res["a_wz"]],
        "seat_vertical_rms_total_load_m_s2": [round(v, 3) for v in res["rms_total"]],
        "thesis_seat_vertical_rms_m_s2": [thesis.get(round(h, 2), np.nan)
                                          for h in res["height_m"]],
        "impact_model": [("dem" if force_histories and h in force_histories else impact_model)
                         for h in res["height_m"]],
    }
    path = write_csv_atomic(Path(out_dir) / "tables_6_8_6_9_seat_rms.csv", cols)
    return path, cols


def figures_6_21_6_22(out_dir: Path, cols: dict) -> list[Path]:
    """Seat r.m.s. (Fig. 6.21) and % reduction against Aouad & Frimpong (Fig. 6.22), PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = np.array(cols["dumping_distance_Ht_m"])
    order = np.argsort(h)
    paths = []
    specs = [("fig_6_21_seat_rms.png", "seat_vertical_rms_m_s2",
              "thesis_seat_vertical_rms_m_s2", "seat vertical r.m.s. [m/s²]",
              "Fig. 6.21: operator's seat vertical r.m.s. acceleration, pass 1"),
             ("fig_6_22_seat_rms_reduction.png", "percent_reduction", None,
              "reduction vs Aouad & Frimpong 3.56 m/s² [%]",
              "Fig. 6.22: reduction of seat vertical r.m.s. against Aouad & Frimpong (2013)")]
    thesis_red = {float(r["dumping_distance_Ht_m"]): float(r["percent_reduction"])
                  for r in reference_table("tables_6_8_6_9_seat_rms")}
    for name, col, ref_col, ylabel, title in specs:
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(h[order], np.array(cols[col])[order], "o-", label="hislo (computed)")
        ref = (np.array(cols[ref_col], float) if ref_col else
               np.array([thesis_red.get(round(x, 2), np.nan) for x in h], float))
        ax.plot(h[order], ref[order], "s--", label="Ali (2016), MSC ADAMS")
        ax.set_xlabel("dumping height H_t [m]")
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        paths.append(write_png_atomic(Path(out_dir) / name, fig, dpi=120))
    return paths


def thesis_vibration_tables(out_dir: Path, heights_m: list[float],
                            impact_model: str = "thesis-triangular",
                            force_histories: dict | None = None, model=None) -> list[Path]:
    """Write Tables 5.4, 5.5, 6.8-6.9 (CSV) and Figs. 6.21-6.22 (PNG) into ``out_dir``.

    Parameters
    ----------
    out_dir : Path
    heights_m : list of float
        Dumping heights H_t of Table 6.8 [m].
    impact_model : str
        Impact model for the heights without a given force history.
    force_histories : dict of float to ForceHistory, optional
        Force histories per height (the DEM's, when it ran).
    model : MultibodyModel, optional
        Default: the shipped calibrated CAT 793D.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [table_5_4(out_dir, model), table_5_5(out_dir, model)]
    p68, cols = tables_6_8_6_9(out_dir, heights_m, impact_model, force_histories, model)
    paths.append(p68)
    paths += figures_6_21_6_22(out_dir, cols)
    return paths
