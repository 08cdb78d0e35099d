"""Thread-count choice of the CPU backend (hislo.dem.backends.threads)."""

import os

import pytest

from hislo.dem.backends import threads as T


def _chooser(ncpu, fixed=None, available=8):
    c = T.ThreadChooser(fixed, available)
    c._ncpu = ncpu
    c._tick = 100
    return c


def _sample(t_s, cpu_s, busy_jiffies, nice_jiffies=0):
    return (t_s, cpu_s, (busy_jiffies, nice_jiffies))


def test_fixed_count_is_kept_and_capped():
    assert _chooser(2, fixed=1).threads() == 1
    assert _chooser(2, fixed=16, available=4).threads() == 4


@pytest.mark.parametrize("others_cores, expected", [(0.0, 2), (0.3, 2), (0.7, 1), (1.0, 1),
                                                    (2.0, 1)])
def test_adaptive_count_gives_up_cores_other_processes_use(others_cores, expected, monkeypatch):
    c = _chooser(2)
    # 1 s of wall clock; this process used 1.0 CPU-s, the others ``others_cores`` cores
    samples = iter([_sample(0.0, 0.0, 0), _sample(1.0, 1.0, int(100 * (1.0 + others_cores)))])
    monkeypatch.setattr(c, "_sample", lambda: next(samples))
    assert c.threads() == 2  # first call: nothing measured yet, all cores
    assert c.threads() == expected
    assert c.history == [2, expected]


def test_others_busy_excludes_own_cpu_time_and_niced_processes():
    c = _chooser(2)
    last = _sample(0.0, 0.0, 0, 0)
    now = _sample(2.0, 3.0, 400, 200)  # 4 busy CPU-s, 3 of them ours; 2 CPU-s at nice > 0
    if os.getpriority(os.PRIO_PROCESS, 0) == 0:
        assert c.others_busy_cores(now, last) == pytest.approx(0.5)


def test_openmp_environment_set_by_the_user_wins(monkeypatch):
    monkeypatch.setenv("OMP_WAIT_POLICY", "ACTIVE")
    monkeypatch.delenv("GOMP_SPINCOUNT", raising=False)
    T.configure_openmp("bounded")
    assert os.environ["OMP_WAIT_POLICY"] == "ACTIVE"
    assert "GOMP_SPINCOUNT" not in os.environ


def test_bounded_wait_sets_the_spin_count(monkeypatch):
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    monkeypatch.delenv("GOMP_SPINCOUNT", raising=False)
    T.configure_openmp("bounded")
    assert os.environ["GOMP_SPINCOUNT"] == T.BOUNDED_SPIN_COUNT
    monkeypatch.delenv("GOMP_SPINCOUNT")
    T.configure_openmp("passive")
    assert os.environ["OMP_WAIT_POLICY"] == "PASSIVE"


def test_proc_stat_is_read_on_linux():
    if not os.path.exists("/proc/stat"):
        pytest.skip("no /proc/stat")
    busy, nice = T._busy_jiffies()
    assert busy > 0 and nice >= 0
