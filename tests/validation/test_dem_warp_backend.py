"""The NVIDIA Warp backend on Warp's CPU device against the numba backend (issue 18).

Oracle: the numba backend, run on the same system. The warp backend mirrors its order of
operations (same neighbour lists, particle order and sums, float64), so the two agree to
rounding: measured 1.8e-12 relative on the floor force at step 1000 of the full slump bed
(BENCHMARKS.md). The reduced slump below asserts 1e-6 relative (the issue's criterion),
leaving six orders for FMA contraction and instruction choice, which differ between the
two compilers (LLVM through numba, clang through Warp) and between x86 CPUs. The
single-sphere drop asserts the delivered restitution within 0.5 % of the numba backend's
and of the asked e (the tolerance of tests/validation/test_dem_restitution.py).

Skipped where ``warp-lang`` is not installed (the optional extra ``hislo[gpu]``).
``HISLO_TEST_WARP_DEVICE=cuda`` runs the warp cases on a GPU (then with the device
rebuild, the default there; benchmarks/gpu_check.sh). The first run compiles the Warp
kernels (~25 s on 2 busy cores; cached in ~/.cache/warp).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, HertzMindlinMaterial, LinearMaterial
from hislo.dem.geometry import rectangle_mesh
from hislo.errors import InputError

from dem_backends import HAS_WARP, WARP_DEVICE  # noqa: E402

needs_warp = pytest.mark.skipif(not HAS_WARP,
                                reason="warp-lang is not installed (pip install 'hislo[gpu]')")

#: the 500 lowest spheres of the shared slump bed (shared/benchmarks/slump/bed.csv), shipped
#: with the tests so that they do not depend on where shared/ lies (in a fresh clone
#: without it the old fallback, a lattice dropped from 3-5 cm, had not reached the floor
#: in 400 steps and the floor force was zero)
BED = Path(__file__).resolve().parents[1] / "data" / "slump_bed_lowest500.csv"
GAMMA_N = 828.5867446767172  # the slump case's gamma_n [1/s] (benchmarks/dem_slump.py)
#: the Warp device of the warp cases: "cpu", or HISLO_TEST_WARP_DEVICE=cuda on a machine
#: with an NVIDIA GPU (benchmarks/gpu_check.sh; read once, in tests/helpers/dem_backends.py)
DEVICE = WARP_DEVICE


def _dev(backend: str) -> dict:
    """The ``DemSettings`` device keyword of ``backend`` (warp: :data:`DEVICE`)."""
    return {"device": DEVICE} if backend == "warp" else {}


def _slump(backend: str, pos, rad) -> DemSystem:
    """The slump case's walls and contact law (benchmarks/dem_slump.py) for a bed."""
    sim = DemSystem(DemSettings(dt_s=5e-5, skin_m=0.03, record_every=100, n_threads=1,
                                verbose=False, no_tension=False, backend=backend,
                                **_dev(backend)))
    sim.add_material(LinearMaterial("rock", density_kg_m3=2739.0, kn_N_m=5.0e7,
                                    kt_N_m=3.0e7, friction=0.65, gamma_n_per_s=GAMMA_N))
    sim.add_particles(pos, rad, material="rock")
    sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")
    sim.add_plane("x_lo", (0, 0, 0), (1, 0, 0), "rock")
    sim.add_plane("y_lo", (0, 0, 0), (0, 1, 0), "rock")
    sim.add_plane("y_hi", (0, 4.03, 0), (0, -1, 0), "rock")
    return sim


def _small_bed(n: int):
    """The ``n`` lowest spheres of the shared slump bed (the wall at x = 4.03 m is gone:
    they slump)."""
    data = np.loadtxt(BED, delimiter=",", skiprows=1)
    if n > data.shape[0]:
        raise ValueError(f"{BED.name} holds {data.shape[0]} spheres, {n} asked")
    keep = np.argsort(data[:, 3], kind="stable")[:n]
    return data[keep, 1:4].copy(), data[keep, 4].copy()


@needs_warp
def test_reduced_slump_matches_numba():
    pos, rad = _small_bed(500)
    out = {}
    for backend in ("numba", "warp"):
        sim = _slump(backend, pos, rad)
        sim.initialise()
        sim.advance(steps=400)
        out[backend] = (sim.tracker("floor").force_N[:, 2].copy(), sim.positions_m.copy(),
                        sim.neighbour_rebuilds)
    (fa, xa, na), (fb, xb, nb) = out["numba"], out["warp"]
    assert na == nb  # same displacement test, same rebuilds
    assert fa.shape == fb.shape == (4,)
    assert np.all(fa < 0)  # the particles push the floor down
    assert fb == pytest.approx(fa, rel=1e-6)
    assert xb[:, 2].mean() == pytest.approx(xa[:, 2].mean(), rel=1e-6)
    assert xb[:, 0].mean() > pos[:, 0].mean()  # the bed slumps towards +x


