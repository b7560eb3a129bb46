"""Shared fixtures of the Python test suite."""
import faulthandler
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))  # for `import reference`

# Plots are written to files only.
os.environ.setdefault("MPLBACKEND", "Agg")

# Every test has a time bound, so that a bug fails fast instead of slowing the suite down:
# TIME_LIMIT seconds of wall time (BB_TEST_TIMEOUT overrides it; @pytest.mark.timeout(s) sets
# a test's own). The alarm raises in the test, and the C runs see it within 0.1 s, as they see
# Ctrl-C; should a C call never return, faulthandler ends the process a minute later with
# every thread's traceback.
TIME_LIMIT = float(os.environ.get("BB_TEST_TIMEOUT", "120"))


class TestTimeout(Exception):
    """A test ran over its time bound."""


def pytest_configure(config):
    config.addinivalue_line("markers", "timeout(seconds): this test's time bound "
                            "(default conftest.TIME_LIMIT)")


@pytest.fixture(autouse=True)
def _time_bound(request):
    marker = request.node.get_closest_marker("timeout")
    limit = float(marker.args[0]) if marker else TIME_LIMIT
    if threading.current_thread() is not threading.main_thread() or limit <= 0:
        yield
        return

    def expired(signum, frame):
        raise TestTimeout(f"{request.node.nodeid}: over its time bound of {limit:g} s")

    old = signal.signal(signal.SIGALRM, expired)
    faulthandler.dump_traceback_later(limit + 60, exit=True)
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        faulthandler.cancel_dump_traceback_later()
        signal.signal(signal.SIGALRM, old)


@pytest.fixture
def rng():
    return np.random.default_rng(20121007)


def random_mono_params(rng, motor=True):
    """A random monoarticular geometry with |fixed| and |attach| well apart."""
    while True:
        rp, ra = rng.uniform(0.02, 0.3), rng.uniform(0.01, 0.1)
        if abs(rp - ra) > 0.005:
            break
    ap, aa = rng.uniform(-np.pi, np.pi, 2)
    p = dict(k=rng.uniform(100, 50000), fixed=(rp * np.cos(ap), rp * np.sin(ap)),
             attach=(ra * np.cos(aa), ra * np.sin(aa)), q0=rng.uniform(-np.pi, np.pi))
    if motor:
        p["r_m"] = rng.uniform(0.002, 0.05)
    return p


def random_biart_params(rng):
    rp, ra, ro = rng.uniform(0.02, 0.08), rng.uniform(0.02, 0.08), rng.uniform(0.2, 0.4)
    a = rng.uniform(-np.pi, np.pi, 3)
    return dict(k=rng.uniform(100, 50000), fixed=(rp * np.cos(a[0]), rp * np.sin(a[0])),
                offset=(ro * np.cos(a[1]), ro * np.sin(a[1])),
                attach=(ra * np.cos(a[2]), ra * np.sin(a[2])),
                q0=tuple(rng.uniform(-np.pi, np.pi, 2)))


@pytest.fixture(scope="module")
def examples():
    """The C examples, built as `make examples` builds them (against a staging install):
    their folder, build/examples."""
    if shutil.which("make") is None or shutil.which("pkg-config") is None:
        pytest.skip("make and pkg-config are needed to build the C examples")
    root = pathlib.Path(__file__).parents[2]
    subprocess.run(["make", "-s", "--no-print-directory", "examples"], cwd=root, check=True,
                   capture_output=True)
    return root / "build" / "examples"
