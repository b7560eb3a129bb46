"""The Python structures against the plain-numpy reference, and the evaluate() contract.

Mirrors csrc/core/bb_tendon.c and csrc/pyext/py_engine.c: agreement with tests/python/reference.py
over random geometries, broadcasting and input kinds, out=/outputs=, errors, leaks, the GIL.
"""
import gc
import sys
import threading
import time
import tracemalloc

import numpy as np
import pytest

import biobiped as bb
import reference as ref
from conftest import random_biart_params, random_mono_params

USEA_OUT = ("length", "elongation", "force", "lever", "moment_arm", "tau_joint", "tau_motor",
            "dtau_joint_dq", "dtau_joint_dtheta", "dtau_motor_dq", "dtau_motor_dtheta")
PASSIVE_OUT = ("length", "elongation", "force", "lever", "moment_arm", "tau_joint",
               "dtau_joint_dq")
BIART_OUT = ("length", "elongation", "force", "lever", "moment_arm", "tau_joint", "stiffness")


def scale_of(name, params, r):
    """The natural magnitude of an output, for relative comparisons."""
    a = np.hypot(*params["attach"])
    k = params["k"]
    rm = params.get("r_m", 0.0)
    L = np.max(r["length"])
    return {"length": L, "elongation": L, "force": k * L, "lever": L, "lever_vector": L,
            "moment_arm": L, "tau_joint": k * L * L, "tau_motor": k * L * max(rm, 1e-3),
            "stiffness": k * L * L}.get(name, k * (a + rm + L) ** 2)


# ---- agreement with the reference -----------------------------------------------------------

def test_usea_matches_reference(rng):
    worst = 0.0
    for _ in range(60):
        p = random_mono_params(rng)
        q = rng.uniform(-np.pi, np.pi, 500)
        th = rng.uniform(-2 * np.pi, 2 * np.pi, 500)
        got = bb.USEA(**p).evaluate(q, th, outputs=USEA_OUT + ("lever_vector",))
        want = ref.mono(p["k"], p["r_m"], p["fixed"], p["attach"], p["q0"], q, th)
        # Away from the slack boundary, where rounding of dl can flip the branch.
        ok = np.abs(want["elongation"]) > 1e-9
        for name in USEA_OUT + ("lever_vector",):
            g, w = getattr(got, name), want[name]
            assert g.shape == w.shape, name
            err = np.max(np.abs(g - w)[ok]) / scale_of(name, p, want)
            worst = max(worst, err)
            assert err <= 1e-12, (name, err)
    print(f"largest relative difference from the numpy reference: {worst:.2e}")


def test_passive_matches_reference(rng):
    for _ in range(60):
        p = random_mono_params(rng, motor=False)
        q = rng.uniform(-np.pi, np.pi, 500)
        got = bb.Passive(**p).evaluate(q)
        want = ref.mono(p["k"], 0.0, p["fixed"], p["attach"], p["q0"], q)
        ok = np.abs(want["elongation"]) > 1e-9
        assert set(got.keys()) == set(PASSIVE_OUT)
        for name in PASSIVE_OUT:
            err = np.max(np.abs(getattr(got, name) - want[name])[ok]) / scale_of(name, p, want)
            assert err <= 1e-12, (name, err)


def test_biarticular_matches_reference(rng):
    for _ in range(60):
        p = random_biart_params(rng)
        q1, q2 = rng.uniform(-np.pi, np.pi, (2, 500))
        got = bb.Biarticular(**p).evaluate(q1, q2)
        want = ref.biarticular(p["k"], p["fixed"], p["offset"], p["attach"], p["q0"], q1, q2)
        ok = np.abs(want["elongation"]) > 1e-9
        for name in BIART_OUT:
            g, w = getattr(got, name), want[name]
            assert g.shape == w.shape, name
            err = np.max(np.abs(g - w)[ok]) / scale_of(name, p, want)
            assert err <= 1e-12, (name, err)
        assert np.array_equal(got.stiffness[..., 0, 1], got.stiffness[..., 1, 0])


