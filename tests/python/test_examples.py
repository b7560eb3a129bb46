"""The C examples build against an installed copy through pkg-config (``make examples``) and
print what the Python API computes."""
import math
import re
import subprocess

import pytest

from biobiped import design, presets


def test_knee_table_matches_python(examples):
    out = subprocess.run([examples / "knee_table"], check=True, capture_output=True,
                         text=True).stdout
    row = next(line for line in out.splitlines() if line.split()[:1] == ["-60"])
    values = [float(v) for v in row.split()[1:]]
    assert len(values) == 15   # tau_J, tau_M, lever for AP1..AP5
    for ap in range(1, 6):
        e = presets.vas(ap=ap, q0=math.radians(-90)).evaluate(math.radians(-60),
                                                              math.radians(66))
        tau_j, tau_m, lever = values[3 * (ap - 1): 3 * ap]
        assert tau_j == pytest.approx(float(e.tau_joint), abs=0.006)
        assert tau_m == pytest.approx(float(e.tau_motor), abs=0.06)
        assert lever == pytest.approx(1000 * float(e.lever), abs=0.06)


def test_hop_energy_example_agrees_with_python(examples):
    out = subprocess.run([examples / "hop_energy", "12", "2"], check=True,
                         capture_output=True, text=True).stdout
    energies = [float(m) for m in re.findall(r"energy\s+([\d.]+) J", out)]
    evals = int(re.search(r"LN_COBYLA: (\d+) simulations", out).group(1))
    r = design.optimize_hop_energy(4, list(design.HOP_PROBLEMS[4]), design.HOP_PROBLEMS[4],
                                   duration=2.0, maxeval=12)
    assert energies == [round(r.start_objective, 1), round(r.objective, 1)]
    assert evals == r.evaluations
    assert "constraints hold" in out
