"""The pass sequence: settle in the dipper, open the door, discharge, settle in the body.

Each pass is one ``hislo.dem`` system: the truck body (fixed, parts floor/front/sides/
tail), the dipper shell (fixed) and its door (prescribed rotation about the hinge), the
material already in the body (its state at the end of the previous pass) and the pass's
settled fill placed in the closed dipper. Time axis (thesis section 6.2): t = 0 when the
first load starts to settle in the dipper; pass 1's local time 0 is the end of that
settling; the door starts to open ``door_delay_s`` later; pass k+1's door opens
``plan.swing_time_s`` after pass k's dipper is empty (the shovel swings back, loads and
returns). That swing is not integrated step by step: the bed is at rest and its load is
constant, which the time axis shows as a flat stretch.

Pass k+1 continues the system of pass k: its settled fill is added to the settled bed
(:meth:`hislo.dem.DemSystem.add_particles`), so the bed keeps the tangential spring
histories of its contacts, and the door is closed again and given the next opening
(:meth:`hislo.dem.DemSystem.set_motion`). Where that cannot be done (spheres of the
previous pass left in the dipper or on the door, where the closed door and the new fill
go), a fresh system is built from the bed's state, which drops those histories: the pass
then waits ``bed_relax_s`` before the door opens, and the largest change of the load in
that time (``PassRecord.bed_relaxation_N``) is reported with the reason.

While a pass runs, a :class:`Scanner` reads the particle states every
``analysis_interval_s``: where each particle is (dipper, falling, in the body), its rim
crossing (time and velocity, the discharge history the momentum-flux comparison uses),
its arrival on the body or pile (first scan at which its downward speed has fallen below
half of the largest it reached after leaving the dipper), and how many particles are
moving.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np

from hislo.dem.backends.layout import POSE_C, POSE_OMEGA, POSE_VC
from hislo.dumping.geometry import (DipperGeometry, PartMesh, dipper_mesh, door_angle_rad,
                                    truck_body_mesh)
from hislo.dumping.motion import DipperMotion
from hislo.dumping.settings import DumpSettings
from hislo.dumping.setup import DipperFill, dem_materials, rock_dem_settings
from hislo.errors import InputError, SimulationError
from hislo.units import GRAVITY_M_S2

BODY = "truck"
BED_INERTIA_SPREAD = 0.25
"""How far the inertial load of a granular bed on a swinging body (two-way) may stand
from that of the same mass moving rigidly with the body, m a_z, for the pass to count as
settled: a fraction of m |a_z| added to the ``settled_force_tolerance`` band. The bed is
not rigid; at 7.33 m (full size, seed 1) its inertial load ran 5 % (pass 1) and 18 %
(pass 2) above m a_z while the rock was at rest on the body (docs/cosimulation.md)."""
PARTS = ("floor", "front", "sides", "tail")


@dataclass(frozen=True)
class DumpGeometry:
    """Body and dipper of one dumping height, with the numbers the analysis needs."""

    body: PartMesh
    dipper: DipperGeometry
    dump_height_m: float
    rim_z_m: float
    open_tip_z_m: float
    body_lo_xy_m: np.ndarray
    body_hi_xy_m: np.ndarray
    domain_min_m: tuple
    domain_max_m: tuple
    floor_under_dipper_m: float
    ground_z_m: float
    body_motion: object = None  # a CoupledMotion of the body (two-way coupling), else fixed


def build_geometry(scenario, settings: DumpSettings, fill: DipperFill | None = None,
                   body: PartMesh | None = None) -> DumpGeometry:
    """Body mesh (catalogue or user's), and the dipper at the plan's dumping height H_t."""
    tr, sh = scenario.truck, scenario.shovel
    body = body if body is not None else truck_body_mesh(tr)
    length = tr.body_inside_length_m
    x_d = length / 2 - settings.dipper_x_from_front_fraction * length
    r_hi = settings.scaled_radii_m(scenario.material)[1]
    wall = sh.dipper_height_m
    if fill is not None:
        wall = max(wall, fill.surface_height_m + 2 * r_hi + 0.2)
    th1 = min(sh.door_open_angle_rad, math.pi / 2)
    open_tip = scenario.dump_height_m - sh.door_length_m * settings.geometry_scale * (
        math.sin(th1) - math.sin(sh.door_closed_angle_rad))
    y_d = settings.dipper_y_m
    if y_d is None:
        y_d = aimed_dipper_y_m(scenario, settings, open_tip)
    dip = dipper_mesh(sh, dump_height_m=scenario.dump_height_m, centre_xy_m=(x_d, y_d),
                      wall_height_m=wall, plan_scale=settings.geometry_scale)
    lo, hi = body.bounds_m()
    dlo, dhi = dip.shell.bounds_m()
    half_w = tr.body_inside_width_m / 2
    ground = -tr.floor_height_m  # the ground, B - C below the lowest floor point
    dom_lo = (min(lo[0], dlo[0]) - 200.0, min(lo[1], dlo[1] - sh.door_length_m) - 200.0, ground - 0.5)
    dom_hi = (max(hi[0], dhi[0]) + 200.0, max(hi[1], dhi[1]) + 200.0, dhi[2] + 6.0)  # + hoist
    return DumpGeometry(body, dip, scenario.dump_height_m, tr.body_depth_m, open_tip,
                        np.array([lo[0], max(lo[1], -half_w)]), np.array([hi[0], min(hi[1], half_w)]),
                        dom_lo, dom_hi, floor_under_m(body, x_d, y_d), ground)


def aimed_dipper_y_m(scenario, settings: DumpSettings, open_tip_z_m: float) -> float:
    """Lateral dipper centre that lands the stream on the body's centreline [m].

    The open door chutes the load towards the lip side (−y); the stream leaves the tip
    with a horizontal drift speed u (``settings.stream_drift_m_s``) and falls for
    t_f = √(2 (z_tip − C/2)/g) to the middle of the body depth. The open tip is placed at
    y_tip = 0.3 l_d + u t_f (l_d the dipper length; 0.3 l_d is the spread of the load
    sliding off the door), so that the landed load's centre falls near y = 0; the back of
    the dipper is kept within ``settings.dipper_overhang_m`` of the body side.
    """
    sh, tr, gs = scenario.shovel, scenario.truck, settings.geometry_scale
    ln, ld = sh.dipper_length_m * gs, min(sh.door_length_m * gs, sh.dipper_length_m * gs)
    reach = ld * math.cos(min(sh.door_open_angle_rad, math.pi / 2))
    t_fall = math.sqrt(2.0 * max(open_tip_z_m - 0.5 * tr.body_depth_m, 0.0) / GRAVITY_M_S2)
    y_tip = 0.3 * ln + settings.stream_drift_m_s * t_fall
    y_tip = min(y_tip, tr.body_inside_width_m / 2 + settings.dipper_overhang_m - reach)
    return y_tip + reach - ln / 2


class ScanRow(NamedTuple):
    """One scan of a pass: the time series :meth:`Scanner.series` is made of."""

    time_s: float        # global time of the scan [s]
    arrived_kg: float    # mass arrived in the body [kg]
    at_rest_kg: float    # of it, at rest [kg]
    in_dipper_kg: float  # new load still in the dipper [kg]
    n_moving: int        # spheres moving faster than settled_speed_m_s
    n_at_rest: int
    surface_m: float     # pile surface under the dipper [m]
    spilled_kg: float    # mass fallen onto the ground [kg]


class Scanner:
    """Per-particle bookkeeping of a pass from periodic scans of the particle states."""

    FIELDS = ("rim_t", "rim_vz", "exit_t", "exit_vz", "arrive_t", "arrive_vz", "vmax_down",
              "lift_m")

    def __init__(self, n: int, is_new: np.ndarray, geo: DumpGeometry, masses_kg: np.ndarray,
                 radii_m: np.ndarray, settings: DumpSettings, t_offset_s: float):
        self.geo, self.settings, self.t0 = geo, settings, t_offset_s
        self.m, self.r, self.is_new = masses_kg, radii_m, is_new
        self.prev_z: np.ndarray | None = None
        self.prev_t = 0.0
        self.rim_t = np.full(n, np.nan)
        self.rim_vz = np.full(n, np.nan)
        self.exit_t = np.where(is_new, np.nan, -np.inf)
        self.exit_vz = np.full(n, np.nan)
        self.arrive_t = np.where(is_new, np.nan, -np.inf)
        self.arrive_vz = np.full(n, np.nan)
        self.vmax_down = np.zeros(n)
        self.rows: list[ScanRow] = []
        self.lift_m = 0.0  # hoist of the dipper at the scan: the discharge plane rises with it
        self.r_max = float(np.max(radii_m)) if len(radii_m) else 0.0

    def in_body_plan(self, p) -> np.ndarray:
        lo, hi = self.geo.body_lo_xy_m, self.geo.body_hi_xy_m
        return (p[:, 0] > lo[0]) & (p[:, 0] < hi[0]) & (p[:, 1] > lo[1]) & (p[:, 1] < hi[1])

    def scan(self, t_local: float, p: np.ndarray, v: np.ndarray) -> None:
        """Update crossings, arrivals and the time series from one state."""
        t = t_local + self.t0
        z, vz = p[:, 2], v[:, 2]
        plan = self.in_body_plan(p)
        tip = self.geo.open_tip_z_m + self.lift_m
        if self.prev_z is not None:
            frac = lambda lvl: np.clip((self.prev_z - lvl) / np.maximum(self.prev_z - z, 1e-12), 0, 1)
            dt = t - self.prev_t
            for lvl, t_arr, v_arr in ((self.geo.rim_z_m, self.rim_t, self.rim_vz),
                                      (tip, self.exit_t, self.exit_vz)):
                cross = np.isnan(t_arr) & (self.prev_z > lvl) & (z <= lvl) & plan
                t_arr[cross] = self.prev_t + frac(lvl)[cross] * dt
                if v_arr is not None:
                    v_arr[cross] = vz[cross] + GRAVITY_M_S2 * (1 - frac(lvl)[cross]) * dt
        below = z < tip
        falling = below & np.isnan(self.arrive_t)
        self.vmax_down = np.where(falling, np.maximum(self.vmax_down, -vz), self.vmax_down)
        speed = np.linalg.norm(v, axis=1)
        rest = speed < self.settings.settled_speed_m_s
        # stopped by floor, wall or pile; or found at rest in the body; or held slow
        # (< 0.5 m/s) more than a radius below the door's tip, which a free fall from the
        # tip cannot be (1.7 m/s after 0.15 m): a heap grown up to the door, the load
        # creeping out onto it
        held = (speed < 0.5) & (z < tip - self.r_max)
        arrive = falling & (((self.vmax_down > 1.0) & (-vz < 0.5 * self.vmax_down))
                            | (rest & plan) | (held & plan))
        self.arrive_t[arrive] = t
        self.arrive_vz[arrive] = -self.vmax_down[arrive]
        arrived = ~np.isnan(self.arrive_t) & below & plan & (z > -0.2)
        spilled = z < -0.2
        in_dipper = self.is_new & np.isnan(self.exit_t) & ~below
        surface = self._surface_m(p, arrived)
        self.rows.append(ScanRow(t, float(self.m[arrived].sum()),
                                 float(self.m[arrived & rest].sum()),
                                 float(self.m[in_dipper].sum()), int((~rest).sum()),
                                 int(rest.sum()), surface, float(self.m[spilled].sum())))
        self.prev_z, self.prev_t = z.copy(), t

    def _surface_m(self, p, arrived) -> float:
        """Pile surface under the dipper: 90th percentile of sphere tops there [m]."""
        d = self.geo.dipper
        lo, hi = d.inside_lo_m, d.inside_hi_m
        sel = arrived & (p[:, 0] > lo[0]) & (p[:, 0] < hi[0]) & (p[:, 1] > lo[1]) & (p[:, 1] < hi[1])
        base = self.geo.floor_under_dipper_m
        if sel.sum() < 5:
            return base
        return max(base, float(np.percentile(p[sel, 2] + self.r[sel], 90)))

    def series(self) -> dict[str, np.ndarray]:
        cols = ScanRow._fields
        arr = np.array(self.rows, float).reshape(-1, len(cols))
        return {c: arr[:, i] for i, c in enumerate(cols)}

    def state(self) -> dict[str, np.ndarray]:
        out = {f: getattr(self, f) for f in self.FIELDS}
        out["rows"] = np.array(self.rows, float)
        out["prev"] = np.array([self.prev_t]) if self.prev_z is None else np.r_[self.prev_t, self.prev_z]
        return out

    def restore(self, st: dict) -> None:
        for f in self.FIELDS:
            setattr(self, f, np.array(st[f]))
        self.lift_m = float(self.lift_m)
        self.rows = [ScanRow(*r) for r in np.asarray(st["rows"])]
        prev = np.asarray(st["prev"])
        self.prev_t = float(prev[0])
        self.prev_z = prev[1:].copy() if prev.size > 1 else None


def floor_under_m(body: PartMesh, x_m: float, y_m: float) -> float:
    """Height of the floor under (x, y): mean z of the 3 nearest floor vertices [m]."""
    faces = body.parts.get("floor", np.arange(len(body.faces)))
    v = body.vertices_m[np.unique(body.faces[faces])]
    d = np.hypot(v[:, 0] - x_m, v[:, 1] - y_m)
    return float(v[np.argsort(d)[:3], 2].mean())


@dataclass
class PassRecord:
    """Everything kept of one pass (global times, engine sign: force ON the body)."""

    index: int
    t_offset_s: float
    door_open_s: float
    time_s: np.ndarray
    force_N: dict[str, np.ndarray]
    torque_N_m: np.ndarray
    max_force_magnitude_N: np.ndarray
    scan: dict[str, np.ndarray]
    rim_t: np.ndarray
    rim_vz: np.ndarray
    exit_t: np.ndarray
    exit_vz: np.ndarray
    arrive_t: np.ndarray
    arrive_vz: np.ndarray
    masses_kg: np.ndarray
    is_new: np.ndarray
    final_state: dict[str, np.ndarray]
    settled_s: float | None
    done_s: float | None
    end_s: float
    steps: int
    wall_s: float
    dt_s: float
    bed_relaxation_N: float = 0.0
    meta: dict = field(default_factory=dict)

    def save(self, path: Path) -> None:
        import io

        from hislo.io import write_bytes_atomic

        arrays = {"time_s": self.time_s, "torque_N_m": self.torque_N_m,
                  "max_force_magnitude_N": self.max_force_magnitude_N,
                  "rim_t": self.rim_t, "rim_vz": self.rim_vz, "exit_t": self.exit_t,
                  "exit_vz": self.exit_vz,
                  "arrive_t": self.arrive_t, "arrive_vz": self.arrive_vz,
                  "masses_kg": self.masses_kg, "is_new": self.is_new}
        arrays.update({f"force__{k}": v for k, v in self.force_N.items()})
        arrays.update({f"scan__{k}": v for k, v in self.scan.items()})
        arrays.update({f"final__{k}": v for k, v in self.final_state.items()})
        nan = lambda x: np.nan if x is None else x
        arrays["scalars"] = np.array([self.index, self.t_offset_s, self.door_open_s,
                                      nan(self.settled_s), nan(self.done_s), self.end_s,
                                      self.steps, self.wall_s, self.dt_s, self.bed_relaxation_N,
                                      float(bool(self.meta.get("bed_history_kept", False)))])
        arrays["bed_history_note"] = np.array(str(self.meta.get("bed_history_note", "")))
        arrays["lift_t_s"] = np.asarray(self.meta.get("lift_t_s", [0.0, 1.0]), float)
        arrays["lift_m"] = np.asarray(self.meta.get("lift_m", [0.0, 0.0]), float)
        if "body_offset_z_m" in self.meta:
            arrays["body_offset_z_m"] = np.asarray(self.meta["body_offset_z_m"], float)
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        write_bytes_atomic(path, buf.getvalue())

    @classmethod
    def load(cls, path: Path) -> "PassRecord":
        with np.load(path) as z:
            d = {k: z[k] for k in z.files}
        s = d.pop("scalars")
        pick = lambda pre: {k[len(pre):]: v for k, v in d.items() if k.startswith(pre)}
        opt = lambda x: None if not np.isfinite(x) else float(x)
        return cls(index=int(s[0]), t_offset_s=float(s[1]), door_open_s=float(s[2]),
                   time_s=d["time_s"], force_N=pick("force__"), torque_N_m=d["torque_N_m"],
                   max_force_magnitude_N=d["max_force_magnitude_N"], scan=pick("scan__"),
                   rim_t=d["rim_t"], rim_vz=d["rim_vz"], exit_t=d["exit_t"],
                   exit_vz=d.get("exit_vz", np.full(len(d["exit_t"]), np.nan)),
                   arrive_t=d["arrive_t"], arrive_vz=d["arrive_vz"], masses_kg=d["masses_kg"],
                   is_new=d["is_new"].astype(bool), final_state=pick("final__"),
                   settled_s=opt(s[3]), done_s=opt(s[4]), end_s=float(s[5]), steps=int(s[6]),
                   wall_s=float(s[7]), dt_s=float(s[8]), bed_relaxation_N=float(s[9]),
                   meta={"bed_history_kept": bool(s[10]) if s.size > 10 else False,
                         "bed_history_note": str(d.get("bed_history_note", "")),
                         "lift_t_s": d.get("lift_t_s", np.array([0.0, 1.0])),
                         "lift_m": d.get("lift_m", np.zeros(2)),
                         **({"body_offset_z_m": d["body_offset_z_m"]}
                            if "body_offset_z_m" in d else {})})


ProgressHook = Callable[[dict], None]


def _block_mean(a: np.ndarray, k: int) -> np.ndarray:
    n = (len(a) // k) * k
    if n == 0:
        return a.copy()
    return a[:n].reshape(-1, k, *a.shape[1:]).mean(axis=1)


def _block_max(a: np.ndarray, k: int) -> np.ndarray:
    n = (len(a) // k) * k
    if n == 0:
        return a.copy()
    return a[:n].reshape(-1, k, *a.shape[1:]).max(axis=1)


def build_pass_system(scenario, settings: DumpSettings, geo: DumpGeometry, fill: DipperFill,
                      bed: dict | None, door_open_s: float):
    """A configured and initialised DemSystem for one pass, and its particle bookkeeping."""
    from hislo.dem import DemSystem, Fixed

    mat, sh = scenario.material, scenario.shovel
    sim = DemSystem(rock_dem_settings(scenario, settings, geo.domain_min_m, geo.domain_max_m,
                                      record_every=1, rolling=settings.rolling_friction > 0))
    rock, steel = dem_materials(mat, settings.rolling_friction)
    sim.add_material(rock)
    sim.add_material(steel)
    new_p = fill.positions_m + geo.dipper.door_tip_closed_m
    if bed is not None:
        sim.add_particles(np.vstack([bed["positions_m"], new_p]),
                          np.concatenate([bed["radii_m"], fill.radii_m]), material="rock",
                          velocities_m_s=np.vstack([bed["velocities_m_s"], np.zeros_like(new_p)]),
                          angular_velocities_rad_s=np.vstack(
                              [bed["angular_velocities_rad_s"], np.zeros_like(new_p)]))
        is_new = np.r_[np.zeros(len(bed["radii_m"]), bool), np.ones(fill.n, bool)]
    else:
        sim.add_particles(new_p, fill.radii_m, material="rock")
        is_new = np.ones(fill.n, bool)
    body = geo.body
    sim.add_mesh(BODY, body.vertices_m, body.faces, material="steel",
                 parts={k: v for k, v in body.parts.items()},
                 motion=geo.body_motion if geo.body_motion is not None else Fixed(),
                 torque_reference_m=(0.0, 0.0, 0.0))
    sim.add_plane("ground", point_m=(0.0, 0.0, geo.ground_z_m), normal=(0.0, 0.0, 1.0),
                  material="rock")  # the pit floor: spilled rock comes to rest on it
    sim.add_mesh("dipper", geo.dipper.shell.vertices_m, geo.dipper.shell.faces,
                 material="steel", motion=shell_motion(geo))  # moving: it can be hoisted
    sim.add_mesh("door", geo.dipper.door.vertices_m, geo.dipper.door.faces, material="steel",
                 motion=door_motion(sh, settings, geo, door_open_s, 0.0))
    sim.initialise()
    return sim, is_new


def door_motion(shovel, settings: DumpSettings, geo: DumpGeometry, door_open_s: float,
                pass_start_s: float, lift_table=None) -> "DipperMotion":
    """The door's rotation about the hinge for one pass: closed until ``door_open_s``
    after ``pass_start_s`` (system time [s]), then ``settings.door_law``; hoisted with the
    dipper by ``lift_table``."""
    t_tab = np.linspace(0.0, settings.pass_max_s + door_open_s + 1.0, 2001)
    ang = door_angle_rad(shovel, t_tab - door_open_s, law=settings.door_law) \
        - shovel.door_closed_angle_rad
    return DipperMotion(geo.dipper.hinge_point_m, geo.dipper.hinge_axis, (t_tab, ang),
                        pass_start_s, lift_table)


def shell_motion(geo: DumpGeometry, lift_table=None) -> "DipperMotion":
    """The dipper shell: no rotation, hoisted by ``lift_table``."""
    return DipperMotion(geo.dipper.hinge_point_m, geo.dipper.hinge_axis, None, 0.0, lift_table)


def continuation_blocked(sim, geo: DumpGeometry, new_positions_m, new_radii_m) -> str:
    """Why the next load cannot be added to ``sim`` ('' when it can): spheres left in the
    closed dipper (above its closed door), where the next load goes."""
    from scipy.spatial import cKDTree

    p, r = np.asarray(sim.positions_m), np.asarray(sim.radii_m)
    d = geo.dipper
    pad = float(r.max()) + 0.05
    z_door = min(float(d.door_tip_closed_m[2]), float(d.hinge_point_m[2]))
    door_len = float(np.linalg.norm(d.hinge_point_m[1:] - d.door_tip_closed_m[1:]))
    lo = np.array([d.inside_lo_m[0] - pad, d.hinge_point_m[1] - door_len - pad, z_door - pad])
    hi = np.array([d.inside_hi_m[0] + pad, d.inside_hi_m[1] + pad, d.inside_hi_m[2] + pad])
    near = np.all((p > lo) & (p < hi), axis=1)
    if near.any():
        return (f"{int(near.sum())} spheres of the previous pass are still in the dipper, "
                "where the closed door and the next load go")
    dist, _ = cKDTree(p).query(new_positions_m, k=1)
    if np.any(dist < np.asarray(new_radii_m) + float(r.max())):
        return "spheres of the previous pass lie where the next load is placed"
    return ""


def _check_previous_pass_left(settings: DumpSettings, bed: dict, new_positions_m,
                              new_radii_m, index: int) -> None:
    """InputError naming ``pass_max_s`` when spheres of the previous pass lie where pass
    ``index``'s load is placed (the previous pass ended, ``pass_max_s`` after its door
    opened, before its rock had left the dipper), instead of the engine's overlap guard
    at the start of the pass (a sphere overlapping one of its 4 nearest new spheres)."""
    from scipy.spatial import cKDTree

    p, r = np.asarray(bed["positions_m"]), np.asarray(bed["radii_m"])
    if not len(p):
        return
    new_r = np.asarray(new_radii_m)
    k = min(4, len(new_r))
    dist, j = cKDTree(new_positions_m).query(p, k=k)
    dist, j = dist.reshape(len(p), k), j.reshape(len(p), k)
    left = np.any(dist < r[:, None] + new_r[j], axis=1)
    if left.any():
        what = f"{int(left.sum())} spheres"
        raise InputError("DumpSettings.pass_max_s (--pass-max-s)", settings.pass_max_s,
                         "a time [s] long enough for each pass's rock to leave the "
                         "dipper before the next pass is loaded into it",
                         hint=f"pass {index - 1} ended {settings.pass_max_s:g} s after its "
                              f"door opened with {what} of the rock still in the dipper, "
                              f"where pass {index}'s load goes; give a longer pass_max_s "
                              "(default 20 s)")


def _continue_system(sim, scenario, settings: DumpSettings, geo: DumpGeometry,
                     fill: DipperFill, door_open_s: float):
    """Add the next settled load to the settled bed of ``sim`` and reset the door."""
    new_p = fill.positions_m + geo.dipper.door_tip_closed_m
    n_old = sim.n_particles
    t0 = float(sim.time_s)
    sim.set_motion("dipper", shell_motion(geo))  # back at the dumping height, closed
    sim.set_motion("door", door_motion(scenario.shovel, settings, geo, door_open_s, t0))
    sim.add_particles(new_p, fill.radii_m, material="rock")
    return np.r_[np.zeros(n_old, bool), np.ones(fill.n, bool)], t0


class _Hoist:
    """The operator's hoist while dumping (``DumpSettings.hoist = "pile"``).

    At every scan after the door starts to open and until the dipper is empty, the crest
    of the load under the door's footprint (highest sphere top, spheres at rest below the
    discharge plane) is compared with the open door's tip: when the tip is less than
    ``settings.hoist_clearance_m`` (default ``shovel.clearance_margin_m``) above it, the
    dipper (shell and door) is hoisted towards
    that clearance at no more than ``settings.hoist_speed_m_s`` — the rule of the
    clearance check (``hislo.scenario.clearance``) applied to the pile instead of the
    empty body's rim. It never lowers the dipper during a pass.
    """

    def __init__(self, scenario, settings, geo, sim, is_new, lift, door_open_s, t_sim0):
        self.on = settings.hoist == "pile"
        self.settings, self.geo, self.sh = settings, geo, scenario.shovel
        self.is_new, self.lift, self.door_open, self.t0 = is_new, lift, door_open_s, t_sim0
        self.r = np.asarray(sim.radii_m)
        d = geo.dipper
        door_len = float(np.linalg.norm(d.hinge_point_m[1:] - d.door_tip_closed_m[1:]))
        self.lo = np.array([d.inside_lo_m[0], d.hinge_point_m[1] - door_len])
        self.hi = np.array([d.inside_hi_m[0], d.hinge_point_m[1]])
        self.margin = float(scenario.shovel.clearance_margin_m if settings.hoist_clearance_m
                            is None else settings.hoist_clearance_m)

    def lift_at(self, t_sys: float) -> float:
        return float(np.interp(t_sys, self.lift["t"], self.lift["z"]))

    def update(self, sim, p, v, scanner, empty: bool) -> None:
        t = float(sim.time_s)
        if not self.on or empty or t - self.t0 < self.door_open:
            return
        z_now = self.lift_at(t)
        tip = self.geo.open_tip_z_m + z_now
        foot = (p[:, 0] > self.lo[0]) & (p[:, 0] < self.hi[0]) & (p[:, 1] > self.lo[1]) & \
            (p[:, 1] < self.hi[1])
        slow = np.linalg.norm(v, axis=1) < 0.5
        pile = foot & slow & (p[:, 2] < tip) & ~(self.is_new & np.isnan(scanner.exit_t))
        if not pile.any():
            return
        crest = float(np.max(p[pile, 2] + self.r[pile]))
        need = crest + self.margin - self.geo.open_tip_z_m
        if need <= z_now + 1e-3:
            return
        dt = self.settings.analysis_interval_s
        z_next = min(need, z_now + self.settings.hoist_speed_m_s * dt)
        if t > self.lift["t"][-1]:
            self.lift["t"].append(t)
            self.lift["z"].append(z_now)
        self.lift["t"].append(t + dt)
        self.lift["z"].append(z_next)
        table = (np.array(self.lift["t"]), np.array(self.lift["z"]))
        sim.set_motion("dipper", shell_motion(self.geo, table))
        sim.set_motion("door", door_motion(self.sh, self.settings, self.geo, self.door_open,
                                           self.t0, table))


def _rebound_hint(scenario, sim) -> str:
    """The restitution the rock's damping ratio gives under the run's no_tension setting,
    and the damping ratios of e = 0.3 and 0.5 (docs/dem.md "Restitution")."""
    from hislo.dem import damping_ratio_from_restitution, restitution_from_damping_ratio

    nt = sim.settings.no_tension
    zeta = scenario.material.damping_ratio
    lo, hi = (damping_ratio_from_restitution(e, no_tension=nt) for e in (0.5, 0.3))
    return (f"With material.damping_ratio = {zeta:g} the rock rebounds with restitution "
            f"{restitution_from_damping_ratio(zeta, no_tension=nt):.2f}; a value giving "
            f"0.3-0.5 ({hi:.2f}-{lo:.2f}) keeps it in,")


@dataclass(frozen=True)
class PassFiles:
    """The files of pass ``k`` in a run's work folder: their names are made only here."""

    checkpoint: Path  # engine state, written every checkpoint_interval_s
    scan: Path        # scanner and control state beside that checkpoint
    end: Path         # the system at the end of the pass (the next pass continues it)
    done: Path        # the PassRecord of the finished pass

    @classmethod
    def of(cls, work_dir: Path, k: int) -> "PassFiles":
        work_dir = Path(work_dir)
        return cls(work_dir / f"pass{k}.ckpt.npz", work_dir / f"pass{k}.scan.npz",
                   work_dir / f"pass{k}.end.ckpt.npz", work_dir / f"pass{k}.done.npz")


