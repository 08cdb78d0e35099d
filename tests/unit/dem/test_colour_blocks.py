"""The numba pair pass on colour blocks (forces.colour_blocks): every pair of block b ends
in block b or b + 1, the forces equal those of the per-pair store to rounding, they do not
depend on the thread count, and a bed too small to split falls back to the store."""

import numba
import numpy as np
import pytest

from hislo.dem import DemSettings, DemSystem, LinearMaterial
from hislo.dem.backends.numba_cpu.forces import MIN_BLOCKS, pair_pass
from hislo.dem.backends.numba_cpu.integration import particle_pass


def _bed(nx: int, ny: int, nz: int, seed: int = 3) -> DemSystem:
    """Spheres of 0.05 m on a jittered lattice 0.098 m apart (touching neighbours), a
    floor, gravity, random velocities; run 60 steps."""
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"),
                 axis=-1).reshape(-1, 3)
    pos = 0.098 * g + np.array([0.05, 0.05, 0.05]) + rng.uniform(-0.002, 0.002, g.shape)
    hi = 0.098 * np.array([nx, ny, nz]) + 0.5
    sim = DemSystem(DemSettings(dt_s=2e-5, gravity_m_s2=(0.0, 0.0, -9.81), skin_m=0.01,
                                domain_min_m=(-0.5, -0.5, -0.5), domain_max_m=tuple(hi),
                                rolling=True, n_threads=1, verbose=False))
    sim.add_material(LinearMaterial("rock", 2700.0, 1e6, 5e5, 0.5, damping_ratio=0.2,
                                    rolling_friction=0.05))
    sim.add_particles(pos, np.full(len(pos), 0.05), material="rock",
                      velocities_m_s=rng.normal(0.0, 0.2, pos.shape),
                      angular_velocities_rad_s=rng.normal(0.0, 2.0, pos.shape))
    sim.add_plane("floor", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), material="rock")
    sim.initialise()
    sim.advance(steps=60)
    return sim


@pytest.fixture(scope="module")
def bed():
    return _bed(8, 8, 12)


def _forces(sim: DemSystem, blocks: int, threads: int):
    """Pair plus wall forces and torques of the current state with ``blocks`` colour
    blocks (0: the per-pair store and the particle pass's gather) on ``threads``."""
    a, scr = sim.a, sim.backend.scratch
    saved = scr.pair_sweep.copy()
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(threads)
        scr.pair_sweep[:] = (blocks, threads)
        pair_pass(a.particles, a.pairs, a.params, scr.pair_block, scr.pair_sweep, False)
        particle_pass(a.particles, a.wall_slots, a.pairs, a.candidates, a.planes, a.meshes,
                      a.trackers, a.params, scr, False, False, False)
        return a.particles.force.copy(), a.particles.torque.copy()
    finally:
        scr.pair_sweep[:] = saved
        numba.set_num_threads(old)


def test_every_pair_ends_in_its_block_or_the_next(bed):
    a, scr = bed.a, bed.backend.scratch
    nb = int(scr.pair_sweep[0])
    assert nb >= MIN_BLOCKS  # a bed 12 layers high splits
    n = bed.n_particles
    blk = scr.pair_block[:nb + 1]
    assert blk[0] == 0 and blk[-1] == n and np.all(np.diff(blk) > 0)
    row, nbr = a.pairs.row[:n + 1], a.pairs.partner
    i_of = np.repeat(np.arange(n), np.diff(row))
    j = nbr[:row[n]]
    assert row[n] > 2 * n  # a bed with contacts: the check has pairs to look at
    b_i = np.searchsorted(blk, i_of, side="right") - 1
    b_j = np.searchsorted(blk, j, side="right") - 1
    assert np.all(j > i_of)
    assert np.all((b_j == b_i) | (b_j == b_i + 1))


def test_colour_blocks_give_the_stores_forces_to_rounding(bed):
    nb = int(bed.backend.scratch.pair_sweep[0])
    f_s, t_s = _forces(bed, 0, 1)
    f_c, t_c = _forces(bed, nb, 1)
    assert np.abs(f_s).max() > 1.0  # the contacts push
    # the same terms summed in another order: a few units in the last place
    assert np.abs(f_c - f_s).max() <= 1e-12 * np.abs(f_s).max()
    assert np.abs(t_c - t_s).max() <= 1e-12 * np.abs(t_s).max()


def test_colour_blocks_do_not_depend_on_the_thread_count(bed):
    nb = int(bed.backend.scratch.pair_sweep[0])
    f1, t1 = _forces(bed, nb, 1)
    f2, t2 = _forces(bed, nb, 2)
    np.testing.assert_array_equal(f1, f2)  # the blocks fix the order of every sum
    np.testing.assert_array_equal(t1, t2)


def test_a_bed_too_small_to_split_uses_the_store():
    sim = _bed(4, 4, 2)  # 32 spheres: a block would hold a large share of the pairs
    assert int(sim.backend.scratch.pair_sweep[0]) == 0
    f_s, _ = _forces(sim, 0, 1)
    assert np.isfinite(f_s).all() and np.abs(f_s).max() > 0.0