def test_bsea_matches_reference(rng):
    s = bb.BSEA(280.0, 0.2)
    q, th, qd, td = rng.uniform(-1, 1, (4, 100))
    got = s.evaluate(q, th, qd, td)
    want = ref.bsea(280.0, 0.2, q, th, qd, td)
    for name in want:
        np.testing.assert_allclose(getattr(got, name), want[name], rtol=1e-14, atol=1e-12)


def test_slack_is_exact_zero_and_rest_is_exact(rng):
    nslack = ntaut = 0
    for _ in range(20):
        p = random_mono_params(rng)
        s = bb.USEA(**p)
        e = s.evaluate(rng.uniform(-np.pi, np.pi, 2000), rng.uniform(-0.1, 0.1, 2000))
        slack = e.elongation <= 0
        nslack += slack.sum()
        ntaut += (~slack).sum()
        for name in ("force", "tau_joint", "tau_motor", "dtau_joint_dq", "dtau_joint_dtheta",
                     "dtau_motor_dq", "dtau_motor_dtheta"):
            v = getattr(e, name)[slack]
            assert np.all(v == 0.0) and not np.any(np.signbit(v)), name
        r = s.evaluate(p["q0"], 0.0)
        assert r.elongation == 0.0 and r.tau_joint == 0.0
        assert s.rest_length == float(r.length)
    assert nslack > 1000 and ntaut > 1000


def test_moment_arm_is_lever_length(rng):
    p = random_mono_params(rng)
    e = bb.USEA(**p).evaluate(rng.uniform(-3, 3, 1000), 0.0, outputs=("lever", "moment_arm"))
    np.testing.assert_allclose(np.abs(e.moment_arm), e.lever, rtol=0, atol=1e-15)


# ---- broadcasting and input kinds -------------------------------------------------------------

@pytest.fixture
def vas():
    return bb.presets.vas()


def test_scalars_give_0d_arrays(vas):
    e = vas.evaluate(-0.5, 1.0)
    assert e.shape == ()
    assert isinstance(e.tau_joint, np.ndarray) and e.tau_joint.shape == ()
    assert e.tau_joint.dtype == np.float64


def test_grid_equals_scattered(vas, rng):
    q = rng.uniform(-1.6, 0.1, 37)
    th = rng.uniform(0, 1.6, 300)
    g1 = vas.evaluate(q[:, None], th[None, :])
    g2 = vas.evaluate(q[None, :], th[:, None])   # transposed grid
    qq, tt = np.meshgrid(q, th, indexing="ij")
    s = vas.evaluate(qq.ravel(), tt.ravel())
    for name in USEA_OUT:
        assert np.array_equal(getattr(g1, name), getattr(s, name).reshape(37, 300)), name
        assert np.array_equal(getattr(g2, name), getattr(s, name).reshape(37, 300).T), name
    b = bb.presets.gas()
    q2 = rng.uniform(-0.6, 0.6, 41)
    g = b.evaluate(q[:, None], q2)
    s = b.evaluate(np.repeat(q, 41), np.tile(q2, 37))
    for name in BIART_OUT:
        a1, a2 = getattr(g, name), getattr(s, name)
        assert np.array_equal(a1.reshape(a2.shape), a2), name


def test_input_kinds_agree(vas, rng):
    q = rng.uniform(-1.5, 0, (6, 5))
    th = rng.uniform(0, 1.5, (6, 5))
    want = vas.evaluate(q, th).tau_joint
    variants = [
        (q.tolist(), th.tolist()),                              # lists
        (np.asfortranarray(q), np.asfortranarray(th)),          # Fortran order
        (np.ascontiguousarray(np.repeat(q, 2, 1))[:, ::2], th),  # non-contiguous
        (q[::-1][::-1], th.T.copy().T),                           # views
    ]
    for a, b in variants:
        np.testing.assert_array_equal(vas.evaluate(a, b).tau_joint, want)
    got32 = vas.evaluate(q.astype(np.float32), th.astype(np.float32)).tau_joint
    assert got32.dtype == np.float64
    np.testing.assert_array_equal(got32, vas.evaluate(q.astype(np.float32).astype(float),
                                                      th.astype(np.float32).astype(float)).tau_joint)
    # ints and numpy scalars
    assert vas.evaluate(-1, 2).tau_joint == vas.evaluate(-1.0, 2.0).tau_joint
    assert vas.evaluate(np.float64(-0.5), np.float32(1.0)).tau_joint == vas.evaluate(-0.5, 1.0).tau_joint
    # big-endian input
    be = q.astype(">f8")
    np.testing.assert_array_equal(vas.evaluate(be, th).tau_joint, want)