@dataclass
class _PassStart:
    """The system a pass starts from: resumed, continued from the previous pass, or new."""

    sim: object
    is_new: np.ndarray
    t_sim0: float      # system time of the pass start [s]
    door_open: float   # door opening, pass-local time [s]
    kept: bool         # the bed keeps its contact histories (continued system)
    blocked: str       # why the previous system could not be continued ("" if it was)
    saved: dict        # scanner and control state of a resumed pass ({} otherwise)

    @property
    def resumed(self) -> bool:
        return bool(self.saved)


def _start_pass(scenario, settings: DumpSettings, geo: DumpGeometry, fill: DipperFill,
                bed: dict | None, files: PassFiles | None, previous,
                index: int = 0) -> _PassStart:
    """Resume from the pass's checkpoint, continue ``previous``, or build a new system."""
    from hislo.dem import DemSystem

    if files is not None and files.checkpoint.is_file() and files.scan.is_file():
        sim = DemSystem.load_checkpoint(files.checkpoint)
        with np.load(files.scan) as z:
            st = {k: z[k] for k in z.files}
        is_new = st.pop("is_new").astype(bool)
        t_sim0, door_open, kept = (float(x) for x in st.pop("pass"))
        blocked = str(st.pop("blocked", ""))
        return _PassStart(sim, is_new, t_sim0, door_open, bool(kept), blocked, st)
    new_p = fill.positions_m + geo.dipper.door_tip_closed_m
    blocked = continuation_blocked(previous, geo, new_p, fill.radii_m) \
        if previous is not None else ""
    kept = previous is not None and not blocked
    if bed is not None and not kept:
        _check_previous_pass_left(settings, bed, new_p, fill.radii_m, index)
    door_open = settings.door_delay_s + (settings.bed_relax_s
                                         if bed is not None and not kept else 0.0)
    if kept:
        is_new, t_sim0 = _continue_system(previous, scenario, settings, geo, fill, door_open)
        return _PassStart(previous, is_new, t_sim0, door_open, kept, blocked, {})
    sim, is_new = build_pass_system(scenario, settings, geo, fill, bed, door_open)
    return _PassStart(sim, is_new, 0.0, door_open, kept, blocked, {})


