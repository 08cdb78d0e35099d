"""The neighbour-list rebuild on the Warp device (``backends/warp/rebuild.py``, issue 18).

Oracles: the host rebuild (``numba_cpu.neighbours.rebuild``, which the warp backend runs on
the CPU device by default) and the numba backend. The device rebuild gives the host's
lists as sets (pairs by the public ids of their particles, each with its tangential
spring oriented from the lower id; triangle candidates by particle id), a consistent
reverse index, and the numba backend's results within 1e-6 relative (the issue's
criterion; the tolerance of test_dem_warp_backend.py, which says why).

``WarpBackend.device_rebuild = True`` selects it on the CPU device (on "cuda" it is the
default); ``HISLO_TEST_WARP_DEVICE=cuda`` runs these tests on a GPU
(benchmarks/gpu_check.sh). Skipped where ``warp-lang`` is not installed. The device
rebuild's kernels compile once (~20 s on 2 busy cores; cached in ~/.cache/warp).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

# the cases of test_dem_warp_backend.py (tests run with --import-mode=importlib: loaded
# by path, under a name of their own, so that pytest does not collect them twice)
_spec = importlib.util.spec_from_file_location(
    "_warp_backend_cases", Path(__file__).with_name("test_dem_warp_backend.py"))
_cases = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_cases)
_mesh_case, _slump, _small_bed = _cases._mesh_case, _cases._slump, _cases._small_bed
needs_warp = _cases.needs_warp

pytestmark = needs_warp


@pytest.fixture
def on_device(monkeypatch):
    """The rebuild on the device for every warp system made in the test."""
    from hislo.dem.backends.warp.backend import WarpBackend

    monkeypatch.setattr(WarpBackend, "device_rebuild", True)
    return WarpBackend


def _lists(sim) -> dict:
    """The lists of a system as sets keyed by public particle ids."""
    a = sim.a
    pid = a.particles.public_id
    pr = a.pairs
    n = pid.shape[0]
    m = int(pr.row[n])
    i = np.repeat(np.arange(n), np.diff(pr.row))
    j = pr.partner[:m]
    assert np.all(j > i)  # a half list: i < j in the sorted order
    sign = np.where(pid[i] < pid[j], 1.0, -1.0)[:, None]
    springs = {(min(p, q), max(p, q)): tuple(h)
               for p, q, h in zip(pid[i], pid[j], sign * pr.spring[:m])}
    # reverse index: for particle j, the pairs with j second, in pair order
    rev = np.concatenate([pr.rev_index[pr.rev_row[q]:pr.rev_row[q + 1]] for q in range(n)])
    assert np.array_equal(np.sort(rev), np.arange(m))
    for q in range(0, n, 7):
        ks = pr.rev_index[pr.rev_row[q]:pr.rev_row[q + 1]]
        assert np.all(pr.partner[ks] == q) and np.all(np.diff(ks) > 0)
    cd = a.candidates
    ci = np.repeat(np.arange(n), np.diff(cd.row))
    cands = set(zip(pid[ci], cd.tri[:int(cd.row[n])]))
    return {"springs": springs, "candidates": cands, "rebuilds": sim.neighbour_rebuilds,
            "xref": a.particles.pos_at_rebuild[np.argsort(pid)].copy()}


def _same_lists(host: dict, dev: dict) -> None:
    assert dev["rebuilds"] == host["rebuilds"]
    assert dev["springs"].keys() == host["springs"].keys()
    assert dev["candidates"] == host["candidates"]
    keys = sorted(host["springs"])
    hh = np.array([host["springs"][k] for k in keys])
    hd = np.array([dev["springs"][k] for k in keys])
    assert np.abs(hh).max() > 1e-7  # the springs carry a history
    # the same contacts from the same order of operations: springs to rounding
    assert hd == pytest.approx(hh, rel=1e-6, abs=1e-12)
    assert dev["xref"] == pytest.approx(host["xref"], rel=1e-6, abs=1e-9)


def _run_lists(case: str, device_rebuild: bool, monkeypatch) -> tuple[dict, np.ndarray]:
    from hislo.dem.backends.warp.backend import WarpBackend

    monkeypatch.setattr(WarpBackend, "device_rebuild", device_rebuild)
    if case == "slump":
        pos, rad = _small_bed(500)
        sim, steps, load = _slump("warp", pos, rad), 2000, ("floor", None, 2)
    else:
        pos, rad = _small_bed(300)
        sim, steps, load = _mesh_case("warp", pos, rad), 400, ("pusher", None, 0)
    sim.initialise()
    sim.advance(steps=steps)
    assert (sim.backend.rebuilder is not None) == device_rebuild
    return _lists(sim), sim.tracker(load[0], part=load[1]).force_N[:, load[2]].copy()


@pytest.mark.parametrize("case", ["slump", "mesh"])
def test_device_rebuild_gives_the_host_lists(case, monkeypatch):
    """The slump subset after 2000 steps (pairs and planes), and the mesh box with parts
    and a moving plate after 400 (pairs, triangle candidates, rebuilds set off by the
    particles and by the plate): the device rebuild's lists and springs are the host
    rebuild's, and so are the loads."""
    (lh, fh), (ld, fd) = (_run_lists(case, mode, monkeypatch) for mode in (False, True))
    assert lh["rebuilds"] > 2
    if case == "mesh":
        assert len(lh["candidates"]) > 100
    _same_lists(lh, ld)
    assert np.all(fh < 0)
    assert fd == pytest.approx(fh, rel=1e-6)


