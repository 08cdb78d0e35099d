"""``hislo dem``: run the DEM dumping simulation of a scenario file.

    hislo dem run SCENARIO.toml --out DIR [--mass-scale 0.1] [--radius-scale 1.5]
                 [--dump-height 5.5] [--body-mesh body.stl] [--dt 1.5e-4] [--threads 2]
                 [--backend numba|warp] [--device cpu|cuda]
                 [--seeds 8 | --seeds 1,2,3] [--executor processes] [--scheduler ADDRESS]

Rerunning with the same ``--out`` resumes an interrupted run. With ``--seeds`` the case is
run once per seed (an ensemble, :mod:`hislo.study.dem_ensemble`, imported inside the
command: the CLI is the top layer, while ``hislo.dumping`` itself never imports
``hislo.study``); each member goes to ``--out/seed_<n>/`` and ``ensemble_members.csv`` and
``ensemble_summary.csv`` are written in ``--out``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import typer

from hislo.study.options_cli import option, with_option_groups
from hislo.units import option_parser, parse_choice, parse_quantity, parse_whole


def _q(unit, option, what, **bounds):
    """Parser of a quantity option (a number in ``unit`` or with its unit), checked before
    the run with DumpSettings' bounds: a bad value is a usage error, not a traceback."""
    return option_parser(parse_quantity, unit, option, what=what, **bounds)


@dataclass(frozen=True)
class Engine:
    """``--threads``, ``--backend``, ``--device``: the DEM engine of ``hislo dem run`` (an
    option group, :func:`hislo.study.options_cli.with_option_groups`)."""

    threads: int | None = option(None, "--threads", help="Threads for the DEM engine.",
                                 parser=option_parser(parse_whole, "--threads", low=1,
                                                      high=256))
    backend: str = option("numba", "--backend", help="DEM engine: numba (CPU threads) or "
                          "warp (NVIDIA Warp, pip install 'hislo[gpu]'; docs/dem.md "
                          "\"Warp backend\").",
                          parser=option_parser(parse_choice, ("numba", "warp"), "--backend"))
    device: str = option("cpu", "--device", help="Device of --backend warp: cpu (Warp's "
                         "CPU device, one thread) or cuda (the first NVIDIA GPU); numba "
                         "runs on the CPU only.",
                         parser=option_parser(parse_choice, ("cpu", "cuda"), "--device"))

    def check(self) -> None:
        """``--device cuda`` needs ``--backend warp``; ``--backend warp`` needs warp-lang
        (refused before any work, in one line: the optional extra ``hislo[gpu]``)."""
        from importlib.util import find_spec

        from hislo.errors import InputError

        if self.device != "cpu" and self.backend != "warp":
            raise InputError("--device", self.device, "cpu with --backend numba",
                             "--device cuda runs the warp backend: give --backend warp")
        if self.backend == "warp" and find_spec("warp") is None:
            raise InputError("--backend", self.backend, "numba (warp-lang is not "
                             "installed)", "pip install 'hislo[gpu]'")


dem_app = typer.Typer(rich_markup_mode=None, help="DEM simulation of the shovel dumping passes into the truck body.",
                      no_args_is_help=True)


