"""Issue 19's reproducers for the extension and the step API: each one a clear error or a
correct result (the calibration's, the batches' and the CLI's are in test_hardening_*.py)."""
import numpy as np
import pytest

import biobiped
from biobiped import presets


@pytest.mark.parametrize("value", [[0.0] * 4, (0.0,) * 4, 1.0, "abc", None])
def test_out_holding_a_non_array_is_a_type_error(value):
    # segfaulted: check_overlaps read the object as an array before it was checked
    with pytest.raises(TypeError, match=r"out\['tau_joint'\]: expected a numpy array"):
        presets.vas().evaluate(np.linspace(-1, 0, 4), 1.0, out={"tau_joint": value})


def test_out_non_array_beside_an_array():
    good = np.empty(4)
    with pytest.raises(TypeError, match=r"out\['tau_joint'\]"):
        presets.vas().evaluate(np.linspace(-1, 0, 4), 1.0,
                               out={"force": good, "tau_joint": [0.0] * 4})


# ---- the step API (biobiped.Simulator, _core.Simulator) --------------------------------------

import copy          # noqa: E402
import math          # noqa: E402
import os            # noqa: E402
import pickle        # noqa: E402
import signal        # noqa: E402
import threading     # noqa: E402
import time          # noqa: E402

from biobiped import Simulator, experiment, _core   # noqa: E402


def test_private_constructor_refuses_groups_outside_the_channels():
    c = experiment(3)
    with pytest.raises(ValueError, match=r"groups\[0\]: channels 1000000000"):
        _core.Simulator(c._c_fields(), c._leg_tuples(), 500.0, (("q", 10**9, 2, 3),))
    nch = len(_core.sim_channels())
    for bad in [("q", -1, 1, 1), ("q", 0, 0, 1), ("q", nch - 1, 1, 2), ("q", 0, 1), (1, 0, 1, 1),
                ("q", 0.5, 1, 1), ("q", 2**70, 1, 1)]:
        with pytest.raises((ValueError, TypeError), match=r"groups\[0\]"):
            _core.Simulator(c._c_fields(), c._leg_tuples(), 500.0, (bad,))


def test_copy_is_independent_and_resumes_bit_for_bit():
    s = Simulator(experiment(3))
    s.step(100)
    for c in (copy.copy(s), copy.deepcopy(s)):
        c.step(100)
        assert s.time == pytest.approx(0.1) and c.time == pytest.approx(0.2)
    c = copy.copy(s)
    s.step(150)
    c.step(150)
    assert np.array_equal(s.state, c.state)
    rs, rc = s.result(), c.result()
    assert np.array_equal(rs.t, rc.t) and rs.energy == rc.energy
    # the copy's rows are its own: stepping the original further leaves them as they were
    n = len(rc.t)
    s.step(50)
    assert len(c.result().t) == n and len(s.result().t) > n


def test_copy_shares_a_trajectory_safely():
    s = Simulator(experiment(3))
    t = np.linspace(0, 1, 11)
    s.set_trajectory(t, np.zeros((11, 2, 3)), 1.5)
    s.step(50)
    c = copy.copy(s)
    s.set_trajectory(None, None)          # the original drops its table; the copy keeps it
    del s
    c.step(50)
    assert math.isfinite(c.result().energy["leg"])


def test_pickle_is_refused_with_how_to_checkpoint():
    s = Simulator(experiment(3))
    with pytest.raises(TypeError, match="copy.copy"):
        pickle.dumps(s)
    with pytest.raises(TypeError, match="cannot be pickled"):
        pickle.dumps(s._sim)


@pytest.mark.parametrize("name, value", [("integrator", 2**32 + 2), ("ground_enabled", 2**32),
                                         ("mirror_legs", 2**32 + 1), ("gear_model", 2**32),
                                         ("setpoint_rule", 2**33), ("trunk_mode", 2**32 + 1),
                                         ("max_steps", 2**32 + 5), ("max_steps", 2**63),
                                         ("max_steps", -2**63 - 1)])
def test_int_fields_are_never_truncated(name, value):
    c = experiment(3)
    with pytest.raises(ValueError, match=rf"{name}: {value} is out of range"):
        setattr(c, name, value)
    # the C entry points refuse them too (a dict that bypasses SimConfig)
    with pytest.raises(ValueError, match=rf"{name}: {value} is out of range"):
        _core.sim_run({name: value}, c._leg_tuples(), 0.01, 0.0)
    with pytest.raises(ValueError, match=rf"{name}: {value} is out of range"):
        _core.Simulator({name: value}, c._leg_tuples(), 0.0, ())


