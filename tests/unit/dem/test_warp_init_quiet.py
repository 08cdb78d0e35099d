"""Warp's CPU device starts without the native "no NVIDIA driver" notice (a run on the CPU
device does not need it); on a request for "cuda" Warp's own notice stays."""

import subprocess
import sys
from importlib.util import find_spec

import pytest

pytestmark = pytest.mark.skipif(find_spec("warp") is None, reason="warp-lang is not installed")

CODE = """
import sys
from hislo.dem.backends.warp.backend import _warp
print("device", _warp("cpu")[1])
print("after", file=sys.stderr)
"""


def test_cpu_device_starts_without_the_driver_notice():
    r = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert "device cpu" in r.stdout
    assert "NVIDIA CUDA driver" not in r.stderr + r.stdout
    assert "after" in r.stderr  # standard error works again after the start