@dem_app.command("run")
@with_option_groups
def run(scenario_file: Path = typer.Argument(..., help="Scenario TOML file."),
        out: Path = typer.Option(..., "--out", help="Output directory (resumes if it exists)."),
        dump_height_m: float | None = typer.Option(None, "--dump-height",
                                                   help="Override H_t, door tip above the body floor [m].",
                                                   parser=_q("m", "--dump-height", "a dumping height",
                                                             low=0, high=30, low_open=True)),
        mass_scale: float = typer.Option(1.0, help="Fraction of the pass mass simulated [-].",
                                         parser=_q("1", "--mass-scale", "a fraction", low=0,
                                                   high=1, low_open=True)),
        radius_scale: float = typer.Option(1.0, help="Factor on the rock radii [-].",
                                           parser=_q("1", "--radius-scale", "a factor", low=0,
                                                     high=5, low_open=True)),
        geometry_scale: float = typer.Option(1.0, help="Factor on the dipper plan size [-].",
                                             parser=_q("1", "--geometry-scale", "a factor",
                                                       low=0, high=1, low_open=True)),
        dt_s: float | None = typer.Option(None, "--dt", help="Time step [s] (default 1/12 of the contact period).",
                                          parser=_q("s", "--dt", "a time step", low=0,
                                                    high=1e-2, low_open=True)),
        engine: Engine = None,
        seed: int | None = typer.Option(None, help="Seed of the particle placement "
                                        "(default 1; for several, --seeds).",
                                        parser=option_parser(parse_whole, "--seed", low=0,
                                                             high=2**32 - 1)),
        seeds: str | None = typer.Option(None, "--seeds", help="Run an ensemble: a count N "
                                         "(seeds 1..N) or a list 1,2,3; one full run per seed."),
        executor: str = typer.Option("serial", "--executor", help="Where the ensemble members "
                                     "run: serial, processes or dask (with --seeds).",
                                     parser=option_parser(parse_choice,
                                                          ("serial", "processes", "dask"),
                                                          "--executor")),
        scheduler: str | None = typer.Option(None, "--scheduler", help="Address of a running "
                                             "dask scheduler (with --executor dask)."),
        dipper_x_fraction: float = typer.Option(0.45, help="Dipper centre behind the front wall, "
                                                "fraction of the floor length [-].",
                                                parser=_q("1", "--dipper-x-fraction",
                                                          "a fraction", low=0.15, high=0.85)),
        pass_max_s: float = typer.Option(20.0, help="Longest simulated time of a pass [s].",
                                         parser=_q("s", "--pass-max-s", "a time", low=0,
                                                   high=300, low_open=True)),
        coupling: str = typer.Option("one-way", "--coupling", help="one-way (fixed body, its "
                                     "force history to the truck model afterwards) or "
                                     "two-way (the body moves on the truck's suspension "
                                     "while the rock lands; docs/cosimulation.md).",
                                     parser=option_parser(parse_choice, ("one-way", "two-way"),
                                                          "--coupling")),
        coupling_dt_s: float | None = typer.Option(None, "--coupling-dt", help="Coupling "
                                                   "interval of a two-way run [s] (default: "
                                                   "the stability rule).",
                                                   parser=_q("s", "--coupling-dt",
                                                             "a coupling interval", low=0,
                                                             high=1e-2, low_open=True)),
        body_mesh: Path | None = typer.Option(None, help="Your own body mesh (STL/OBJ/PLY, metres)."),
        mesh_scale: float = typer.Option(1.0, help="Factor from mesh-file units to metres.",
                                         parser=_q("1", "--mesh-scale", "a factor", low=0,
                                                   high=1e4, low_open=True)),
        quiet: bool = typer.Option(False, help="No progress display."),
        fresh: bool = typer.Option(False, "--fresh", help="Start over: delete the work/ "
                                   "folders (fill, checkpoints, finished passes) and the "
                                   "ensemble members' records of an earlier run in --out, "
                                   "saying so."),
        ) -> None:
    """Simulate every pass of the scenario's plan into the truck body; write tables, plots, VTK."""
    from hislo.console import plain_console, styled

    from hislo.dumping.geometry import load_user_mesh
    from hislo.dumping.runner import run_dumping
    from hislo.dumping.settings import DumpSettings
    from hislo.scenario import load_scenario

    from hislo.study.options_cli import check_out_dir

    console = plain_console()
    check_out_dir(out)
    _check_ensemble_options(seed, seeds, executor, scheduler)
    engine.check()
    if seeds is not None:
        from hislo.study.dem_ensemble import parse_seeds

        parse_seeds(seeds)  # a bad --seeds is named before the scenario is read
    if fresh:
        _fresh_start(console, out)
    scen = load_scenario(scenario_file)
    if dump_height_m is not None:
        scen = scen.with_updates({"plan.dump_height_m": dump_height_m})
    settings = DumpSettings(mass_scale=mass_scale, radius_scale=radius_scale,
                            geometry_scale=geometry_scale, dt_s=dt_s, n_threads=engine.threads,
                            seed=1 if seed is None else seed,
                            dipper_x_from_front_fraction=dipper_x_fraction, pass_max_s=pass_max_s,
                            coupling=coupling, coupling_dt_s=coupling_dt_s,
                            backend=engine.backend, device=engine.device)
    body = load_user_mesh(body_mesh, scale_to_m=mesh_scale) if body_mesh else None
    if seeds is not None:  # two-way members: the truck as each member's coupled body
        return _run_ensemble(console, scen, settings, seeds, out, executor, scheduler, body)
    coupled = None
    if coupling == "two-way":
        from hislo.vibration.coupled import truck_body_for

        coupled = truck_body_for(scen, settings)
    res = run_dumping(scen, settings, out, progress=not quiet, body=body, coupled_body=coupled)
    console.print(styled(scen.name, f": H_t = {scen.dump_height_m:.2f} m, {res.fill.n} spheres a "
                  f"pass, fill porosity {res.fill.porosity:.3f}, wall clock {res.wall_s / 60:.1f} min"))
    for f in res.figures:
        console.print(f"  pass {f.index}: first contact {_s(f.first_contact_s)}, peak {f.peak_s:.2f} s, "
                      f"dynamic peak {f.peak_dynamic_N / 1e3:.0f} kN after a "
                      f"{settings.peak_window_s:g} s moving mean (raw "
                      f"{f.peak_dynamic_raw_N / 1e3:.0f} kN; momentum flux of the same "
                      f"discharge {f.mf_peak_dynamic_N / 1e3:.0f} kN), settled {_s(f.settled_s)}, "
                      f"static load {f.static_after_N / 1e3:.0f} kN")
    if res.response is not None:
        import numpy as np

        rms = ", ".join(f"{p} {float(np.linalg.norm(res.response.rms_m_s2(p))):.3g}"
                        for p in res.response.points)
        console.print(f"  two-way: coupling interval {res.response.meta['coupling_dt_s']:.3g} s, "
                      f"unweighted r.m.s. (x, y, z combined) [m/s^2]: {rms}")
    console.print(f"results in {out}")


