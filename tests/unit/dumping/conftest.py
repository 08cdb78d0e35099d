"""Fixtures of the dumping tests, on the small scenario of tests/helpers/small_dumping.py."""

import pytest
from small_dumping import mini_scenario, mini_settings


@pytest.fixture(scope="session")
def mini_run(tmp_path_factory):
    """Both passes of the small scenario, run once for the session (~1 min)."""
    from hislo.dumping.runner import run_dumping

    out = tmp_path_factory.mktemp("mini_dem")
    scen = mini_scenario()
    return scen, run_dumping(scen, mini_settings(), out)


@pytest.fixture(scope="session")
def make_mini_settings():
    return mini_settings


@pytest.fixture(scope="session")
def mini_scenario_obj():
    return mini_scenario()