def test_general_broadcasting(vas, rng):
    q = rng.uniform(-1.5, 0, (3, 1, 4))
    th = rng.uniform(0, 1.5, (5, 1))
    e = vas.evaluate(q, th)
    assert e.shape == (3, 5, 4)
    qq, tt = np.broadcast_arrays(q, th)
    np.testing.assert_array_equal(e.tau_joint, vas.evaluate(qq.copy(), tt.copy()).tau_joint)
    b = bb.presets.gas()
    e = b.evaluate(q, th)
    assert e.tau_joint.shape == (3, 5, 4, 2) and e.stiffness.shape == (3, 5, 4, 2, 2)


def test_empty_arrays(vas):
    e = vas.evaluate(np.empty(0), 1.0)
    assert e.shape == (0,) and e.tau_joint.shape == (0,)
    e = vas.evaluate(np.empty((0, 3)), np.empty(3))
    assert e.tau_joint.shape == (0, 3)
    e = bb.presets.gas().evaluate(np.empty(0), np.empty(0))
    assert e.stiffness.shape == (0, 2, 2)


def test_inputs_not_modified(vas, rng):
    q = rng.uniform(-1.5, 0, 100)
    th = rng.uniform(0, 1.5, 100)
    q0, th0 = q.copy(), th.copy()
    vas.evaluate(q, th)
    vas.evaluate(q[:, None], th)
    assert np.array_equal(q, q0) and np.array_equal(th, th0)


def test_outputs_and_out(vas, rng):
    q = rng.uniform(-1.5, 0, (4, 50))
    th = rng.uniform(0, 1.5, 50)
    full = vas.evaluate(q, th)
    e = vas.evaluate(q, th, outputs=("tau_joint", "force"))
    assert sorted(e.keys()) == ["force", "tau_joint"]
    e = vas.evaluate(q, th, outputs="tau_motor")
    assert list(e.keys()) == ["tau_motor"]
    buf = np.full((4, 50), np.nan)
    e = vas.evaluate(q, th, out={"tau_joint": buf})
    assert e.tau_joint is buf and list(e.keys()) == ["tau_joint"]
    np.testing.assert_array_equal(buf, full.tau_joint)
    # A non-contiguous out array is filled through a temporary.
    big = np.full((4, 100), np.nan)
    e = vas.evaluate(q, th, out={"force": big[:, ::2]})
    np.testing.assert_array_equal(big[:, ::2], full.force)
    assert np.isnan(big[:, 1::2]).all()
    # Vector outputs into a caller's (..., 2) array.
    lv = np.empty((4, 50, 2))
    vas.evaluate(q, th, outputs=("lever",), out={"lever_vector": lv})
    np.testing.assert_allclose(np.hypot(lv[..., 0], lv[..., 1]), full.lever, atol=1e-15)
    st = np.empty((50, 2, 2))
    b = bb.presets.gas()
    b.evaluate(q[0], th, out={"stiffness": st})
    np.testing.assert_array_equal(st, b.evaluate(q[0], th).stiffness)


def test_evaluation_object(vas):
    e = vas.evaluate([-0.5, -0.2], 1.0)
    assert "tau_joint" in e and "nope" not in e
    assert e["force"] is e.force
    assert len(e) == 11 and set(e.keys()) == set(USEA_OUT)
    assert "Evaluation(shape=(2,)" in repr(e)
    with pytest.raises(KeyError, match="not among the computed outputs"):
        e["lever_vector"]
    with pytest.raises(AttributeError):
        e.lever_vector
    assert isinstance(e.as_dict(), dict)