def _drop(backend: str, e: float) -> float:
    """Restitution of one sphere thrown at 1 m/s on a plane (no gravity, as in
    test_dem_restitution.py: the separation speed is the speed after contact) [-]."""
    r, rho, kn = 0.1, 2739.0, 5e7
    m = rho * 4.0 / 3.0 * math.pi * r ** 3
    dt = math.pi * math.sqrt(m / kn) / 400.0  # 1/400 of the contact half-period
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0, 0, 0), verbose=False,
                                n_threads=1, backend=backend, steps_per_call=500, **_dev(backend),
                                force_dt=True))
    sim.add_material(LinearMaterial("rock", rho, kn, 0.6 * kn, 0.5, restitution=e))
    sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")
    sim.add_particles([[0.13, 0.31, r]], [r], "rock", velocities_m_s=[[0, 0, -1.0]])
    sim.initialise()
    for _ in range(100):
        sim.advance(steps=500)
        if sim.positions_m[0, 2] > r:
            return float(sim.velocities_m_s[0, 2]) / 1.0
    raise AssertionError("the sphere did not leave the floor")


@needs_warp
@pytest.mark.parametrize("e", [0.3, 0.8])
def test_sphere_drop_restitution_matches_numba(e):
    e_numba, e_warp = _drop("numba", e), _drop("warp", e)
    assert e_warp == pytest.approx(e_numba, rel=5e-3)
    assert e_warp == pytest.approx(e, rel=5e-3)


def _hertz_drop(backend: str, e: float) -> float:
    """Restitution of one sphere thrown at 1 m/s on a plane, Hertz–Mindlin [-]."""
    r, rho, E, nu = 0.1, 2739.0, 5e9, 0.25
    m = rho * 4.0 / 3.0 * math.pi * r ** 3
    e_star = E / (2.0 * (1.0 - nu ** 2))
    dt = 2.868 * (m ** 2 / (r * e_star ** 2 * 1.0)) ** 0.2 / 400.0  # 1/400 of the contact
    sim = DemSystem(DemSettings(dt_s=dt, gravity_m_s2=(0, 0, 0), verbose=False,
                                n_threads=1, backend=backend, steps_per_call=500, **_dev(backend),
                                contact_model="hertz_mindlin", force_dt=True))
    sim.add_material(HertzMindlinMaterial("rock", rho, E, nu, 0.5, restitution=e))
    sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")
    sim.add_particles([[0.13, 0.31, r]], [r], "rock", velocities_m_s=[[0, 0, -1.0]])
    sim.initialise()
    for _ in range(100):
        sim.advance(steps=500)
        if sim.positions_m[0, 2] > r:
            return float(sim.velocities_m_s[0, 2])
    raise AssertionError("the sphere did not leave the floor")


@needs_warp
def test_hertz_mindlin_restitution_matches_numba():
    e_numba, e_warp = _hertz_drop("numba", 0.5), _hertz_drop("warp", 0.5)
    assert e_warp == pytest.approx(e_numba, rel=5e-3)
    assert e_warp == pytest.approx(0.5, rel=5e-3)


@needs_warp
def test_hertz_mindlin_and_rolling_bed_matches_numba():
    """A small bed with Hertz–Mindlin contacts and rolling resistance (pairs, planes)."""
    pos, rad = _small_bed(200)
    out = {}
    for backend in ("numba", "warp"):
        sim = DemSystem(DemSettings(dt_s=2e-5, skin_m=0.03, record_every=100, n_threads=1,
                                    verbose=False, backend=backend, rolling=True, **_dev(backend),
                                    contact_model="hertz_mindlin"))
        sim.add_material(HertzMindlinMaterial("rock", 2739.0, 1e9, 0.25, 0.65,
                                              restitution=0.4, rolling_friction=0.1))
        sim.add_particles(pos, rad, "rock")
        sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")
        sim.add_plane("x_lo", (0, 0, 0), (1, 0, 0), "rock")
        sim.initialise()
        sim.advance(steps=300)
        out[backend] = (sim.positions_m, sim.angular_velocities_rad_s,
                        sim.tracker("floor").force_N[:, 2])
    (xa, wa, fa), (xb, wb, fb) = out["numba"], out["warp"]
    assert np.abs(wa).max() > 0.1  # the spheres roll
    assert xb == pytest.approx(xa, rel=1e-6, abs=1e-9)
    # the constant-torque rolling law switches with the sign of w_rel: a sphere near rest
    # chatters by dt M_r / I ~ 2e-4 rad/s a step, and a rounding-level difference can pick
    # the other sign there (measured: 7e-6 rad/s on 2 of 200 spheres); rolling spheres 1e-6
    assert wb == pytest.approx(wa, rel=1e-6, abs=1e-3)
    assert fb == pytest.approx(fa, rel=1e-6)


