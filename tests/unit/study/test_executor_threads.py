"""Every case runs with single-threaded BLAS, scipy's own OpenBLAS included, even in a
process that has not imported scipy.linalg yet (the first case of a fresh worker): a
two-way case's coupled truck does its linear algebra with scipy, and two threads sum in
another order than one (the same seed gave other numbers on the serial executor than
on the processes executor before)."""

import os
import subprocess
import sys

CHILD = """
import sys
from hislo.study.executors import run_case

def threads(_):
    import scipy.linalg  # loaded inside the case, as a case's first import would be
    from threadpoolctl import threadpool_info
    return sorted({i["num_threads"] for i in threadpool_info()
                   if i["internal_api"] in ("openblas", "mkl", "blis")})

assert "scipy.linalg" not in sys.modules
print(run_case(threads, None)["value"])
"""


def test_blas_is_single_threaded_inside_a_case_of_a_fresh_process():
    out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True,
                         check=True, env={**os.environ, "OPENBLAS_NUM_THREADS": "2"})
    assert out.stdout.strip() == "[1]", out.stdout + out.stderr