def test_device_rebuild_slump_matches_numba(on_device, monkeypatch):
    """The slump criterion of the issue with the device rebuild and the GPU path's data
    movement (separate device copies): floor force at step 1000 and mean height at step
    2000 as on numba within 1e-6 relative, float64."""
    monkeypatch.setattr(on_device, "copies_on_cpu", True)
    pos, rad = _small_bed(500)
    out = {}
    for backend in ("numba", "warp"):
        sim = _slump(backend, pos, rad)
        sim.initialise()
        sim.advance(steps=1000)
        force = sim.tracker("floor").force_N[-1, 2]
        sim.advance(steps=1000)
        out[backend] = (force, sim.positions_m[:, 2].mean(), sim.neighbour_rebuilds)
        if backend == "warp":
            assert sim.backend.rebuilder is not None and not sim.backend._alias
    (fa, za, na), (fb, zb, nb) = out["numba"], out["warp"]
    assert nb == na > 1
    assert fa < 0
    assert fb == pytest.approx(fa, rel=1e-6)
    assert zb == pytest.approx(za, rel=1e-6)


def test_device_rebuild_grows_short_lists(on_device, monkeypatch):
    """Lists allocated too short (64 pairs, 16 candidates) are enlarged by the device
    rebuild (host growth, upload, the old list kept for the history carry-over), also
    after ``add_particles``; with device copies as on a GPU the mesh case with a second
    load still matches numba (1e-6)."""
    import hislo.dem.build as build
    from hislo.dem.backends.warp import rebuild

    orig = build.allocate

    def short(group, sizes, **given):
        if group == "pairs":
            sizes = dict(sizes, pairs=64, rpairs=1)
        elif group == "candidates" and sizes.get("cand", 1) > 1:
            sizes = dict(sizes, cand=16)
        return orig(group, sizes, **given)

    grows = []

    def counted(arrays, rolling):
        grows.append((int(arrays.pairs.old_row[0]), int(arrays.pairs.old_row[1])))
        return rebuild_grow(arrays, rolling)

    rebuild_grow = rebuild.grow_to_requested
    monkeypatch.setattr(build, "allocate", short)
    monkeypatch.setattr(rebuild, "grow_to_requested", counted)
    monkeypatch.setattr(on_device, "copies_on_cpu", True)
    pos, rad = _small_bed(300)
    top = pos[:, 2].max()
    out = {}
    for backend in ("numba", "warp"):
        sim = _mesh_case(backend, pos[:200], rad[:200])
        sim.initialise()
        sim.advance(steps=100)
        sim.add_particles(pos[200:] + [0.3, 0.0, top + 0.3], rad[200:], "rock")
        sim.advance(steps=200)
        out[backend] = (sim.positions_m, sim.tracker("pusher").force_N[:, 0])
    assert len(grows) >= 1 and max(g[0] for g in grows) > 64
    assert out["warp"][0].shape == (300, 3)
    assert out["warp"][0] == pytest.approx(out["numba"][0], rel=1e-6, abs=1e-9)
    assert out["warp"][1] == pytest.approx(out["numba"][1], rel=1e-6)


