"""The slump case in LAMMPS (GRANULAR package) for the side-by-side benchmark.

Needs a LAMMPS with GRANULAR, e.g. ``python3 -m venv /tmp/lammps-venv &&
/tmp/lammps-venv/bin/pip install "lammps[mpi]"`` (never a hislo dependency). Writes the
data and input files of ../shared/benchmarks/slump/README.md into a temporary folder, runs
``mpiexec -n RANKS lmp`` and prints one JSON line with the same keys as
``benchmarks/dem_slump.py``. Walls use the ``granular hooke ... tangential linear_history``
spelling (the classic ``hooke/history`` wall style of the 2025.7.22 wheel gives a wrong
tangential force: reference/dem-engines-notes.md section 4).

Usage::

    python benchmarks/dem_lammps_slump.py --bed ../shared/benchmarks/slump/bed.csv \
        --steps 10000 --ranks 2 --lammps-bin /tmp/lammps-venv/bin --json
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

KN, KT, GAMMA_N, MU, RHO, DT = 5.0e7, 3.0e7, 828.5867446767172, 0.65, 2739.0, 5.0e-5

INPUT = """units si
atom_style sphere
dimension 3
boundary f f f
newton off
comm_modify vel yes
processors 1 * 1
read_data bed.data
pair_style gran/hooke/history {kn} {kt} {gn} 0 {mu} 1
pair_coeff * *
neighbor 0.03 bin
neigh_modify delay 0 every 1 check yes
fix integ all nve/sphere
fix grav all gravity 9.81 vector 0 0 -1
fix floor all wall/gran granular hooke {kn} {gn} tangential linear_history {kt} 0 {mu} damping mass_velocity zplane 0.0 NULL contacts
fix xlo all wall/gran granular hooke {kn} {gn} tangential linear_history {kt} 0 {mu} damping mass_velocity xplane 0.0 NULL
fix ylo all wall/gran granular hooke {kn} {gn} tangential linear_history {kt} 0 {mu} damping mass_velocity yplane 0.0 4.03
compute ffz all reduce sum f_floor[4]
compute zm all reduce ave z
compute xm all reduce ave x
compute ke all ke
thermo_style custom step c_ffz c_zm c_xm c_ke
thermo_modify format float %.10g
thermo 1000
timestep {dt}
run {steps}
"""


def write_case(folder: str, bed: str, steps: int) -> None:
    d = np.loadtxt(bed, delimiter=",", skiprows=1)
    lines = ["slump bed (hislo benchmark)", "", f"{len(d)} atoms", "1 atom types", "",
             "-0.5 30.0 xlo xhi", "-0.5 4.53 ylo yhi", "-0.5 8.0 zlo zhi", "", "Atoms # sphere", ""]
    for row in d:
        i, x, y, z, r = row
        lines.append(f"{int(i)} 1 {2 * r:.12g} {RHO} {x:.12g} {y:.12g} {z:.12g}")
    with open(os.path.join(folder, "bed.data"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    with open(os.path.join(folder, "in.slump"), "w") as fh:
        fh.write(INPUT.format(kn=KN, kt=KT, gn=GAMMA_N, mu=MU, dt=DT, steps=steps))


def run(bed: str, steps: int, ranks: int, lammps_bin: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        write_case(tmp, bed, steps)
        env = dict(os.environ, LD_LIBRARY_PATH=os.path.join(os.path.dirname(lammps_bin), "lib"),
                   OMP_NUM_THREADS="1")
        cmd = [os.path.join(lammps_bin, "mpiexec"), "-n", str(ranks),
               os.path.join(lammps_bin, "lmp"), "-in", "in.slump", "-log", "log.lammps"]
        out = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, check=True)
        text = out.stdout
    rows = re.findall(r"^\s*(\d+)\s+([-\d.eE+]+)\s+([-\d.eE+]+)\s+([-\d.eE+]+)\s+([-\d.eE+]+)\s*$",
                      text, re.M)
    loop = float(re.search(r"Loop time of ([\d.eE+-]+)", text).group(1))
    n = int(re.search(r"(\d+) atoms", text).group(1))
    last = rows[-1]
    return {"engine": "lammps", "n_particles": n, "steps": steps, "ranks": ranks,
            "loop_s": loop, "particle_steps_per_s": n * steps / loop,
            "floor_force_N": {r[0]: float(r[1]) for r in rows if int(r[0]) > 0},
            "mean_z_m": float(last[2]), "mean_x_m": float(last[3]),
            "kinetic_energy_J": float(last[4]),
            "neighbour_rebuilds": int(re.search(r"Neighbor list builds = (\d+)", text).group(1)),
            # LAMMPS's own breakdown of the loop: average seconds per rank of each section
            "section_avg_s": {m.group(1): float(m.group(2)) for m in re.finditer(
                r"^(Pair|Neigh|Comm|Modify|Output|Other)\s*\|\s*([\d.eE+-]+)", text, re.M)}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bed", required=True)
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--lammps-bin", default="/tmp/lammps-venv/bin")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    out = run(args.bed, args.steps, args.ranks, args.lammps_bin)
    print(json.dumps(out) if args.json else "\n".join(f"{k:24s} {v}" for k, v in out.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
