"""Parameter spaces: grid, Latin hypercube, CSV of cases, Monte Carlo."""

import numpy as np
import pytest

from hislo.errors import DataFileError, InputError
from hislo.study import spaces


def test_grid_is_full_factorial_first_field_slowest():
    sp = spaces.grid({"dump_height_m": ["7.33", "6.33", "4.9"], "sub_passes": ["0", "1", "2"]})
    assert len(sp) == 9
    assert sp.fields == ("plan.dump_height_m", "plan.sub_passes")
    assert sp.cases[0] == {"plan.dump_height_m": 7.33, "plan.sub_passes": 0}
    assert sp.cases[1] == {"plan.dump_height_m": 7.33, "plan.sub_passes": 1}
    assert sp.cases[-1] == {"plan.dump_height_m": 4.9, "plan.sub_passes": 2}
    assert isinstance(sp.cases[0]["plan.sub_passes"], int)
    assert sp.columns() == {"plan.dump_height_m": "dump_height_m", "plan.sub_passes": "sub_passes"}


def test_values_with_units_are_converted_to_si():
    sp = spaces.grid({"plan.dump_height_m": ["24 ft"]})
    assert sp.cases[0]["plan.dump_height_m"] == pytest.approx(24 * 0.3048, rel=1e-12)


def test_unknown_field_gets_a_hint():
    with pytest.raises(InputError, match="did you mean 'dump_height_m'"):
        spaces.grid({"dump_heigth_m": ["5"]})


def test_integer_field_rejects_fraction():
    with pytest.raises(InputError, match="plan.sub_passes"):
        spaces.grid({"sub_passes": ["1.5"]})


def test_parse_grid_option():
    assert spaces.parse_grid_option("dump_height_m=7.33, 6.33,4.9") == \
        ("dump_height_m", ["7.33", "6.33", "4.9"])
    with pytest.raises(InputError):
        spaces.parse_grid_option("dump_height_m")


def test_latin_hypercube_one_sample_per_stratum_and_reproducible():
    sp = spaces.latin_hypercube({"dump_height_m": (4.9, 7.33)}, 10, seed=3)
    h = np.array([c["plan.dump_height_m"] for c in sp.cases])
    strata = np.floor((h - 4.9) / (7.33 - 4.9) * 10).astype(int)
    assert sorted(strata) == list(range(10))
    again = spaces.latin_hypercube({"dump_height_m": (4.9, 7.33)}, 10, seed=3)
    assert again.cases == sp.cases
    other = spaces.latin_hypercube({"dump_height_m": (4.9, 7.33)}, 10, seed=4)
    assert other.cases != sp.cases


def test_latin_hypercube_rounds_integer_fields():
    sp = spaces.latin_hypercube({"sub_passes": (0, 3)}, 8, seed=1)
    assert all(isinstance(c["plan.sub_passes"], int) and 0 <= c["plan.sub_passes"] <= 3
               for c in sp.cases)


def test_cases_from_csv(tmp_path):
    f = tmp_path / "cases.csv"
    f.write_text("dump_height_m,plan.sub_passes\n7.33,0\n4.9,2\n")
    sp = spaces.cases_from_csv(f)
    assert sp.cases == ({"plan.dump_height_m": 7.33, "plan.sub_passes": 0},
                        {"plan.dump_height_m": 4.9, "plan.sub_passes": 2})


def test_cases_from_csv_names_row_and_column(tmp_path):
    f = tmp_path / "cases.csv"
    f.write_text("dump_height_m,sub_passes\n7.33,0\n4.9,two\n")
    with pytest.raises(DataFileError, match=r"row 3, column plan.sub_passes"):
        spaces.cases_from_csv(f)
    f.write_text("dump_hieght_m\n7.33\n")
    with pytest.raises(DataFileError, match="header"):
        spaces.cases_from_csv(f)


def test_monte_carlo_reproducible_and_within_ranges():
    sp = spaces.monte_carlo(n=200, seed=7)
    eps = np.array([c["plan.dump_duration_s"] for c in sp.cases])
    assert eps.min() >= 1.1 and eps.max() <= 1.5  # thesis section 4.1 range
    rho = np.array([c["material.density_kg_m3"] for c in sp.cases])
    assert abs(rho.mean() - 2700) < 4 * 135 / np.sqrt(200)
    assert spaces.monte_carlo(n=200, seed=7).cases == sp.cases


def test_monte_carlo_parsing_and_restriction():
    name, spec = spaces.parse_distribution_option("material.porosity=triangular:0.3,0.35,0.45")
    assert name == "material.porosity" and spec == ("triangular", 0.3, 0.35, 0.45)
    with pytest.raises(InputError, match="distribution"):
        spaces.parse_distribution_option("material.porosity=weibull:1,2")
    with pytest.raises(InputError, match="material or the dumping plan"):
        spaces.monte_carlo({"truck.empty_mass_kg": ("normal", 1e5, 1e3)}, n=3)
    with pytest.raises(InputError, match="LOW <= HIGH"):
        spaces.monte_carlo({"plan.dump_duration_s": ("uniform", 1.5, 1.1)}, n=3)
