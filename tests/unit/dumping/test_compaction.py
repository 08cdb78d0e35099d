"""Pressing the dipper fill to the thesis's porosity (hislo.dumping.compaction)."""

import math

import pytest

from hislo.dumping.compaction import THESIS_POROSITY, press_fill
from hislo.dumping.setup import settle_fill_in_dipper
from hislo.errors import InputError
from small_dumping import mini_scenario, mini_settings


@pytest.fixture(scope="module")
def mini_fill():
    sc, st = mini_scenario(), mini_settings()
    return sc, st, settle_fill_in_dipper(sc, st)


def test_table_5_2_porosity_is_not_reached_by_pressing_non_overlapping_spheres(mini_fill):
    sc, st, fill = mini_fill
    assert 0.34 < fill.porosity < 0.40  # random close packing of r = 0.10-0.15 m spheres
    res = press_fill(sc, st, fill)
    assert res.target_porosity == THESIS_POROSITY
    assert not res.reached
    # the lid carries many times the fill's weight and the porosity barely moves
    assert res.lid_force_N > 5.0 * res.fill_weight_N
    assert fill.porosity - 0.02 < res.pressed_porosity < fill.porosity + 0.005
    assert res.pressed_porosity > THESIS_POROSITY + 0.02
    # contact forces locked in: a hundred times the weight of the heaviest sphere
    m_max = sc.material.density_kg_m3 * 4 / 3 * math.pi * 0.15 ** 3
    assert res.max_contact_force_N > 100 * m_max * 9.81
    # released, the fill springs back to its own packing
    assert res.released_porosity > res.pressed_porosity - 0.005
    assert res.lid_travel_m > 0.0


def test_a_target_looser_than_the_fill_is_refused(mini_fill):
    sc, st, fill = mini_fill
    with pytest.raises(InputError, match="target_porosity"):
        press_fill(sc, st, fill, target_porosity=fill.porosity + 0.01)
    with pytest.raises(InputError, match="lid_speed_m_s"):
        press_fill(sc, st, fill, lid_speed_m_s=0.0)