def _control_state(start: _PassStart, step0: int) -> dict:
    """The pass's control state (settled/done times, hoist table, snapshots taken),
    restored from a resumed pass's saved state."""
    st = start.saved
    state = {"hold_from": None, "settled": None, "done": None, "count": 0,
             "t_wall": _time.time(),
             "pass": np.array([start.t_sim0, start.door_open, float(start.kept)]),
             "step0": step0, "blocked": start.blocked}
    if "ctl" in st:
        c = st["ctl"]
        state.update(hold_from=None if not np.isfinite(c[0]) else float(c[0]),
                     settled=None if not np.isfinite(c[1]) else float(c[1]),
                     done=None if not np.isfinite(c[2]) else float(c[2]))
    state["lift"] = ({"t": list(st["lift"][0]), "z": list(st["lift"][1])} if "lift" in st
                     else {"t": [start.t_sim0 - 1.0, start.t_sim0], "z": [0.0, 0.0]})
    state["taken"] = set(st["snaps"].tolist()) if "snaps" in st else set()
    return state


class _PassMonitor:
    """What happens at every scan of a pass: the scanner, the hoist, the key-instant
    snapshots, the settled test, checkpoints and progress (the callback of ``advance``)."""

    def __init__(self, scenario, settings: DumpSettings, start: _PassStart, scanner: Scanner,
                 hoist, state: dict, files: PassFiles | None, index: int, t_end: float,
                 progress: ProgressHook | None, snapshot):
        self.sh, self.settings, self.start = scenario.shovel, settings, start
        self.scanner, self.hoist, self.state, self.files = scanner, hoist, state, files
        self.index, self.t_end, self.progress, self.snapshot = index, t_end, progress, snapshot
        self.masses = np.asarray(start.sim.masses_kg)
        self.new_mass = float(self.masses[start.is_new].sum())
        self.ck_every = max(1, int(round(settings.checkpoint_interval_s
                                         / settings.analysis_interval_s)))

    def local(self, s) -> float:
        """Time since the pass start [s]."""
        return float(s.time_s) - self.start.t_sim0

    def snap(self, name: str, s, t_glob: float) -> None:
        taken = self.state["taken"]
        if self.snapshot is not None and name not in taken:
            taken.add(name)
            rot = float(door_angle_rad(self.sh, self.local(s) - self.start.door_open,
                                       law=self.settings.door_law)
                        - self.sh.door_closed_angle_rad)
            self.snapshot(name, s, t_glob, rot)

    def __call__(self, s) -> bool:
        state, door_open = self.state, self.start.door_open
        p, v = np.asarray(s.positions_m), np.asarray(s.velocities_m_s)
        tl = self.local(s)
        self.scanner.lift_m = self.hoist.lift_at(float(s.time_s))
        self.scanner.scan(tl, p, v)
        self.hoist.update(s, p, v, self.scanner, state["done"] is not None)
        row = self.scanner.rows[-1]
        self._key_instants(s, tl, row)
        fz = -float(s.current_wall_forces_N()[BODY][2])
        self._settled_test(p, self._relative(s, p, v), fz, row)
        state["count"] += 1
        if self.files is not None and state["count"] % self.ck_every == 0:
            _save_checkpoint(s, self.files.checkpoint, self.files.scan, self.scanner,
                             self.start.is_new, state)
        if self.progress is not None:
            self.progress({"pass": self.index, "t_s": row.time_s, "t_local_s": tl,
                           "t_end_local_s": self.t_end, "n_moving": row.n_moving,
                           "n_at_rest": row.n_at_rest, "in_dipper_kg": row.in_dipper_kg,
                           "in_body_kg": row.arrived_kg, "force_kN": fz / 1e3})
        return state["settled"] is None

    def _key_instants(self, s, tl: float, row: ScanRow) -> None:
        door_open, t_glob = self.start.door_open, row.time_s
        if tl >= door_open + 0.5 * self.sh.door_opening_time_s:
            self.snap("door_half_open", s, t_glob)
        if np.any(np.isfinite(self.scanner.arrive_t[self.start.is_new])):
            self.snap("first_arrival", s, t_glob)
        if tl > door_open and row.in_dipper_kg <= 0.5 * self.new_mass:
            self.snap("half_discharged", s, t_glob)
        if self.state["done"] is None and row.in_dipper_kg <= 1e-9 and tl > door_open:
            self.state["done"] = t_glob
            self.snap("dipper_empty", s, t_glob)

    def _relative(self, s, p, v) -> tuple[np.ndarray, float]:
        """The spheres' velocities relative to the body and the body's vertical
        acceleration at the arrived rock's centroid [m/s, m/s²]: ``v`` and 0 for a fixed
        body. A coupled body (two-way) may still swing on its suspension when the rock
        has come to rest on it: at rest means at rest relative to the body's rigid
        motion v_c + ω × (x − c), and the body then carries the rock's weight and its
        inertia, m (g + a_z); a_z from the body's path over the next DEM step."""
        if self.settings.coupling != "two-way":
            return v, 0.0
        dt = float(s.settings.dt_s)
        t = float(s.time_s)
        rows = np.asarray(s.mesh_motion(BODY).poses(np.array([t, t + dt])), float)
        om, c, vc = (rows[:, k:k + 3] for k in (POSE_OMEGA, POSE_C, POSE_VC))
        rel = v - vc[0] - np.cross(om[0], p - c[0])
        on = self.masses * (p[:, 2] > -0.2) * self.scanner.in_body_plan(p)
        x = (on[:, None] * p).sum(axis=0) / on.sum() if on.sum() > 0 else c[0]
        vz = vc[:, 2] + np.cross(om, x - c)[:, 2]
        return rel, float((vz[1] - vz[0]) / dt)

    def _settled_test(self, p, rel: tuple[np.ndarray, float], fz: float,
                      row: ScanRow) -> None:
        """Settled: dipper empty, most spheres slow (relative to the body: ``rel`` is
        :meth:`_relative`), the body carrying the arrived rock's weight (and, two-way,
        its inertia m a_z, within the band widened by :data:`BED_INERTIA_SPREAD` of it),
        all but the spilled rock arrived, for ``settled_hold_s``."""
        settings, state = self.settings, self.state
        v, a_z = rel
        kept_p = p[:, 2] > -0.2  # spheres spilled onto the ground do not hold up "settled"
        slow = np.linalg.norm(v[kept_p], axis=1) < settings.settled_speed_m_s
        calm = np.count_nonzero(slow) >= settings.settled_fraction * np.count_nonzero(kept_p)
        w_body = GRAVITY_M_S2 * row.arrived_kg
        inertia = a_z * row.arrived_kg
        band = settings.settled_force_tolerance * max(w_body, 1.0) + \
            BED_INERTIA_SPREAD * abs(inertia)
        near = abs(fz - w_body - inertia) <= band
        ok = state["done"] is not None and calm and near and \
            row.arrived_kg > 0.98 * (self.masses.sum() - row.spilled_kg)
        if ok:
            state["hold_from"] = state["hold_from"] or row.time_s
            if row.time_s - state["hold_from"] >= settings.settled_hold_s:
                state["settled"] = state["hold_from"]
        else:
            state["hold_from"] = None


