"""Shared fixtures of the Python test suite."""
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))  # for `import reference`

# Plots are written to files only.
os.environ.setdefault("MPLBACKEND", "Agg")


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