@needs_warp
def test_add_particles_after_initialise_matches_numba():
    """A second load poured onto a moving bed (new spheres, lists rebuilt, the old
    spheres' forces kept) continues as on numba."""
    pos, rad = _small_bed(300)
    top = pos[:, 2].max()
    x = {}
    for backend in ("numba", "warp"):
        sim = _slump(backend, pos[:200], rad[:200])
        sim.initialise()
        sim.advance(steps=100)
        sim.add_particles(pos[200:] + [0.0, 0.0, top + 0.3], rad[200:], "rock")
        sim.advance(steps=200)
        x[backend] = (sim.positions_m, sim.tracker("floor").force_N[:, 2])
    assert x["warp"][0].shape == (300, 3)
    assert x["warp"][0] == pytest.approx(x["numba"][0], rel=1e-6, abs=1e-9)
    assert x["warp"][1] == pytest.approx(x["numba"][1], rel=1e-6)


@needs_warp
def test_cuda_without_a_gpu_is_an_input_error():
    import warp as wp

    wp.config.quiet = True
    if wp.is_cuda_available():
        pytest.skip("this machine has a CUDA GPU")
    sim = DemSystem(DemSettings(dt_s=1e-5, verbose=False, backend="warp", device="cuda"))
    sim.add_material(LinearMaterial("rock", 2700.0, 5e7, 3e7, 0.5, restitution=0.5))
    sim.add_particles([[0.0, 0.0, 0.2]], [0.1], "rock")
    with pytest.raises(InputError, match="no CUDA GPU"):
        sim.initialise()


def test_device_needs_the_warp_backend():
    with pytest.raises(ValueError, match="needs backend='warp'"):
        DemSettings(dt_s=1e-5, device="cuda")
    with pytest.raises(ValueError):
        DemSettings(dt_s=1e-5, backend="warp", device="gpu")


@needs_warp
@pytest.mark.parametrize("first,second", [("numba", "warp"), ("warp", "numba")])
def test_checkpoint_resumes_on_the_other_backend(tmp_path, first, second):
    """The engine arrays are backend-neutral: a checkpoint written by one backend resumes
    on the other, and the run goes on as the uninterrupted run of the first (1e-6, the
    tolerance of the backend comparison above)."""
    from hislo.dem.checkpoint import load_checkpoint, save_checkpoint

    pos, rad = _small_bed(300)
    whole = _slump(first, pos, rad)
    whole.initialise()
    whole.advance(steps=400)
    half = _slump(first, pos, rad)
    half.initialise()
    half.advance(steps=200)
    path = save_checkpoint(half, tmp_path / "half.npz")
    resumed = load_checkpoint(path, half.settings.model_copy(update={"backend": second}))
    assert resumed.backend.name == second
    resumed.advance(steps=200)
    assert resumed.step == whole.step == 400
    assert resumed.tracker("floor").force_N[:, 2] == pytest.approx(
        whole.tracker("floor").force_N[:, 2], rel=1e-6)
    assert resumed.positions_m == pytest.approx(whole.positions_m, rel=1e-6, abs=1e-9)


@needs_warp
def test_local_damping_matches_numba():
    pos, rad = _small_bed(200)
    x = {}
    for backend in ("numba", "warp"):
        sim = _slump(backend, pos, rad)
        sim = DemSystem.from_configuration(
            sim.configuration(), sim.settings.model_copy(update={"local_damping": 0.3}))
        sim.add_particles(pos, rad, material="rock")
        sim.initialise()
        sim.advance(steps=200)
        x[backend] = sim.positions_m
    assert x["warp"] == pytest.approx(x["numba"], rel=1e-6, abs=1e-9)


def _guarded(backend: str, z: float, vz: float) -> str:
    from hislo.errors import SimulationError

    sim = DemSystem(DemSettings(dt_s=1e-5, verbose=False, n_threads=1, backend=backend,
                                **_dev(backend)))
    sim.add_material(LinearMaterial("rock", 2700.0, 5e7, 3e7, 0.5, restitution=0.5))
    sim.add_plane("floor", (0, 0, 0), (0, 0, 1), "rock")
    sim.add_particles([[0.0, 0.0, 0.5], [0.0, 0.0, z]], [0.1, 0.1], "rock",
                      velocities_m_s=[[0, 0, 0], [0, 0, vz]])
    with pytest.raises(SimulationError) as err:
        sim.initialise()
        sim.advance(steps=10)
    return str(err.value)


