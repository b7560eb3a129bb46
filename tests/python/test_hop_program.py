"""The C program biobiped-hop (csrc/tools/biobiped-hop.c): a labelled table by default,
``--no-header``, and machine-readable ``--csv`` and ``--json`` that carry the same numbers as
the Python simulator (issue 10, defect 7)."""
import csv
import io
import json
import pathlib
import shutil
import subprocess

import pytest

import biobiped
from biobiped.sim import PAPER_TABLE5

ROOT = pathlib.Path(__file__).parents[2]
PROGRAM = ROOT / "build" / "biobiped-hop"
DURATION = "1"
COLUMNS = ["experiment", "source", "hip_J", "knee_J", "ankle_J", "leg_J", "duty_factor",
           "ground_clearance_m", "hop_height_m", "steps", "realtime_factor"]


@pytest.fixture(scope="module")
def hop():
    if shutil.which("make") is None:
        pytest.skip("make is needed to build biobiped-hop")
    subprocess.run(["make", "-s", "--no-print-directory", "programs"], cwd=ROOT, check=True,
                   capture_output=True)

    def run(*args, check=True):
        r = subprocess.run([PROGRAM, *args], capture_output=True, text=True, timeout=120)
        if check:
            assert r.returncode == 0, r.stderr
        return r
    return run


@pytest.fixture(scope="module")
def python_run3():
    """Experiment 3 for the same duration in Python, metrics only like the program."""
    return biobiped.simulate(biobiped.experiment(3), float(DURATION), rate=0.0, progress=False)


def test_header_is_the_default(hop):
    lines = hop("--experiment", "3", "--duration", DURATION).stdout.splitlines()
    assert len(lines) == 3
    assert lines[0].split()[:3] == ["exp", "hip", "[J]"] and "leg [J]" in lines[0]
    assert lines[1].split()[:2] == ["3", "ours"] and lines[2].split()[:2] == ["3", "paper"]
    # --header, the old opt-in, still gives the same table; --no-header drops the labels.
    assert hop("--experiment", "3", "--duration", DURATION, "--header").stdout.splitlines()[0] \
        == lines[0]
    bare = hop("--experiment", "3", "--duration", DURATION, "--no-header").stdout.splitlines()
    assert [line.split()[:2] for line in bare] == [["3", "ours"], ["3", "paper"]]


def test_json_has_the_python_simulator_numbers(hop, python_run3):
    s = json.loads(hop("--experiment", "3", "--duration", DURATION, "--json").stdout)
    want = python_run3.summary()
    # The same model and integrator: the C program and Python agree bit for bit (JSON keeps 17
    # significant digits, enough to round-trip a double).
    assert s["energy_J"] == want["energy_J"]
    for key in ("duty_factor", "ground_clearance_m", "hop_height_m", "flights", "peak_grf_bw",
                "mean_peak_grf_bw", "max_voltage_V", "max_command_voltage_V", "steps",
                "rejected_steps", "experiment", "duration_s"):
        assert s[key] == want[key], key
    assert s["simulated_s"] == pytest.approx(1.0, abs=1e-12)
    assert s["realtime_factor"] > 0
    assert s["paper"] == PAPER_TABLE5[3]


def test_json_without_ground_or_paper_uses_null(hop):
    s = json.loads(hop("--experiment", "1", "--duration", "0.2", "--json").stdout)
    assert s["duty_factor"] is None and s["ground_clearance_m"] is None
    assert s["paper"] == PAPER_TABLE5[1]
    s0 = json.loads(hop("--experiment", "0", "--duration", "0.2", "--json").stdout)
    assert s0["paper"] is None and s0["duty_factor"] is not None


def test_csv_rows(hop, python_run3):
    out = hop("--experiment", "3", "--duration", DURATION, "--csv").stdout
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0] == COLUMNS
    ours, paper = (dict(zip(COLUMNS, r)) for r in rows[1:])
    assert len(rows) == 3 and ours["source"] == "ours" and paper["source"] == "paper"
    e = python_run3.energy
    for joint in ("hip", "knee", "ankle", "leg"):
        assert float(ours[joint + "_J"]) == e[joint]
        assert float(paper[joint + "_J"]) == PAPER_TABLE5[3][joint]
    assert float(ours["duty_factor"]) == python_run3.duty_factor
    assert int(ours["steps"]) == python_run3.metrics["nsteps"]
    assert paper["steps"] == "" and float(paper["ground_clearance_m"]) == 0.13
    # Without the header line only the two data rows remain (the real-time factor, last,
    # is a timing and differs from run to run).
    bare = hop("--experiment", "3", "--duration", DURATION, "--csv", "--no-header").stdout
    assert [r[:10] for r in csv.reader(io.StringIO(bare))] == [r[:10] for r in rows[1:]]


def test_bad_options(hop):
    r = hop("--experiment", "3", "--csv", "--json", check=False)
    assert r.returncode == 2 and "--csv, --json: choose one" in r.stderr and r.stdout == ""
    r = hop("--experiment", "3", "--xml", check=False)
    assert r.returncode == 2 and "unknown option '--xml'" in r.stderr
    assert "--no-header" in hop("--help").stdout
