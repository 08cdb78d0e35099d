"""The same sweep table from the serial, processes and dask executors."""

import math

import pyarrow.parquet as pq
import pytest

from hislo.study.case import RunSettings, stage_status
from hislo.scenario import default_scenario
from hislo.study.spaces import grid
from hislo.study.sweep import run_sweep

pytest.importorskip("distributed")


# Every executor runs a case with single-threaded BLAS (study.executors.run_case), so the
# tables agree to the last bits as a rule; but a fresh worker process can still round one
# figure in its last bit differently from the parent (seen once in CI, 2026-12-17: the
# dask table's loading_a_w_x_m_s2 0.8967782655041637 against 0.8967782655041636, not
# reproduced since). The tables must hold under any rounding: floats to 1e-12 relative,
# everything else exactly.
RTOL = 1e-12


def _comparable(table: dict, expected: bool = False) -> dict:
    """NaN -> None so that tables compare cell by cell (NaN != NaN); the floats of the
    ``expected`` table as pytest.approx (RTOL)."""
    def cell(v):
        if isinstance(v, float):
            if math.isnan(v):
                return None
            return pytest.approx(v, rel=RTOL, abs=1e-300) if expected else v
        return v
    return {k: [cell(v) for v in col] for k, col in table.items()}


def _csv_cells(path, expected: bool = False) -> list[list]:
    """The CSV's cells, numbers as floats (those of the ``expected`` file as
    pytest.approx, RTOL) and the rest as text."""
    import csv

    rows = []
    for row in csv.reader(path.read_text().splitlines()):
        cells = []
        for c in row:
            try:
                x = float(c)
            except ValueError:
                cells.append(c)
                continue
            if math.isnan(x):
                cells.append(None)
            else:
                cells.append(pytest.approx(x, rel=RTOL, abs=1e-300) if expected else x)
        rows.append(cells)
    return rows


def _upto() -> str:
    """The deepest stage installed (the table must agree whatever it holds)."""
    status = stage_status()
    return "exposure" if all(v is None for v in status.values()) else "impact"


def test_same_table_from_every_executor(tmp_path):
    sp = grid({"dump_height_m": ["7.33", "5.5", "4.5"], "sub_passes": ["0", "1"]})
    settings = RunSettings(impact_model="momentum-flux", upto=_upto(), sample_rate_hz=500.0)
    base = default_scenario()
    tables = {}
    for ex in ("serial", "processes", "dask"):
        res = run_sweep(sp, base, settings, executor=ex, workers=2, out_dir=tmp_path / ex,
                        progress=False)
        assert res.computed == 6
        tables[ex] = pq.read_table(tmp_path / ex / "results.parquet").to_pydict()
        assert _csv_cells(tmp_path / ex / "results.csv") == \
            _csv_cells(tmp_path / "serial" / "results.csv", expected=True)
    assert tables["serial"]["status"] == ["ok"] * 4 + ["invalid"] * 2  # 4.5 m < 5.3913 m
    assert _comparable(tables["processes"]) == _comparable(tables["serial"], expected=True)
    assert _comparable(tables["dask"]) == _comparable(tables["serial"], expected=True)


def test_cli_sweep_with_dask_writes_csv_and_parquet(tmp_path):
    from hislo.cli import main

    out = tmp_path / "sw"
    main(["sweep", "--grid", "dump_height_m=7.33,6.33,5.5", "--grid", "sub_passes=0,1,2",
          "--impact", "momentum-flux", "--upto", "impact", "--executor", "dask",
          "--workers", "2", "--quiet", "--out", str(out)])
    t = pq.read_table(out / "results.parquet").to_pydict()
    assert t["dump_height_m"] == [7.33] * 3 + [6.33] * 3 + [5.5] * 3
    assert t["sub_passes"] == [0, 1, 2] * 3
    assert t["status"] == ["ok"] * 9
    assert (out / "results.csv").read_text().splitlines()[0].startswith(
        "case,dump_height_m,sub_passes,status,peak_dynamic_force_kN")


def test_existing_dask_scheduler_is_used_and_left_running(tmp_path):
    from distributed import Client, LocalCluster

    sp = grid({"sub_passes": ["0", "1", "2"]})
    settings = RunSettings(impact_model="momentum-flux", upto="impact", sample_rate_hz=500.0)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        res = run_sweep(sp, default_scenario(), settings, executor="dask",
                        scheduler=cluster.scheduler_address, progress=False)
        assert res.columns["status"] == ["ok"] * 3
        with Client(cluster) as client:  # hislo closed its client, not the cluster
            assert len(client.scheduler_info()["workers"]) == 1
    serial = run_sweep(sp, default_scenario(), settings, progress=False)
    assert _comparable(res.columns) == _comparable(serial.columns, expected=True)