@pytest.mark.parametrize("case,numbers", [("slump", 8), ("mesh", 10)])
def test_device_rebuild_reads_back_a_few_numbers(on_device, monkeypatch, case, numbers):
    """With separate device copies (the GPU's path), a rebuild copies back to the host the
    bounds (7 numbers), the triangle-item count (meshes only) and the two list sizes, and
    nothing per particle (every ``wp.array.numpy`` call of one rebuild counted)."""
    import warp as wp

    monkeypatch.setattr(on_device, "copies_on_cpu", True)
    pos, rad = _small_bed(200)
    sim = _slump("warp", pos, rad) if case == "slump" else _mesh_case("warp", pos, rad)
    sim.initialise()
    copied = []
    to_host = wp.array.numpy

    def counted(self):
        out = to_host(self)
        copied.append(out.size)
        return out

    monkeypatch.setattr(wp.array, "numpy", counted)
    sim.backend._rebuild(sim.a)
    assert sum(copied) == numbers == sim.backend.rebuilder.reads


def test_tracker_chunks_of_a_gpu_match_numba(on_device, monkeypatch):
    """The tracker loads summed in many small chunks (as on "cuda": 1024 particles a
    chunk; here 8, so 63 chunks of the 500-sphere slump) agree with numba's 16 chunks to
    rounding (1e-6, as above): another order of the same sums."""
    monkeypatch.setattr(on_device, "tracker_chunk", 8)
    pos, rad = _small_bed(500)
    out = {}
    for backend in ("numba", "warp"):
        sim = _slump(backend, pos, rad)
        sim.initialise()
        sim.advance(steps=300)
        out[backend] = sim.tracker("floor").force_N.copy()
        if backend == "warp":
            assert sim.backend.n_chunks == 63
    assert np.all(out["numba"][:, 2] < 0)
    assert out["warp"] == pytest.approx(out["numba"], rel=1e-6, abs=1e-6)


def test_a_step_copies_back_two_numbers(on_device, monkeypatch):
    """With separate device copies (the GPU's path) and the device rebuild, an ``advance``
    copies back per step one array of two numbers (largest move, guard flag) and per
    rebuild two arrays (bounds, pair-list size); the rest (the first move, the groups the
    system reads at the end) is the same for 150 steps as for 50."""
    import warp as wp

    monkeypatch.setattr(on_device, "copies_on_cpu", True)
    pos, rad = _small_bed(200)
    sim = _slump("warp", pos, rad)
    sim.initialise()
    to_host = wp.array.numpy
    copied = []

    def counted(self):
        out = to_host(self)
        copied.append((self is sim.backend._work["flags"], out.size))
        return out

    monkeypatch.setattr(wp.array, "numpy", counted)
    others, rebuilds = [], []
    for steps in (50, 150):
        copied.clear()
        before = sim.neighbour_rebuilds
        sim.advance(steps=steps)
        flags = [size for is_flags, size in copied if is_flags]
        assert flags == [2] * steps
        others.append(len(copied) - steps)
        rebuilds.append(sim.neighbour_rebuilds - before)
    assert others[1] - others[0] == 2 * (rebuilds[1] - rebuilds[0])
