"""``hislo dem run --backend warp|numba --device cpu|cuda`` (issue 18.5).

The refusals are checked before any work (fast). The run itself (slow: Warp's CPU device
runs a kernel on one thread and the small case is bound by its per-step launches, ~2-3
min on the shared 2-vCPU AMD EPYC) is the dumping tests' 2:1 model
(tests/helpers/small_dumping.py), one pass of 5 % of the payload, through the command
line on warp: the tables are written, the run says which engine it ran on, and the
physics holds. A DEM run is chaotic (where a sphere lands differs between backends as
between seeds), so what is asserted is what holds for any realisation: after the pass
the load on the body is the weight of the rock landed in it, within 2 % (the tolerance
of the numba two-way test, tests/validation/test_cosim_dumping.py: the heap still
creeping and a few spheres rattling when the record ends).
"""

from __future__ import annotations

import csv
import json

import pytest

from hislo.cli import main

from dem_backends import HAS_WARP
from small_dumping import mini_scenario


def _scenario_file(tmp_path):
    from hislo.scenario import save_scenario

    path = tmp_path / "mini.toml"
    save_scenario(mini_scenario().with_updates({"plan.passes": 1}), path)
    return path


def test_device_cuda_needs_backend_warp(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["dem", "run", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o"),
              "--device", "cuda"])
    assert exc.value.code == 2
    text = "".join(capsys.readouterr())
    assert "--device" in text and "--backend warp" in text and "Traceback" not in text


def test_a_bad_backend_or_device_names_the_option(tmp_path, capsys):
    for option, value in (("--backend", "gpu"), ("--device", "tpu")):
        with pytest.raises(SystemExit) as exc:
            main(["dem", "run", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o"),
                  option, value])
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert option in err and value in err


def test_backend_warp_without_warp_lang_is_one_clear_error(tmp_path, capsys, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "warp" else real(name, *a))
    with pytest.raises(SystemExit) as exc:
        main(["dem", "run", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o"),
              "--backend", "warp"])
    assert exc.value.code == 2
    text = "".join(capsys.readouterr())
    assert "--backend" in text and "pip install 'hislo[gpu]'" in text
    assert "Traceback" not in text


def test_dump_settings_device_reaches_the_engine_and_keeps_old_keys():
    from hislo.dumping.settings import DumpSettings
    from hislo.dumping.setup import rock_dem_settings

    plain = DumpSettings()
    assert "device" not in plain.model_dump(mode="json")  # keys of earlier runs unchanged
    gpu = DumpSettings(backend="warp", device="cuda")
    assert gpu.model_dump(mode="json")["device"] == "cuda"
    assert DumpSettings(**gpu.model_dump(mode="json")) == gpu
    dem = rock_dem_settings(mini_scenario(), gpu, (-5, -5, -1), (5, 5, 9), record_every=10,
                            rolling=False)
    assert (dem.backend, dem.device) == ("warp", "cuda")
    with pytest.raises(ValueError, match="backend='warp'"):
        DumpSettings(device="cuda")


@pytest.mark.slow
@pytest.mark.timeout(3600)  # beyond the suite's 900 s where the 2 vCPUs are shared
@pytest.mark.skipif(not HAS_WARP, reason="warp-lang is not installed (pip install 'hislo[gpu]')")
def test_hislo_dem_run_on_warp(tmp_path, capsys):
    out = tmp_path / "run"
    main(["dem", "run", str(_scenario_file(tmp_path)), "--out", str(out), "--mass-scale",
          "0.05", "--dipper-x-fraction", "0.5", "--pass-max-s", "4", "--threads", "1",
          "--backend", "warp", "--device", "cpu", "--quiet"])
    assert "pass 1" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    assert summary["dem_backend"] == "warp" and summary["dem_device"] == "cpu"
    assert summary["provenance"]["backend"] == "warp"
    assert summary["settings"]["backend"] == "warp"
    with open(out / "passes.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1
    p = {k: float(v) for k, v in rows[0].items() if v != ""}
    assert p["mass_kg"] > 0 and p["weight_in_body_kN"] > 0.9 * p["mass_kg"] * 9.81e-3
    assert p["static_load_kN"] == pytest.approx(p["weight_in_body_kN"], rel=0.02)
    assert p["peak_dynamic_force_kN"] > 0
    assert p["peak_total_force_kN"] > p["static_load_kN"]  # the impact on top of the weight
    assert p["first_contact_s"] < p["peak_s"]
    with open(out / "force_history.csv") as f:
        assert sum(1 for _ in f) > 1000  # 1 ms samples over the pass