def _advance(sim, monitor: _PassMonitor, scenario, index: int, scan_every: int) -> None:
    """Run the pass to its end or to the settled state, naming a lost particle."""
    if monitor.local(sim) >= monitor.t_end or monitor.state["settled"] is not None:
        return
    if not monitor.start.resumed:
        monitor(sim)
    try:
        sim.advance(duration_s=monitor.t_end - monitor.local(sim), callback=monitor,
                    callback_every=scan_every)
    except SimulationError as exc:
        if "left the domain" not in str(exc):
            raise
        raise SimulationError(
            f"pass {index}: a particle was lost (it left the domain, which reaches 200 m "
            f"beyond the body and down to the ground): {exc} {_rebound_hint(scenario, sim)}"
            " or move the dipper over the middle of the body "
            "(DumpSettings.dipper_x_from_front_fraction, dipper_y_m)") from None


def run_pass(scenario, settings: DumpSettings, geo: DumpGeometry, fill: DipperFill,
             bed: dict | None, index: int, t_offset_s: float, work_dir: Path | None = None,
             progress: ProgressHook | None = None, snapshot=None, previous=None):
    """Simulate one pass from the settled fill to the load at rest in the body.

    ``previous`` is the system at the end of the previous pass: the new load is added to
    it (the bed keeps its contact histories) unless :func:`continuation_blocked` says
    why not; then a fresh system is built from ``bed`` (the previous pass's final state).
    Stops when the dipper is empty and the settled condition of ``settings`` has held for
    ``settled_hold_s``, or at ``pass_max_s`` after the door opened. Checkpoints every
    ``checkpoint_interval_s`` in ``work_dir`` (:class:`PassFiles`), resumes from them, and
    leaves the final system in ``PassFiles.end`` for the next pass.
    ``snapshot(name, sim, t_global_s, door_rotation_rad)`` is called at the key instants
    ``door_half_open``, ``first_arrival``, ``half_discharged``, ``dipper_empty`` and
    ``end`` (VTK files and side views).

    Returns
    -------
    (PassRecord, DemSystem)
    """
    files = PassFiles.of(work_dir, index) if work_dir is not None else None
    start = _start_pass(scenario, settings, geo, fill, bed, files, previous, index)
    sim, st = start.sim, start.saved
    step0 = int(st.pop("step0")[0]) if start.resumed else int(sim.step)
    masses = np.asarray(sim.masses_kg)
    scanner = Scanner(len(masses), start.is_new, geo, masses, np.asarray(sim.radii_m), settings,
                      t_offset_s)
    if start.resumed:
        scanner.restore(st)
    dt = sim.settings.dt_s
    scan_every = max(1, int(round(settings.analysis_interval_s / dt)))
    t_end = start.door_open + settings.pass_max_s
    state = _control_state(start, step0)
    hoist = _Hoist(scenario, settings, geo, sim, start.is_new, state["lift"], start.door_open,
                   start.t_sim0)
    monitor = _PassMonitor(scenario, settings, start, scanner, hoist, state, files, index,
                           t_end, progress, snapshot)
    t0_wall = _time.time()
    _advance(sim, monitor, scenario, index, scan_every)
    wall = _time.time() - t0_wall
    monitor.snap("end", sim, monitor.local(sim) + t_offset_s)
    rec = _collect(sim, scanner, index, t_offset_s, start.door_open, state, masses,
                   start.is_new, settings, dt, wall, start.t_sim0, step0)
    lift = state["lift"]
    rec.meta.update(bed_history_kept=start.kept, bed_history_note=start.blocked,
                    lift_t_s=np.asarray(lift["t"]) - start.t_sim0 + t_offset_s,
                    lift_m=np.asarray(lift["z"]))
    if files is not None:
        try:
            sim.save_checkpoint(files.end)
        except (ImportError, NotImplementedError):
            pass
    return rec, sim