def test_int_fields_take_numpy_ints():
    c = experiment(3)
    c.max_steps = np.int64(123456)
    assert c.max_steps == 123456
    assert _core.sim_run({"max_steps": np.int32(200000)}, c._leg_tuples(), 0.01, 0.0)["rc"] == 0


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_times_must_be_finite(bad):
    s = Simulator(experiment(3))
    with pytest.raises(ValueError, match="t: must be a finite time"):
        s.advance_to(bad)
    with pytest.raises(ValueError, match="t: must be a finite time"):
        s.builtin_reference(bad)
    with pytest.raises(ValueError, match="t: must be a finite time"):
        s._sim.advance(bad)
    assert s.time == 0.0


def test_step_overflow_names_n():
    s = Simulator(experiment(3))
    with pytest.raises(ValueError, match=r"n: 10\*\*400 control periods"):
        s.step(10**400)
    with pytest.raises(ValueError, match="t: a number with 401 digits is too large"):
        s.advance_to(10**400)


def test_uninitialised_simulator_says_so():
    s = Simulator.__new__(Simulator)
    for call in (s.step, s.observe, lambda: s.time, s.result):
        with pytest.raises(RuntimeError, match="not initialised"):
            call()


def test_output_memory_is_checked_before_allocating():
    with pytest.raises(ValueError, match=r"duration: 9 s at rate = 5e\+06 Hz .* GiB of "
                                         r"output, more than the limit of 8 GiB"):
        Simulator(experiment(3), rate=5e6).step(9000)
    c = experiment(3)
    with pytest.raises(ValueError, match=r"rate: 2 runs x .*GiB.*more than max_bytes"):
        biobiped.simulate_many([c] * 2, 3.0, rate=4e6, threads=1, progress=False)
    # the binding's own check, for a caller of _core that skips the Python one
    with pytest.raises(ValueError, match=r"in every run .*GiB of output, more than the limit"):
        _core.sim_run_many([(c._c_fields(), c._leg_tuples())] * 2, 3.0, 4e6, 1)
    with pytest.raises(ValueError, match="GiB of output, more than the limit"):
        biobiped.simulate(c, 10.0, rate=1e6)


def test_output_memory_limit_can_be_raised(monkeypatch):
    # the limit is the documented module constant: lowered, a small run is refused
    monkeypatch.setattr(biobiped.sim, "MAX_OUTPUT_BYTES", 1000)
    with pytest.raises(ValueError, match="more than the limit"):
        biobiped.simulate(experiment(3), 0.1, rate=500.0)
    with pytest.raises(ValueError, match="more than the limit"):
        Simulator(experiment(3), rate=500.0).step(100)
    monkeypatch.setattr(biobiped.sim, "MAX_OUTPUT_BYTES", 2**40)
    assert len(biobiped.simulate(experiment(3), 0.01, rate=500.0).t) == 6


def _interrupt_after(seconds):
    t = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    t.start()
    return t


@pytest.mark.parametrize("threads", [1, 2])
def test_ctrl_c_stops_a_batch_of_long_runs_within_a_second(threads):
    # before: the batch polled for signals only between runs (27 s for two 1000 s runs)
    timer = _interrupt_after(0.5)
    w = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            biobiped.simulate_many([experiment(3)] * 2, 1000.0, threads=threads, progress=False)
    finally:
        timer.cancel()
    assert time.perf_counter() - w < 1.5


@pytest.mark.parametrize("key, value", [("theta_desired", 1e308), ("thetadot_desired", 1e308),
                                        ("theta_desired", -2e5), ("thetadot_desired", 1e6)])
def test_demands_beyond_the_motor_range_are_refused(key, value):
    # theta_desired = 1e308 recorded u_command = inf and max_command_voltage = inf;
    # thetadot_desired = 1e308 ended in BB_ERR_STEPSIZE at t = 0.137 s without its cause
    s = Simulator(experiment(3))
    inputs = {"theta_desired": np.zeros((2, 3))}
    inputs[key] = np.full((2, 3), value)
    with pytest.raises(ValueError, match=rf"{key}\[0\]\[0\]: must lie within"):
        s.set_control(**inputs)
    s.step(20)                                   # the inputs are as they were: built-in
    assert s.result().metrics["max_command_voltage"] < 1e3
    with pytest.raises(biobiped.SimulationError, match=rf"controller raised ValueError.*{key}"):
        biobiped.simulate(experiment(3), 0.05, controller=lambda t, o: inputs)


def test_a_refused_set_control_changes_nothing():
    s = Simulator(experiment(3))
    s.set_control(theta_desired=np.full((2, 3), 0.1))
    bad = np.full((2, 3), 0.2)
    bad[1, 2] = np.inf
    with pytest.raises(ValueError):
        s.set_control(theta_desired=bad)
    s.step(10)
    assert np.all(s.observe()["theta_des"] == 0.1)