@needs_warp
@pytest.mark.parametrize("z,vz", [(0.05, 0.0), (0.3, 300.0)], ids=["overlap", "speed"])
def test_guards_trip_as_on_numba(z, vz):
    """A guard (wall overlap, runaway speed) stops the run with numba's message."""
    assert _guarded("warp", z, vz) == _guarded("numba", z, vz)


def _mesh_case(backend: str, pos, rad) -> DemSystem:
    """The small bed in a triangle-mesh box with parts (floor, y walls) and a plate at
    x = 0 pushing at 2 m/s into the bed (a moving mesh: 4 cm in 400 steps, more than the
    3 cm skin, so the plate's move triggers rebuilds)."""
    from hislo.dem import Translation

    sim = DemSystem(DemSettings(dt_s=5e-5, skin_m=0.03, record_every=100, n_threads=1,
                                verbose=False, no_tension=False, backend=backend,
                                **_dev(backend)))
    sim.add_material(LinearMaterial("rock", density_kg_m3=2739.0, kn_N_m=5.0e7,
                                    kt_N_m=3.0e7, friction=0.65, gamma_n_per_s=GAMMA_N))
    sim.add_particles(pos, rad, material="rock")
    sides = {"floor": ((0, 0, 0), (12, 0, 0), (0, 4.03, 0)),
             "y_lo": ((0, 0, 0), (0, 0, 5), (12, 0, 0)),
             "y_hi": ((0, 4.03, 0), (12, 0, 0), (0, 0, 5))}
    verts, faces, parts, nv = [], [], {}, 0
    for name, (o, u, v) in sides.items():
        vv, ff = rectangle_mesh(o, u, v, 6, 6)
        parts[name] = np.arange(sum(len(f) for f in faces), sum(len(f) for f in faces)
                                + len(ff))
        verts.append(vv)
        faces.append(ff + nv)
        nv += len(vv)
    sim.add_mesh("box", np.vstack(verts), np.vstack(faces), material="rock", parts=parts)
    v, f = rectangle_mesh((0, 0, 0), (0, 4.03, 0), (0, 0, 5), 4, 4)
    sim.add_mesh("pusher", v, f, material="rock",
                 motion=Translation(velocity_m_s=(2.0, 0.0, 0.0)))
    return sim


@needs_warp
def test_meshes_with_parts_and_motion_match_numba():
    """Triangle meshes (de-duplicated contacts at shared edges, parts, a moving plate,
    their trackers) give the numba backend's results (1e-6, as above)."""
    pos, rad = _small_bed(300)
    out = {}
    for backend in ("numba", "warp"):
        sim = _mesh_case(backend, pos, rad)
        sim.initialise()
        sim.advance(steps=400)
        out[backend] = (sim.tracker("box", part="floor").force_N.copy(),
                        sim.tracker("pusher").force_N.copy(), sim.positions_m.copy(),
                        sim.neighbour_rebuilds)
    (fa, pa, xa, na), (fb, pb, xb, nb) = out["numba"], out["warp"]
    assert na == nb > 1
    assert np.all(fa[:, 2] < 0) and np.all(pa[:, 0] < 0)  # bed on the floor, plate pushes
    assert fb[:, 2] == pytest.approx(fa[:, 2], rel=1e-6)
    assert pb[:, 0] == pytest.approx(pa[:, 0], rel=1e-6)
    assert xb == pytest.approx(xa, rel=1e-6, abs=1e-9)


@needs_warp
def test_device_copies_path_matches_numba(monkeypatch):
    """The data movement of the GPU path (device copies uploaded at every run and rebuild,
    copied back at the end of every run) exercised on the CPU device: the mesh case with
    a moving plate and two runs gives the numba backend's results."""
    from hislo.dem.backends.warp.backend import WarpBackend

    monkeypatch.setattr(WarpBackend, "copies_on_cpu", True)
    pos, rad = _small_bed(200)
    out = {}
    for backend in ("numba", "warp"):
        sim = _mesh_case(backend, pos, rad)
        sim.initialise()
        sim.advance(steps=150)
        sim.advance(steps=150)
        if backend == "warp":
            assert not sim.backend._alias
        out[backend] = (sim.positions_m, sim.tracker("pusher").force_N[:, 0],
                        sim.neighbour_rebuilds)
    (xa, fa, na), (xb, fb, nb) = out["numba"], out["warp"]
    assert na == nb > 1
    assert fb == pytest.approx(fa, rel=1e-6)
    assert xb == pytest.approx(xa, rel=1e-6, abs=1e-9)