def _fresh_start(console, out: Path) -> None:
    """``--fresh``: remove what an earlier run in ``out`` would be resumed from."""
    import shutil

    gone = [p for p in (out / "work", *sorted(out.glob("seed_*/work"))) if p.is_dir()]
    for p in gone:
        shutil.rmtree(p)
    members = sorted(out.glob("seed_*/member.json"))
    for p in members:
        p.unlink()
    words = (f"deleted {len(gone)} work folder(s) and {len(members)} member record(s) of an "
             f"earlier run in {out}; starting over" if gone or members else
             f"no earlier run in {out} to discard")
    console.print(f"--fresh: {words}")


def _check_ensemble_options(seed, seeds, executor, scheduler) -> None:
    from hislo.errors import InputError

    if seeds is not None and seed is not None:
        raise InputError("--seed", seed, "not together with --seeds",
                         "give the ensemble's seeds with --seeds only")
    if seeds is None and (executor != "serial" or scheduler is not None):
        raise InputError("--executor", executor, "serial without --seeds",
                         "--executor and --scheduler place the members of an ensemble "
                         "(--seeds)")
    if scheduler is not None and executor != "dask":
        raise InputError("--scheduler", scheduler, "only with --executor dask")


def _run_ensemble(console, scen, settings, seeds, out, executor, scheduler, body) -> None:
    """``--seeds``: one run per seed on the study executors, then the ensemble tables."""
    import re

    from hislo.console import styled
    from hislo.study.dem_ensemble import parse_seeds, run_dem_ensemble

    seed_list = parse_seeds(seeds)
    console.print(styled(scen.name, f": ensemble of {len(seed_list)} seeds "
                  f"({', '.join(map(str, seed_list))}) on the {executor} executor, "
                  f"H_t = {scen.dump_height_m:.2f} m"))

    def said(record: dict, how: str) -> None:
        row = record["row"]
        peaks = [f"pass {k}: {row[f'pass{k}_peak_dynamic_force_kN']:.0f} kN"
                 for k in range(1, 100) if f"pass{k}_peak_dynamic_force_kN" in row]
        words = "kept from an earlier run" if how == "resumed" else \
            f"finished in {record.get('wall_s', float('nan')) / 60:.1f} min"
        console.print(f"  seed {record['seed']} {words}: dynamic peak " + ", ".join(peaks))

    res = run_dem_ensemble(scen, settings, seed_list, out, executor=executor,
                           scheduler=scheduler, body=body, on_member=said)
    summ = res.summary
    shown = re.compile(r"pass\d+_peak_dynamic_force_kN|cushioning_percent|static_load_kN")
    for i, q in enumerate(summ.get("quantity", [])):
        if shown.fullmatch(q):
            note = f"; {summ['note'][i]}" if summ["note"][i] else ""
            console.print(f"  {q}: mean {summ['mean'][i]:.4g} {summ['unit'][i]}, 95 % interval "
                          f"{_interval(summ['ci95_low'][i], summ['ci95_high'][i])} "
                          f"(n = {summ['n'][i]} seeds{note})")
    console.print(f"results in {out} (ensemble_members.csv, ensemble_summary.csv, seed_<n>/)")


def _interval(lo: float, hi: float) -> str:
    import math

    return "none" if math.isnan(lo) else f"{lo:.4g} to {hi:.4g}"


def _s(v) -> str:
    return "-" if v is None else f"{v:.2f} s"