# ---- errors ------------------------------------------------------------------------------

def test_bad_inputs_raise(vas):
    with pytest.raises(TypeError, match="q: expected"):
        vas.evaluate("abc", 1.0)
    with pytest.raises(TypeError, match="theta: expected"):
        vas.evaluate(0.0, None)
    with pytest.raises(TypeError, match="q: expected real numbers"):
        vas.evaluate(np.array([1j]), 1.0)
    with pytest.raises(ValueError, match="q: must be finite"):
        vas.evaluate([0.0, np.nan], 1.0)
    with pytest.raises(ValueError, match="theta: must be finite"):
        vas.evaluate(0.0, float("inf"))
    with pytest.raises(ValueError, match="cannot be broadcast"):
        vas.evaluate(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="outputs: 'torque' is not an output of USEA"):
        vas.evaluate(0.0, 0.0, outputs=("torque",))
    with pytest.raises(ValueError, match="is not an output of Passive"):
        bb.presets.pl().evaluate(0.0, outputs=("tau_motor",))
    with pytest.raises(TypeError, match="outputs: expected an iterable"):
        vas.evaluate(0.0, 0.0, outputs=3)
    with pytest.raises(TypeError, match="out: expected a dict"):
        vas.evaluate(0.0, 0.0, out=[np.empty(())])
    with pytest.raises(TypeError, match=r"out\['tau_joint'\]: must be a float64"):
        vas.evaluate(np.zeros(3), 0.0, out={"tau_joint": np.empty(3, np.float32)})
    with pytest.raises(ValueError, match=r"out\['tau_joint'\]: must have shape \(3,\)"):
        vas.evaluate(np.zeros(3), 0.0, out={"tau_joint": np.empty(4)})
    ro = np.empty(3)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        vas.evaluate(np.zeros(3), 0.0, out={"tau_joint": ro})
    with pytest.raises(TypeError, match="missing required argument 'q'"):
        vas.evaluate()
    with pytest.raises(TypeError, match="unexpected keyword argument 'qq'"):
        vas.evaluate(qq=1.0)
    with pytest.raises(TypeError, match="no motor angle"):
        bb.presets.pl().evaluate(0.0, 1.0)
    with pytest.raises(TypeError, match="missing required argument 'q2'"):
        bb.presets.gas().evaluate(0.0)


def test_bad_parameters_raise_and_leave_object_unchanged():
    good = dict(k=15e3, r_m=0.03, fixed=(0.035, 0.15), attach=(0.05, 0.05), q0=-1.0)
    with pytest.raises(ValueError, match=r"USEA\.k: must be >= 0"):
        bb.USEA(**{**good, "k": -1})
    with pytest.raises(ValueError, match=r"USEA\.r_m: must be >= 0"):
        bb.USEA(**{**good, "r_m": -0.01})
    with pytest.raises(ValueError, match=r"USEA\.fixed: both components must be finite"):
        bb.USEA(**{**good, "fixed": (np.nan, 0.1)})
    with pytest.raises(ValueError, match=r"USEA\.attach: expected a pair"):
        bb.USEA(**{**good, "attach": (1.0, 2.0, 3.0)})
    with pytest.raises(TypeError, match=r"USEA\.k: expected a real number, got str"):
        bb.USEA(**{**good, "k": "stiff"})
    with pytest.raises(ValueError, match="zero length"):
        bb.USEA(**{**good, "attach": (0.15, 0.035)})
    with pytest.raises(ValueError, match=r"Biarticular\..*zero length"):
        bb.Biarticular(8e3, (-0.03, 0.02), (0, -0.05), (-0.034, -0.012), (0, 0))
    with pytest.raises(ValueError, match=r"BSEA\.d: must be >= 0"):
        bb.BSEA(280, -1)
    s = bb.USEA(**good)
    with pytest.raises(ValueError, match=r"USEA\.k"):
        s.k = float("nan")
    with pytest.raises(ValueError, match="zero length"):
        s.attach = (0.15, 0.035)
    assert s.params() == bb.USEA(**good).params()
    p = bb.presets.pl()
    with pytest.raises(ValueError, match="no motor pulley"):
        p.r_m = 0.1
    with pytest.raises(AttributeError):
        del s.k


