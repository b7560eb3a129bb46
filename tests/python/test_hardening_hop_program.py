"""Regression tests of issue 19's defects in the C program biobiped-hop: every numeric option
is checked before the run (NaN, infinities, negative or out-of-range values, trailing
characters), and the refusal is one line on stderr naming the option and its rule, with exit
status 2 and nothing on stdout. Each failed before its fix."""
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).parents[2]
PROGRAM = ROOT / "build" / "biobiped-hop"


@pytest.fixture(scope="module")
def hop():
    if shutil.which("make") is None:
        pytest.skip("make is needed to build biobiped-hop")
    subprocess.run(["make", "-s", "--no-print-directory", "programs"], cwd=ROOT, check=True,
                   capture_output=True)

    def run(*args):
        return subprocess.run([PROGRAM, "--experiment", "3", *args], capture_output=True,
                              text=True, timeout=60)
    return run


def refused(r, fragment):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert r.stdout == "" and fragment in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1, r.stderr


@pytest.mark.parametrize("value", ["-1", "0", "1", "2"])
def test_rtol_out_of_range(hop, value):
    refused(hop("--rtol", value), f"--rtol: must be a relative tolerance in (0, 1) "
                                  f"(got '{value}')")


def test_rtol_2_message_is_not_garbled(hop):
    r = hop("--rtol", "2")
    assert "1 1" not in r.stderr and "<= 1 1" not in r.stderr


@pytest.mark.parametrize("option", ["--rtol", "--step", "--duration", "--experiment"])
@pytest.mark.parametrize("value", ["nan", "inf", "1e-3x", "1e999", "", "x"])
def test_not_a_finite_number(hop, option, value):
    refused(hop(option, value), f"{option}: expected a finite number, got '{value}'")


def test_the_model_s_finer_limits_name_the_option(hop):
    refused(hop("--rtol", "1e-20"), "--rtol: must be >= 1e-14")
    refused(hop("--step", "2"), "--step: must be <= 1 s (got 2)")
    refused(hop("--step", "1e-12"), "--step: must be >= 1e-09 s")


@pytest.mark.parametrize("value", ["-1e-4", "0"])
def test_negative_or_zero_step(hop, value):
    refused(hop("--integrator", "rk4", "--step", value),
            f"--step: must be a step in seconds > 0 (got '{value}')")


@pytest.mark.parametrize("value", ["-1", "0"])
def test_duration_not_positive(hop, value):
    refused(hop("--duration", value), f"--duration: must be a number of seconds > 0 "
                                      f"(got '{value}')")


def test_duration_beyond_the_step_budget(hop):
    refused(hop("--duration", "1e9"), "--duration: must be at most 100000 s")


@pytest.mark.parametrize("value", ["5", "-1", "2.5", "1e300"])
def test_experiment_out_of_range(hop, value):
    r = subprocess.run([PROGRAM, "--experiment", value], capture_output=True, text=True,
                       timeout=60)
    refused(r, f"--experiment: must be an experiment number 0..4 (Table III; 0: all "
               f"structures) (got '{value}')")


def test_valid_options_still_run(hop):
    for args in (("--integrator", "rk4", "--step", "1e-4"), ("--rtol", "1e-3"),
                 ("--experiment", "0", "--duration", "0.1")):
        r = hop("--duration", "0.2", *args, "--csv")
        assert r.returncode == 0 and r.stderr == "", r.stderr
        assert r.stdout.splitlines()[1].split(",")[1] == "ours"
