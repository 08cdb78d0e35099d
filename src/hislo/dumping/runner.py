"""Run a dumping scenario end to end: fill, passes, analysis, files; resumable.

Output directory layout (``out_dir``)::

    force_history.csv     time_s, static/dynamic/total x,y,z [N], per-part z loads [N]
    passes.csv            per pass: first contact, peak, settle times [s], forces [kN]
    discharge.csv         per particle: pass, mass, rim crossing, arrival (times, speeds)
    summary.json          fill porosity, particle counts, time step, wall-clock, inputs
    force_history.png     the load on the body against time (like thesis Figs. 6.11-6.17)
    views/*.png           side views at the key instants; vtk/*.vtu ParaView snapshots
    work/                 fill cache, checkpoints and finished passes (resume from here)
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from hislo.dumping.analysis import PassFigures, force_history, pass_figures
from hislo.dumping.geometry import PartMesh, plot_side_view
from hislo.dumping.passes import (BODY, PARTS, DumpGeometry, PassFiles, PassRecord, build_geometry,
                                  run_pass)
from hislo.dumping.settings import DumpSettings
from hislo.dumping.setup import (DipperFill, check_scaling, settle_fill_in_dipper,
                                 time_step_s)
from hislo.errors import InputError
from hislo.provenance import Provenance, input_hash
from hislo.signals import ForceHistory, Response


@dataclass
class DumpResult:
    """Outcome of :func:`run_dumping`."""

    history: ForceHistory
    figures: list[PassFigures]
    records: list[PassRecord]
    fill: DipperFill
    geometry: DumpGeometry
    wall_s: float
    out_dir: Path | None
    files: list[Path]
    response: Response | None = None  # two-way: the truck's response recorded in the run
    resting_load: object = None  # two-way: the rock at rest on the body at the end (RestingLoad)


def fill_cache_key(scenario, settings: DumpSettings) -> str:
    """Hash of everything the settled fill depends on (not the dumping height)."""
    fields = ("dt_s", "dt_fraction_of_contact_period", "seed", "mass_scale", "radius_scale",
              "geometry_scale", "fill_porosity", "fill_settle_max_s", "fill_local_damping",
              "backend", "fill_method", "fill_friction_settle_s", "rolling_friction",
              "fill_pack_local_damping")
    picked = {k: getattr(settings, k) for k in fields}
    if settings.device != "cpu":  # (only then: the keys of fills made before the field)
        picked["device"] = settings.device
    return input_hash({"shovel": scenario.shovel.model_dump(mode="json"),
                       "material": scenario.material.model_dump(mode="json"),
                       "settings": picked})


def get_fill(scenario, settings: DumpSettings, cache_dir: Path | None,
             progress=None) -> DipperFill:
    """The settled fill, from ``cache_dir`` when already computed for these inputs;
    ``progress(t_s, t_max_s, kinetic_energy_J)`` is called as it settles."""
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / f"fill_{fill_cache_key(scenario, settings)}.npz"
        if path.is_file():
            return DipperFill.load(path)
    fill = settle_fill_in_dipper(scenario, settings, progress=progress)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        fill.save(path)
    return fill


def _check_run_key(work: Path, scenario, settings: DumpSettings, body) -> None:
    """Refuse to resume from a work folder written for other inputs."""
    from hislo.errors import InputError

    skip = {"checkpoint_interval_s", "vtk_interval_s", "write_vtk", "write_pngs", "n_threads"}
    key = input_hash({"scenario": scenario.model_dump(mode="json"),
                      "settings": {k: v for k, v in settings.model_dump(mode="json").items()
                                   if k not in skip},
                      "body": None if body is None else [body.vertices_m.tolist(),
                                                         body.faces.tolist()]})
    path = work / "run_key.txt"
    if path.is_file() and path.read_text().strip() != key:
        raise InputError("out", str(work.parent), "a new folder, or the folder of a run with the "
                         "same scenario and settings", "its work/ folder holds checkpoints of "
                         "another run: choose another --out to keep them, or give --fresh to "
                         "delete them and start over")
    if not path.is_file():
        from hislo.io import write_text_atomic

        write_text_atomic(path, key + "\n")


class LiveProgress:
    """Rich progress line: simulated time, particles falling / at rest, load, ETA."""

    def __init__(self, enabled: bool, n_passes: int, pass_max_s: float):
        self.enabled = enabled
        self.n_passes = n_passes
        self.t_wall0 = _time.time()
        self.sim_done = 0.0
        self.budget = n_passes * pass_max_s
        self.done0 = None  # simulated time [s] at the first pass update
        self.prog = None
        if enabled:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self.prog = Progress(TextColumn("{task.description}"), BarColumn(),
                                 TimeElapsedColumn(), TextColumn("{task.fields[eta]}"),
                                 transient=False)
            self.task = self.prog.add_task("starting", total=self.budget, eta="")
            self.prog.start()

    def phase(self, words: str) -> None:
        """What runs before the passes (the engine's compilation, the fill), in words."""
        if self.prog:
            self.prog.update(self.task, description=words, eta="")

    def say(self, line: str) -> None:
        """A line printed above the progress line (kept on the terminal)."""
        if self.prog:
            self.prog.console.print(line)

    def warm_up(self, settings: DumpSettings) -> None:
        """Compile (first run on this machine) or load the DEM engine before the fill
        settles, saying so: hislo.dem.warmup."""
        if not self.prog:
            return
        from hislo.dem.warmup import engine_is_cached, warm_up_engine

        if settings.backend == "numba" and engine_is_cached("numba") is False:
            self.phase("compiling the DEM engine (first run on this machine only, "
                       "about 2 min)")
        else:
            self.phase(f"loading the DEM engine ({settings.backend} backend, {settings.device})")
        took = warm_up_engine(settings)
        if took > 10.0:
            self.say(f"compiled the DEM engine in {took / 60:.1f} min (kept in the cache: "
                     "later runs on this machine start at once)")

    def fill_hook(self):
        """The progress hook of the dipper fill's settling (None without a display)."""
        if not self.prog:
            return None

        def hook(t_s: float, t_max_s: float, ke_J: float) -> None:
            self.phase(f"settling the load in the closed dipper: {t_s:4.1f} s simulated "
                       f"(stage ends by {t_max_s:.1f} s), kinetic energy {ke_J:9.3g} J")
        return hook

    def __call__(self, info: dict) -> None:
        if not self.prog:
            return
        done = (info["pass"] - 1) * (self.budget / self.n_passes) + info["t_local_s"]
        if self.done0 is None:  # the rate of the passes, not of the set-up before them
            self.done0, self.t_wall0 = done, _time.time()
        rate = max(_time.time() - self.t_wall0, 1e-9) / max(done - self.done0, 1e-9)
        left = (self.budget - done) * rate
        desc = (f"pass {info['pass']}/{self.n_passes}: t = {info['t_s']:6.2f} s | in dipper "
                f"{info['in_dipper_kg'] / 1e3:6.1f} t | moving {info['n_moving']:5d} at rest "
                f"{info['n_at_rest']:5d} | load on body {info['force_kN']:7.0f} kN")
        self.prog.update(self.task, completed=done, description=desc,
                         eta=f"ETA <= {max(left, 0.0) / 60:.1f} min (stops when settled)")

    def close(self) -> None:
        if self.prog:
            self.prog.stop()


def run_dumping(scenario, settings: DumpSettings | None = None, out_dir: str | Path | None = None,
                *, progress: bool = False, body: PartMesh | None = None,
                fill_cache_dir: str | Path | None = None, write_files: bool = True,
                coupled_body=None) -> DumpResult:
    """Simulate every pass of ``scenario.plan`` into the truck body with ``hislo.dem``.

    Parameters
    ----------
    scenario : hislo.scenario.Scenario
    settings : DumpSettings, optional
    out_dir : path, optional
        Where results, checkpoints and pictures go; a rerun with the same ``out_dir``
        resumes (finished passes are reloaded, an interrupted one continues from its
        last checkpoint).
    progress : bool
        Show the rich progress line.
    body : PartMesh, optional
        The user's own body mesh (:func:`hislo.dumping.geometry.load_user_mesh`).
    fill_cache_dir : path, optional
        Where the settled dipper fill is cached (default ``out_dir/work``).
    coupled_body : CoupledMotion, optional
        With ``settings.coupling = "two-way"`` (required then): the motion of the body
        mesh, e.g. ``hislo.vibration.coupled.truck_body_for(scenario, settings)``; the
        body moves on the truck's suspension while the rock lands and the truck's
        response recorded during the run is ``DumpResult.response`` (the rock's mass
        reaches the truck through the contacts only: no mass schedule).
    """
    settings = settings or DumpSettings()
    if (settings.coupling == "two-way") != (coupled_body is not None):
        raise InputError("run_dumping(coupled_body=...)", type(coupled_body).__name__,
                         "a CoupledMotion of the body exactly when DumpSettings.coupling = "
                         f"'two-way' (it is {settings.coupling!r})",
                         hint="hislo.vibration.coupled.truck_body_for(scenario, settings)")
    check_scaling(scenario, settings)
    out = Path(out_dir) if out_dir is not None else None
    work = out / "work" if out is not None else None
    if work is not None:
        work.mkdir(parents=True, exist_ok=True)
    if work is not None:
        _check_run_key(work, scenario, settings, body)
    cache = Path(fill_cache_dir) if fill_cache_dir is not None else work
    t_wall = _time.time()
    live = LiveProgress(progress, scenario.plan.passes, settings.pass_max_s + settings.door_delay_s)
    records: list[PassRecord] = []
    bed = sim = resting = None
    segments = []
    two_way = settings.coupling == "two-way"
    try:
        live.warm_up(settings)
        fill = get_fill(scenario, settings, cache, live.fill_hook())
        geo = build_geometry(scenario, settings, fill, body)
        if two_way:
            geo = replace(geo, body_motion=coupled_body)
        t_offset = fill.settle_time_s
        for k in range(1, scenario.plan.passes + 1):
            files = PassFiles.of(work, k) if work is not None else None
            done_path = files.done if files is not None else None
            if done_path is not None and done_path.is_file():
                rec = PassRecord.load(done_path)
                end = files.end
                sim = None
                if (k < scenario.plan.passes or two_way) and end.is_file():
                    from hislo.dem import DemSystem

                    sim = DemSystem.load_checkpoint(end)  # the bed with its histories
            else:
                hook = _snapshot_writer(out, scenario, settings, geo, k) if out is not None else None
                rec, sim = run_pass(scenario, settings, geo, fill, bed, k, t_offset, work, live,
                                    hook, previous=sim)
                if done_path is not None:
                    rec.save(done_path)
            records.append(rec)
            bed = rec.final_state
            done = rec.done_s if rec.done_s is not None else rec.end_s
            t_next = max(done + scenario.plan.swing_time_s - settings.door_delay_s, rec.end_s)
            if two_way and sim is not None:  # the body's state goes on with the next pass
                segments.append(_coupled_segment(sim, rec))
                last = k == scenario.plan.passes
                resting, bed = _carry_to_next_pass(sim, geo, rec, segments,
                                                   None if last else t_next - rec.end_s)
                geo = replace(geo, body_motion=sim.mesh_motion(BODY))
            t_offset = t_next
    finally:
        live.close()
    hist = force_history(records, scenario, settings, fill.settle_time_s)
    prov = Provenance(model="dem", backend=settings.backend, seed=settings.seed,
                      inputs_hash=input_hash({"scenario": scenario.model_dump(mode="json"),
                                              "settings": settings.model_dump(mode="json")}))
    hist = ForceHistory(hist.time_s, hist.static_N, hist.dynamic_N, "dem", hist.point_m,
                        hist.passes, prov, {**hist.meta, "coupling": settings.coupling,
                                            **engine_meta(settings)})
    figs, prior = [], 0.0
    for rec in records:
        figs.append(pass_figures(rec, scenario, settings, prior))
        prior += figs[-1].mass_kg
    # on a uniform grid of the record interval (the history's own grid is sparse over
    # the swings, where the truck carried on with the rock recorded its response)
    grid = np.arange(float(hist.time_s[0]), float(hist.time_s[-1]) + 1e-12,
                     settings.record_interval_s)
    response = _coupled_response(segments, grid) if two_way else None
    res = DumpResult(hist, figs, records, fill, geo, _time.time() - t_wall, out, [], response,
                     resting if two_way else None)
    if out is not None and write_files:
        res.files = write_outputs(res, scenario, settings)
    return res


def engine_meta(settings: DumpSettings) -> dict:
    """The DEM engine of a run, for its history's meta and summary.json: ``dem_backend``
    (numba or warp) and ``dem_device`` (cpu or cuda; numba runs on the CPU)."""
    return {"dem_backend": settings.backend, "dem_device": settings.device}


def _coupled_segment(sim, rec: PassRecord) -> tuple[np.ndarray, Response]:
    """(global times, response) of what the body's coupled motion recorded in pass
    ``rec``: the tail of its record in the system's time base after the pass start
    (global t = system t + rec.end_s - sim.time_s)."""
    resp = sim.mesh_motion(BODY).response()
    t = resp.time_s
    shift = rec.end_s - float(sim.time_s)
    t_start = rec.t_offset_s - shift - 1e-9
    i = t.size
    while i > 0 and t[i - 1] >= t_start and (i == t.size or t[i - 1] < t[i]):
        i -= 1
    return t[i:] + shift, Response(t[i:], {p: a[i:] for p, a in resp.accel_m_s2.items()},
                                   resp.model, resp.dof_labels, None, resp.meta)


def resting_on_body(sim, geo: DumpGeometry) -> np.ndarray:
    """Indices of the spheres resting on the body at the end of a pass: above the
    ground (not spilled: the floor is at z = 0, the ground metres below) and below the
    open door's tip (not held in the dipper), wherever they lie on the body mesh, its
    inside or its rims, tail and canopy (a sphere on the tail's lip left behind while the
    body moves would be overrun by its neighbours)."""
    z = np.asarray(sim.positions_m)[:, 2]
    return np.flatnonzero((z > -0.2) & (z < geo.open_tip_z_m))


def _carry_to_next_pass(sim, geo: DumpGeometry, rec: PassRecord, segments: list,
                        gap_s: float | None):
    """Two-way, after a pass: the rock at rest on the body as one rigid load
    (:class:`~hislo.dem.coupled.RestingLoad`); before the next pass the coupled truck is
    carried on with it over ``gap_s`` (the dipper's swing; docs/cosimulation.md
    "Between and after the passes"), the response it records appended to ``segments``
    and the spheres moved with the body. Returns (load, the bed for a fresh system)."""
    from hislo.dem.coupled import RestingLoad

    idx = resting_on_body(sim, geo)
    load = RestingLoad.of_spheres(np.asarray(sim.positions_m)[idx],
                                  np.asarray(sim.masses_kg)[idx], np.asarray(sim.radii_m)[idx],
                                  sim.settings.gravity_m_s2)
    if gap_s is None or gap_s <= 0 or idx.size == 0:
        return load, rec.final_state
    motion = sim.mesh_motion(BODY)
    old = motion.poses(np.array([sim.time_s]))[0]
    part = motion.carry_at_rest(load, gap_s)
    if part.time_s.size:
        segments.append((rec.end_s + part.time_s, part))
    sim.carry_with_mesh(BODY, idx, old)
    bed = {**rec.final_state, "positions_m": np.asarray(sim.positions_m),
           "velocities_m_s": np.asarray(sim.velocities_m_s),
           "angular_velocities_rad_s": np.asarray(sim.angular_velocities_rad_s)}
    return load, bed


def _coupled_response(segments, time_s: np.ndarray) -> Response | None:
    """The passes' recorded responses, and those of the truck carried on with the rock
    at rest between them, on the force history's grid (linear interpolation; zero where
    nothing was recorded: before the first pass, the truck at rest)."""
    if not segments:
        return None
    first = segments[0][1]
    acc = {p: np.zeros((time_s.size, 3)) for p in first.points}
    for tg, resp in segments:
        if tg.size < 2:
            continue
        inside = (time_s >= tg[0]) & (time_s <= tg[-1])
        for p, a in resp.accel_m_s2.items():
            acc[p][inside] = np.stack([np.interp(time_s[inside], tg, a[:, k])
                                       for k in range(3)], axis=1)
    return Response(time_s, acc, first.model, first.dof_labels, None,
                    {**first.meta, "coupling": "two-way", "mass_schedule": False})


def _snapshot_writer(out: Path, scenario, settings: DumpSettings, geo: DumpGeometry, k: int):
    """A snapshot hook writing VTK files and a side-view PNG at each key instant."""
    def write(name: str, sim, t_glob: float, door_rotation_rad: float) -> None:
        tag = f"pass{k}_{name}"
        if settings.write_vtk:
            try:
                sim.write_vtk(out / "vtk" / tag)
            except (ImportError, NotImplementedError):
                pass
        if settings.write_pngs:
            plot_side_view(out / "views" / f"{tag}.png", geo.body, geo.dipper,
                           door_rotation_rad=door_rotation_rad,
                           positions_m=np.asarray(sim.positions_m), radii_m=np.asarray(sim.radii_m),
                           dump_height_m=scenario.dump_height_m,
                           title=f"pass {k}: {name.replace('_', ' ')}, t = {t_glob:.2f} s")

    return write


def write_outputs(res: DumpResult, scenario, settings: DumpSettings) -> list[Path]:
    """Write the CSV/JSON/PNG outputs of a run into ``res.out_dir``."""
    from hislo.io import write_csv_atomic, write_json_atomic

    out = res.out_dir
    files = []
    cols = res.history.to_columns()
    t = res.history.time_s
    for part in PARTS:
        series = np.concatenate([np.interp(t, r.time_s, -r.force_N[part][:, 2])
                                 if part in r.force_N else np.zeros(0) for r in res.records])
        if series.size:
            z = np.concatenate([-r.force_N[part][:, 2] for r in res.records if part in r.force_N])
            tt = np.concatenate([r.time_s for r in res.records if part in r.force_N])
            cols[f"{part}_z_N"] = np.interp(t, tt, z)
    files.append(write_csv_atomic(out / "force_history.csv", cols, digits=6))
    files.append(write_csv_atomic(out / "passes.csv", passes_table(res.figures), digits=6))
    files.append(write_csv_atomic(out / "discharge.csv", discharge_table(res.records), digits=6))
    if res.response is not None:
        rcols = {"time_s": res.response.time_s}
        for p, a in res.response.accel_m_s2.items():
            rcols.update({f"{p}_{ax}_m_s2": a[:, k] for k, ax in enumerate("xyz")})
        files.append(write_csv_atomic(out / "truck_response.csv", rcols, digits=6))
    files.append(write_json_atomic(out / "summary.json", summary(res, scenario, settings)))
    files.append(plot_force_history(out / "force_history.png", res, scenario, settings))
    if settings.write_pngs:
        files += key_views(res, scenario, out / "views")
    return files


def passes_table(figs: list[PassFigures]) -> dict[str, list]:
    """Per-pass results as columns (times in s, forces in kN)."""
    kn = lambda v: None if v is None else v / 1e3
    return {
        "pass": [f.index for f in figs],
        "mass_kg": [f.mass_kg for f in figs],
        "spilled_total_kg": [f.spilled_kg for f in figs],
        "retained_in_dipper_kg": [f.retained_in_dipper_kg for f in figs],
        "dipper_hoist_m": [f.dipper_hoist_m for f in figs],
        "door_open_s": [f.door_open_s for f in figs],
        "first_contact_s": [f.first_contact_s for f in figs],
        "peak_s": [f.peak_s for f in figs],
        "shovel_done_s": [f.shovel_done_s for f in figs],
        "settled_s": [f.settled_s for f in figs],
        # the force figures' names and definitions: docs/impact.md "Force figures"
        "peak_dynamic_force_kN": [kn(f.peak_dynamic_N) for f in figs],
        "peak_dynamic_force_raw_kN": [kn(f.peak_dynamic_raw_N) for f in figs],
        "peak_total_force_kN": [kn(f.peak_total_N) for f in figs],
        "peak_total_force_raw_kN": [kn(f.raw_peak_total_N) for f in figs],
        "static_load_kN": [kn(f.static_after_N) for f in figs],
        "weight_in_body_kN": [kn(f.weight_in_body_N) for f in figs],
        "momentum_flux_peak_dynamic_force_kN": [kn(f.mf_peak_dynamic_N) for f in figs],
        "momentum_flux_peak_total_force_kN": [kn(f.mf_peak_total_N) for f in figs],
    }


def discharge_table(records: list[PassRecord]) -> dict[str, np.ndarray]:
    """Per new particle of each pass: rim crossing and arrival (times s, speeds m/s)."""
    rows = {"pass": [], "mass_kg": [], "dipper_exit_s": [], "rim_crossing_s": [],
            "rim_vertical_speed_m_s": [], "arrival_s": [], "arrival_speed_m_s": []}
    for r in records:
        sel = r.is_new
        n = int(sel.sum())
        rows["pass"].append(np.full(n, r.index))
        rows["mass_kg"].append(r.masses_kg[sel])
        rows["dipper_exit_s"].append(r.exit_t[sel])
        rows["rim_crossing_s"].append(r.rim_t[sel])
        rows["rim_vertical_speed_m_s"].append(-r.rim_vz[sel])
        rows["arrival_s"].append(r.arrive_t[sel])
        rows["arrival_speed_m_s"].append(-r.arrive_vz[sel])
    return {k: np.concatenate(v) for k, v in rows.items()}


def summary(res: DumpResult, scenario, settings: DumpSettings) -> dict:
    """Facts of the run a reader needs (SI, names carry units)."""
    return {
        "scenario": scenario.name, "dump_height_m": scenario.dump_height_m,
        "pass_mass_kg": res.fill.mass_kg, "particles_per_pass": res.fill.n,
        "fill_porosity_achieved": res.fill.porosity,
        "fill_porosity_thesis": "0.32-0.33 (Table 5.2)",
        "fill_surface_above_door_m": res.fill.surface_height_m,
        "fill_settle_time_s": res.fill.settle_time_s,
        "dipper_wall_height_m": float(res.geometry.dipper.inside_hi_m[2]
                                      - res.geometry.dipper.hinge_point_m[2]),
        "dt_s": time_step_s(scenario.material, settings),
        "steps": [r.steps for r in res.records],
        "pass_wall_clock_s": [r.wall_s for r in res.records],
        "total_wall_clock_s": res.wall_s,
        "bed_relaxation_at_pass_start_N": [r.bed_relaxation_N for r in res.records],
        "bed_contact_history_kept": [bool(r.meta.get("bed_history_kept")) for r in res.records[1:]],
        "bed_contact_history_note": [r.meta.get("bed_history_note", "") for r in res.records[1:]],
        "fill_method": res.fill.method,
        "fill_porosity_measure": "bulk: 1 - solid fraction of a box 4 r_max inside the walls, "
                                 "door and mean surface, by point sampling (2 cm grid)",
        "fill_mean_porosity_to_surface": res.fill.mean_porosity,
        "settings": settings.model_dump(mode="json"),
        "provenance": res.history.provenance.as_dict() if res.history.provenance else None,
        **engine_meta(settings),
        **_coupling_summary(res, settings),
    }


def _coupling_summary(res: DumpResult, settings: DumpSettings) -> dict:
    """``coupling`` and, two-way, the interval and the recorded r.m.s. [m/s²]."""
    out = {"coupling": settings.coupling}
    if res.response is not None:
        out["coupling_dt_s"] = res.response.meta.get("coupling_dt_s")
        out["truck_response_rms_m_s2"] = {p: res.response.rms_m_s2(p).tolist()
                                          for p in res.response.points}
    return out


def plot_force_history(path: Path, res: DumpResult, scenario, settings: DumpSettings) -> Path:
    """The vertical load on the body against time, static part dashed (Figs. 6.11-6.17)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hislo.io import write_png_atomic

    h = res.history
    fig, ax = plt.subplots(figsize=(10, 4.5))
    from hislo.dumping.analysis import moving_average

    ax.plot(h.time_s, h.vertical_total_N / 1e3, lw=0.4, color="0.75", label="DEM total, 1 ms means")
    w = max(1, int(round(settings.peak_window_s / settings.record_interval_s)))
    ax.plot(h.time_s, moving_average(h.vertical_total_N, w) / 1e3, lw=1.2, color="tab:blue",
            label=f"DEM total, {settings.peak_window_s:g} s moving average (peaks taken on it)")
    ax.plot(h.time_s, h.static_N[:, 2] / 1e3, "--", lw=1.0, label="static: weight of material arrived")
    for f in res.figures:
        ax.plot([f.peak_s], [f.peak_total_N / 1e3], "v", color="tab:red")
        ax.annotate(f"pass {f.index}: dyn. peak {f.peak_dynamic_N / 1e3:.0f} kN",
                    (f.peak_s, f.peak_total_N / 1e3), textcoords="offset points", xytext=(5, 5),
                    fontsize=8)
    ax.set_xlabel("time [s] (swing between passes not integrated)")
    ax.set_ylabel("vertical load on truck body [kN]")
    ax.set_title(f"DEM impact profile, H_t = {scenario.dump_height_m:.2f} m")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return write_png_atomic(path, fig, dpi=110)


def key_views(res: DumpResult, scenario, folder: Path) -> list[Path]:
    """Side views at the end of each pass (final particle positions)."""
    out = []
    for r in res.records:
        fs = r.final_state
        out.append(plot_side_view(folder / f"pass{r.index}_settled.png", res.geometry.body,
                                  res.geometry.dipper, door_rotation_rad=
                                  scenario.shovel.door_open_angle_rad - scenario.shovel.door_closed_angle_rad,
                                  positions_m=fs["positions_m"], radii_m=fs["radii_m"],
                                  dump_height_m=scenario.dump_height_m,
                                  title=f"pass {r.index} at rest, t = {r.end_s:.2f} s"))
    p0 = res.fill.positions_m + res.geometry.dipper.door_tip_closed_m
    out.append(plot_side_view(folder / "pass1_start.png", res.geometry.body, res.geometry.dipper,
                              positions_m=p0, radii_m=res.fill.radii_m,
                              dump_height_m=scenario.dump_height_m,
                              title=f"load settled in the closed dipper (porosity "
                                    f"{res.fill.porosity:.3f})"))
    return out