def _save_checkpoint(sim, ckpt: Path, scan_ckpt: Path, scanner: Scanner, is_new, state) -> None:
    import io

    from hislo.io import write_bytes_atomic

    try:
        sim.save_checkpoint(ckpt)
    except (ImportError, NotImplementedError):  # engine without checkpoints: run on
        return
    st = scanner.state()
    nan = lambda x: np.nan if x is None else x
    st["ctl"] = np.array([nan(state["hold_from"]), nan(state["settled"]), nan(state["done"])])
    st["is_new"] = is_new
    st["pass"] = state["pass"]
    st["step0"] = np.array([state["step0"]])
    st["blocked"] = np.array(state["blocked"])
    st["lift"] = np.array([state["lift"]["t"], state["lift"]["z"]], float)
    st["snaps"] = np.array(sorted(state.get("taken", ())), dtype="U32")
    buf = io.BytesIO()
    np.savez(buf, **st)
    write_bytes_atomic(scan_ckpt, buf.getvalue())


def _collect(sim, scanner: Scanner, index, t_offset, door_open, state, masses, is_new,
             settings: DumpSettings, dt, wall, t_sim0: float = 0.0, step0: int = 0) -> PassRecord:
    k = max(1, int(round(settings.record_interval_s / dt)))
    rec = sim.tracker(BODY)
    mine = np.asarray(rec.time_s) > t_sim0 - 0.5 * dt  # this pass's samples only
    t = _block_mean(np.asarray(rec.time_s)[mine] - t_sim0, k) + t_offset
    forces = {"body": _block_mean(np.asarray(rec.force_N)[mine], k)}
    for part in PARTS:
        if f"{BODY}/{part}" in sim.tracker_names():
            forces[part] = _block_mean(np.asarray(sim.tracker(BODY, part=part).force_N)[mine], k)
    torque = _block_mean(np.asarray(rec.torque_N_m)[mine], k)
    fmax = _block_max(np.asarray(rec.max_force_magnitude_N)[mine], k)
    final = {"positions_m": np.asarray(sim.positions_m), "velocities_m_s": np.asarray(sim.velocities_m_s),
             "angular_velocities_rad_s": np.asarray(sim.angular_velocities_rad_s),
             "radii_m": np.asarray(sim.radii_m)}
    meta = {}
    if settings.coupling == "two-way":  # the swinging body's heave, for the static load
        meta["body_offset_z_m"] = _block_mean(np.asarray(rec.offset_m)[mine, 2], k)
    relax = 0.0
    sel = ((t - t_offset) < door_open) & ((t - t_offset) > 0.01)
    if sel.sum() > 20 and index > 1:  # largest departure from the load at the door opening
        fz = -forces["body"][sel, 2]
        relax = float(np.max(np.abs(fz - fz[-20:].mean())))
    return PassRecord(index=index, t_offset_s=t_offset, door_open_s=door_open + t_offset,
                      time_s=t, force_N=forces, torque_N_m=torque, max_force_magnitude_N=fmax,
                      scan=scanner.series(), rim_t=scanner.rim_t, rim_vz=scanner.rim_vz,
                      exit_t=scanner.exit_t, exit_vz=scanner.exit_vz,
                      arrive_t=scanner.arrive_t, arrive_vz=scanner.arrive_vz,
                      masses_kg=masses, is_new=is_new, final_state=final,
                      settled_s=state["settled"], done_s=state["done"],
                      end_s=float(sim.time_s) - t_sim0 + t_offset, steps=int(sim.step) - step0,
                      wall_s=wall, dt_s=dt, bed_relaxation_N=relax, meta=meta)