def test_parameters_are_editable_and_copyable():
    import copy
    import pickle
    s = bb.presets.vas()
    s.k = 20e3
    assert s.k == 20e3
    s2 = s.replace(q0=-0.5)
    assert s2.q0 == -0.5 and s.q0 != -0.5 and s2.k == 20e3
    assert pickle.loads(pickle.dumps(s)) == s
    assert copy.deepcopy(s) == s
    with pytest.raises(TypeError, match="unknown parameter"):
        s.replace(stiffness=1.0)
    b = bb.presets.gas()
    assert pickle.loads(pickle.dumps(b)) == b
    assert "Biarticular(k=8000" in repr(b)


# ---- resources ---------------------------------------------------------------------------

def test_repeated_calls_do_not_leak(vas):
    q = np.linspace(-1.5, 0, 100)
    th = np.linspace(0, 1.5, 100)
    out = {"tau_joint": np.empty(100)}
    refs = (sys.getrefcount(q), sys.getrefcount(th), sys.getrefcount(out["tau_joint"]))
    b = bb.presets.gas()

    def work():
        vas.evaluate(q, th)
        vas.evaluate(q[:, None], th)
        vas.evaluate(q, 1.0, out=out)
        b.evaluate(q, th)
        try:
            vas.evaluate(q, [np.nan])
        except ValueError:
            pass

    for _ in range(200):
        work()
    gc.collect()
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for _ in range(2000):
        work()
    gc.collect()
    grown = tracemalloc.get_traced_memory()[0] - before
    tracemalloc.stop()
    assert grown < 64 * 1024, f"{grown} bytes still allocated after 2000 rounds"
    assert (sys.getrefcount(q), sys.getrefcount(th), sys.getrefcount(out["tau_joint"])) == refs


def test_threads_give_the_same_numbers(vas, rng):
    q = rng.uniform(-1.6, 0.1, 300_000)
    th = rng.uniform(0, 1.6, 300_000)
    one = vas.evaluate(q, th, threads=1)
    for t in (None, 2, 3):
        many = vas.evaluate(q, th, threads=t)
        for name in USEA_OUT:
            assert np.array_equal(getattr(many, name), getattr(one, name)), (t, name)
    g1 = vas.evaluate(q[:700, None], th[None, :600], threads=1)
    g2 = vas.evaluate(q[:700, None], th[None, :600], threads=2)
    gt = vas.evaluate(q[None, :700], th[:600, None], threads=2)      # transposed grid
    assert np.array_equal(g1.tau_joint, g2.tau_joint)
    assert np.array_equal(gt.tau_joint, g1.tau_joint.T)
    b = bb.presets.gas()
    assert np.array_equal(b.evaluate(q, th, threads=1).stiffness, b.evaluate(q, th, threads=2).stiffness)
    with pytest.raises(ValueError, match="threads: expected None or an int >= 1"):
        vas.evaluate(q[:10], th[:10], threads=-1)


def test_gil_is_released(vas):
    n = 4_000_000
    q = np.linspace(-1.5, 0, n)
    done = threading.Event()
    started = threading.Event()

    def worker():
        started.set()
        vas.evaluate(q, 1.0)
        done.set()

    t = threading.Thread(target=worker)
    ticks = 0
    t.start()
    started.wait()
    t0 = time.perf_counter()
    while not done.is_set():
        ticks += 1
    elapsed = time.perf_counter() - t0
    t.join()
    # With the GIL held for the whole C loop the main thread could not count at all.
    assert elapsed > 0.005 and ticks > 1000, (elapsed, ticks)
