"""hislo.dem.warmup: after the warm-up a dumping pass compiles nothing more (numba), so a
long run can say "compiling the DEM engine" before it and be right; engine_is_cached reads
numba's cache index."""

import json
import subprocess
import sys
import textwrap

import os
from pathlib import Path

from hislo.dem import DemSettings
from hislo.dem.warmup import engine_is_cached, warm_up_engine

ROOT = Path(__file__).resolve().parents[3]

# a fresh interpreter: what it has compiled or loaded is only what it ran
SCRIPT = "EXAMPLE = %r\n" % str(ROOT / "examples" / "thesis.toml") + textwrap.dedent("""
    import json
    from numba.core.registry import CPUDispatcher
    from hislo.dem import DemSettings
    from hislo.dem.warmup import warm_up_engine
    from hislo.dem.backends.numba_cpu import driver, forces, integration, neighbours, trackers

    def compiled():
        return {f"{m.__name__.rsplit('.', 1)[-1]}.{k}": len(d.overloads)
                for m in (driver, forces, integration, neighbours, trackers)
                for k, d in vars(m).items() if isinstance(d, CPUDispatcher)}

    warm_up_engine(DemSettings(dt_s=1e-5, n_threads=1))
    before = compiled()
    from hislo.dumping.runner import run_dumping
    from hislo.dumping.settings import DumpSettings
    from hislo.scenario import load_scenario
    scen = load_scenario(EXAMPLE).with_updates({"plan.passes": 1})
    run_dumping(scen, DumpSettings(mass_scale=0.02, pass_max_s=0.5, n_threads=1), None)
    print(json.dumps({"before": before, "after": compiled()}))
""")


def test_a_dumping_pass_after_the_warm_up_compiles_nothing_more():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         check=True, timeout=900).stdout
    got = json.loads(out.strip().splitlines()[-1])
    before, after = got["before"], got["after"]
    # the warm-up compiled (or loaded from the cache) the entry points Python calls: the
    # time loop (its callees compiled into it) and the mesh placement ...
    for name in ("driver.run_steps", "integration.apply_poses"):
        assert before[name] == 1, name
    # ... and the pass, with its fill, body, dipper, door and trackers, added none
    assert after == before


def test_engine_is_cached_reads_numbas_cache_index(tmp_path):
    warm_up_engine(DemSettings(dt_s=1e-5, n_threads=1))  # compiled here: the index written
    assert engine_is_cached("numba") is True
    assert engine_is_cached("warp") is None  # not told for other backends
    code = "from hislo.dem.warmup import engine_is_cached; print(engine_is_cached('numba'))"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "empty")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=env, timeout=300).stdout
    assert out.strip().splitlines()[-1] == "False"
