"""Property tests (hypothesis) of the four structures (issue 10).

For random valid structures of all four kinds, from BioBiped1's scale down to subnormal
geometry and up to the limits of tendon.h (10 m, k = 1e9 N/m, r_m = 1 m, rest angles of one
turn, the shortest tendon length 1e-7 m), and random inputs within the documented ranges (any
finite joint angle for a tendon; motor angles, b-SEA angles and rates up to 1e5):
- every output is finite, for a point, an array and a grid;
- one point, an array and a grid give the same bits;
- threads=1 and threads=None (the default, several threads on large calls) give the same bits;
- out= arrays receive the same bits as fresh outputs, and are the arrays returned.
"Valid" is what the constructors accept: a draw they refuse is discarded.

Profiles: by default (``make test``) each test runs a few dozen derandomized examples, a few
seconds in all. ``BIOBIPED_HYPOTHESIS=long`` runs 50 times as many, with random seeds and
hypothesis' example database, for a longer search:

    BIOBIPED_HYPOTHESIS=long .venv/bin/python -m pytest -q tests/python/test_properties.py
"""
import math
import os
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import biobiped as bb

LONG = os.environ.get("BIOBIPED_HYPOTHESIS", "") == "long"

# The documented ranges (include/biobiped/tendon.h, docs/parameters.md).
MIN_LENGTH, MAX_LENGTH, MAX_STIFFNESS, MAX_DAMPING = 1e-7, 10.0, 1e9, 1e6
MAX_PULLEY, MAX_REST_ANGLE, MAX_ANGLE, MAX_RATE = 1.0, 2 * math.pi, 1e5, 1e5


def profile(examples):
    """``examples`` examples by default, 50 times as many under BIOBIPED_HYPOTHESIS=long."""
    return settings(max_examples=examples * (50 if LONG else 1), deadline=None,
                    derandomize=not LONG, database=None if not LONG else settings().database,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                           HealthCheck.data_too_large])


# ---- strategies ---------------------------------------------------------------------------

def scaled(lo, hi, edges=()):
    """Floats in [lo, hi], with the edges and a log-uniform part so that tiny values occur."""
    parts = [st.floats(lo, hi), st.sampled_from([lo, hi, *edges])]
    if lo >= 0 and hi > 0:
        parts.append(st.integers(-320, int(math.log10(hi))).map(lambda e: min(hi, 10.0 ** e)))
    return st.one_of(*parts)


stiffness = scaled(0.0, MAX_STIFFNESS, (5e-324, 15000.0))
pulley = scaled(0.0, MAX_PULLEY, (5e-324, 0.042))
rest_angle = scaled(-MAX_REST_ANGLE, MAX_REST_ANGLE, (0.0, 1e-300, -1.0472))


@st.composite
def point(draw, scale=None):
    """A point at most 10 m from its joint: a radius on a log scale (or 0) and a direction."""
    r = draw(scale if scale is not None else st.one_of(
        st.sampled_from([0.0, 5e-324, MIN_LENGTH, 0.0364, 0.15, MAX_LENGTH]),
        st.floats(0.0, MAX_LENGTH),
        st.integers(-320, 0).map(lambda e: 10.0 ** e)))
    a = draw(st.floats(-math.pi, math.pi))
    return (r * math.cos(a), r * math.sin(a))


@st.composite
def mono_params(draw, motor=True):
    """A monoarticular geometry; half the draws sit near the shortest length 1e-7 m."""
    fixed = draw(point())
    if draw(st.booleans()):
        attach = draw(point())
    else:
        rp = math.hypot(*fixed)
        gap = MIN_LENGTH * draw(st.floats(1.01, 1e6))
        ra = rp + gap if rp - gap < 0 or draw(st.booleans()) else rp - gap
        attach = draw(point(st.just(min(ra, MAX_LENGTH))))
    p = dict(k=draw(stiffness), fixed=fixed, attach=attach, q0=draw(rest_angle))
    if motor:
        p["r_m"] = draw(pulley)
    return p


@st.composite
def biart_params(draw):
    """A biarticular geometry: free draws, or circles just MIN_LENGTH apart."""
    fixed, offset = draw(point()), draw(point())
    if draw(st.booleans()):
        attach = draw(point())
    else:
        rp, rd = math.hypot(*fixed), math.hypot(*offset)
        gap = MIN_LENGTH * draw(st.floats(1.01, 1e6))
        ra = rd - rp - gap if rd - rp - gap > 0 else rp - rd - gap
        assume(0 <= ra <= MAX_LENGTH)
        attach = draw(point(st.just(ra)))
    return dict(k=draw(stiffness), fixed=fixed, offset=offset, attach=attach,
                q0=(draw(rest_angle), draw(rest_angle)))


def build(cls, params):
    """The structure, or the draw is discarded when the constructor refuses it."""
    try:
        return cls(**params)
    except ValueError:
        assume(False)


@st.composite
def structure(draw, kinds=("usea", "passive", "biart", "bsea")):
    kind = draw(st.sampled_from(kinds))
    if kind == "usea":
        return kind, build(bb.USEA, draw(mono_params()))
    if kind == "passive":
        return kind, build(bb.Passive, draw(mono_params(motor=False)))
    if kind == "biart":
        return kind, build(bb.Biarticular, draw(biart_params()))
    return kind, build(bb.BSEA, dict(k=draw(stiffness), d=draw(scaled(0.0, MAX_DAMPING))))


any_angle = st.one_of(st.floats(-4.0, 4.0), st.floats(allow_nan=False, allow_infinity=False),
                      st.sampled_from([0.0, -0.0, 5e-324, 1e-300, math.pi, 1e5, -1e300]))
motor_angle = st.one_of(st.floats(-4.0, 4.0), st.floats(-MAX_ANGLE, MAX_ANGLE),
                        st.sampled_from([0.0, -0.0, 5e-324, -MAX_ANGLE, MAX_ANGLE]))
rate = st.one_of(st.floats(-20.0, 20.0), st.floats(-MAX_RATE, MAX_RATE))


def inputs(kind, n):
    """Strategies for the n values of each evaluate() argument of a kind."""
    arr = lambda s: st.lists(s, min_size=n, max_size=n).map(np.array)  # noqa: E731
    if kind == "usea":
        return (arr(any_angle), arr(motor_angle))
    if kind == "passive":
        return (arr(any_angle),)
    if kind == "biart":
        return (arr(any_angle), arr(any_angle))
    return (arr(motor_angle), arr(motor_angle), arr(rate), arr(rate))


def outputs_of(kind):
    names = {"usea": ("length", "elongation", "force", "lever", "moment_arm", "tau_joint",
                      "tau_motor", "dtau_joint_dq", "dtau_joint_dtheta", "dtau_motor_dq",
                      "dtau_motor_dtheta", "lever_vector"),
             "passive": ("length", "elongation", "force", "lever", "moment_arm", "tau_joint",
                         "dtau_joint_dq", "lever_vector"),
             "biart": ("length", "elongation", "force", "lever", "moment_arm", "tau_joint",
                       "stiffness"),
             "bsea": ("tau_joint", "tau_motor", "dtau_joint_dq", "dtau_joint_dtheta")}
    return names[kind]


def bits(a):
    """The float64 bits of an array, so that -0.0 and +0.0 differ."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def same_bits(a, b):
    return np.shape(a) == np.shape(b) and np.array_equal(bits(a), bits(b))


# ---- properties ---------------------------------------------------------------------------

@profile(60)
@given(st.data())
def test_point_array_and_grid_agree_and_are_finite(data):
    kind, s = data.draw(structure())
    names = outputs_of(kind)
    n = data.draw(st.integers(1, 12))
    args = [data.draw(x) for x in inputs(kind, n)]
    arr = s.evaluate(*args, outputs=names)
    for name in names:
        assert np.all(np.isfinite(arr[name])), (kind, s, name)
    # One point at a time, against the array.
    for i in range(n):
        one = s.evaluate(*[a[i] for a in args], outputs=names)
        for name in names:
            assert same_bits(one[name], arr[name][i]), (kind, s, name, i)
    # A grid: the outer product of the first two inputs (the grid kernel), against points.
    if kind != "bsea":
        a0 = args[0]
        a1 = args[1] if len(args) > 1 else None
        if a1 is None:
            return
        grid = s.evaluate(a0[:, None], a1[None, :], outputs=names)
        for i in range(n):
            for j in range(n):
                one = s.evaluate(a0[i], a1[j], outputs=names)
                for name in names:
                    assert np.all(np.isfinite(grid[name][i, j]))
                    assert same_bits(one[name], grid[name][i, j]), (kind, s, name, i, j)


@profile(8)
@given(st.data())
def test_threads_agree_bit_for_bit(data):
    """Calls large enough to use several threads (>= 131,072 points) against one thread."""
    kind, s = data.draw(structure())
    names = outputs_of(kind)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    scale = data.draw(st.sampled_from([1.0, 4.0, MAX_ANGLE]))
    if kind == "bsea":
        args = [rng.uniform(-scale, scale, 140_000) for _ in range(2)] + \
               [rng.uniform(-MAX_RATE, MAX_RATE, 140_000) for _ in range(2)]
    else:
        # A grid (the grid kernel) and a scattered call (the scattered one).
        args = [rng.uniform(-scale, scale, 400)[:, None], rng.uniform(-scale, scale, 400)[None, :]]
        if kind == "passive":
            args = [rng.uniform(-scale, scale, 140_000)]
    one = s.evaluate(*args, outputs=names, threads=1)
    many = s.evaluate(*args, outputs=names, threads=None)
    two = s.evaluate(*args, outputs=names, threads=2)
    for name in names:
        assert np.all(np.isfinite(one[name])), (kind, name)
        assert same_bits(one[name], many[name]) and same_bits(one[name], two[name]), (kind, name)
    if kind in ("usea", "biart"):
        flat = [np.broadcast_to(a, (400, 400)).ravel() for a in args]
        sc = s.evaluate(*flat, outputs=names, threads=None)
        for name in names:
            want = one[name].reshape(sc[name].shape)
            assert same_bits(sc[name], want), (kind, name)


@profile(40)
@given(st.data())
def test_out_arrays_receive_the_fresh_bits(data):
    kind, s = data.draw(structure())
    names = outputs_of(kind)
    chosen = tuple(data.draw(st.lists(st.sampled_from(names), min_size=1, unique=True)))
    n = data.draw(st.integers(1, 40))
    args = [data.draw(x) for x in inputs(kind, n)]
    fresh = s.evaluate(*args, outputs=chosen)
    layout = data.draw(st.sampled_from(["C", "F", "strided"]))
    out = {}
    for name in chosen:
        shape = fresh[name].shape
        if layout == "strided":
            big = np.full(shape + (2,), np.nan)
            out[name] = big[..., 0]           # every other element of a larger array
        else:
            out[name] = np.full(shape, np.nan, order=layout)
    got = s.evaluate(*args, outputs=chosen, out=out)
    for name in chosen:
        assert got[name] is out[name], name
        assert same_bits(out[name], fresh[name]), (kind, name, layout)


@profile(30)
@given(st.data())
def test_accepted_parameters_are_within_the_documented_ranges(data):
    """Whatever the constructors accept lies in the ranges (and so evaluates finitely)."""
    raw = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0.0, 5e-324, 1e-200, MAX_LENGTH, MAX_STIFFNESS, 1e308]))
    pt = st.tuples(raw, raw)
    kind = data.draw(st.sampled_from(["usea", "biart", "bsea"]))
    try:
        if kind == "usea":
            s = bb.USEA(k=data.draw(raw), r_m=data.draw(raw), fixed=data.draw(pt),
                        attach=data.draw(pt), q0=data.draw(raw))
        elif kind == "biart":
            s = bb.Biarticular(k=data.draw(raw), fixed=data.draw(pt), offset=data.draw(pt),
                               attach=data.draw(pt), q0=data.draw(pt))
        else:
            s = bb.BSEA(k=data.draw(raw), d=data.draw(raw))
    except ValueError as e:
        # A refusal names the class and the parameter.
        assert re.match(r"(USEA|Biarticular|BSEA)\.(k|d|r_m|fixed|attach|offset|q0)\b", str(e)), e
        return
    p = s.params()
    assert 0 <= p["k"] <= MAX_STIFFNESS
    if kind == "bsea":
        assert 0 <= p["d"] <= MAX_DAMPING
        return
    radii = [math.hypot(*p[f]) for f in ("fixed", "attach", "offset") if f in p]
    assert all(r <= MAX_LENGTH for r in radii)
    q0 = p["q0"] if isinstance(p["q0"], tuple) else (p["q0"],)
    assert all(abs(a) <= MAX_REST_ANGLE for a in q0)
    if kind == "usea":
        assert 0 <= p["r_m"] <= MAX_PULLEY
        assert abs(radii[0] - radii[1]) >= MIN_LENGTH
    e = s.evaluate(np.array([0.0, 1.0, -2.5, 1e300]), np.array([0.0, 0.5, -1.0, 3.0]))
    for name in e.keys():
        assert np.all(np.isfinite(e[name])), name


def test_issue_10_examples_are_refused():
    """Defects 3 and 4 of issue 10: accepted before, NaN or inf at evaluation."""
    bad = [(bb.USEA, dict(k=1e4, r_m=0.01, fixed=(0, 0), attach=(1e-200, 0), q0=0)),
           (bb.Passive, dict(k=1e4, fixed=(1e-170, 0), attach=(0, 2e-170), q0=0)),
           (bb.Biarticular, dict(k=1e4, fixed=(1e-200, 0), offset=(0, 0), attach=(0, 0),
                                 q0=(0, 0))),
           (bb.USEA, dict(k=1e4, r_m=1e308, fixed=(0.035, 0.15), attach=(0.05, 0.05), q0=0)),
           (bb.BSEA, dict(k=1e308, d=0.2))]
    for cls, p in bad:
        with pytest.raises(ValueError) as e:
            cls(**p)
        assert re.match(r"(USEA|Passive|Biarticular|BSEA)\.(fixed|r_m|k)\b", str(e.value)), e.value


# ---- the step API and the batches (issue 19) -------------------------------------------------
#
# Random sequences of calls on a Simulator, with control inputs from the ordinary to the
# absurd (NaN, inf, 1e308, subnormals): every call either succeeds or raises ValueError,
# TypeError or SimulationError; after each one the time never went back, and the state, the
# observation and the metrics are finite. Batches: every slot is its config's simulate(), bit
# for bit, on one thread or two, and a bad config fails in its slot only.

import copy as _copy   # noqa: E402

from biobiped import Simulator, SimulationError   # noqa: E402

_STEP_ERRORS = (ValueError, TypeError, SimulationError)
odd_float = st.one_of(st.floats(-3.0, 3.0), st.sampled_from(
    [0.0, 5e-324, -5e-324, 1e-300, 1e308, -1e308, math.inf, -math.inf, math.nan, 40.0, -40.0]))
control_array = st.one_of(st.none(), st.lists(odd_float, min_size=6, max_size=6).map(
    lambda v: np.array(v).reshape(2, 3)))
step_op = st.one_of(
    st.tuples(st.just("step"), st.integers(-2, 30)),
    st.tuples(st.just("advance"), odd_float),
    st.tuples(st.just("control"), st.tuples(control_array, control_array, control_array,
                                            st.booleans())),
    st.tuples(st.just("stop"), odd_float),
    st.tuples(st.just("reference"), odd_float),
    st.tuples(st.just("copy"), st.none()),
    st.tuples(st.just("reset"), st.none()))


def _finite_view(sim):
    obs = sim.observe()
    for k, v in obs.items():
        if k in ("theta_des", "thetadot_des"):   # NaN for a motor on a voltage (documented)
            v = np.nan_to_num(v, nan=0.0, posinf=np.inf, neginf=-np.inf)
        assert np.all(np.isfinite(v)), f"observe()[{k!r}] not finite at t = {sim.time}"
    assert np.all(np.isfinite(sim.state))
    m = sim.result().metrics
    for k, v in m.items():
        assert np.all(np.isfinite(v)), f"metrics[{k!r}] = {v} not finite at t = {sim.time}"


@profile(20)
@given(st.sampled_from([1, 3, 4]), st.lists(step_op, min_size=1, max_size=8))
def test_step_api_survives_any_call_sequence(n, ops):
    sim = Simulator(bb.experiment(n), rate=200.0)
    for op, arg in ops:
        before = sim.time
        try:
            if op == "step":
                sim.step(arg)
            elif op == "advance":
                sim.advance_to(sim.time + (arg if math.isnan(arg) or abs(arg) < 1 else 0.01))
            elif op == "control":
                v, th, thd, interp = arg
                sim.set_control(voltage=v, theta_desired=th, thetadot_desired=thd,
                                interpolate=interp)
            elif op == "stop":
                sim.set_stop(arg)
            elif op == "reference":
                th, thd = sim.builtin_reference(arg)
                assert np.all(np.isfinite(th)) and np.all(np.isfinite(thd))
            elif op == "copy":
                sim = _copy.copy(sim)
            elif op == "reset":
                sim.reset()
                before = 0.0
        except _STEP_ERRORS:
            pass
        assert sim.time >= before
        _finite_view(sim)


@profile(10)
@given(st.lists(st.integers(1, 40), min_size=1, max_size=6))
def test_stepping_in_any_increments_is_one_long_call(chunks):
    total = sum(chunks)
    cfg = bb.experiment(4)
    one = bb.simulate(cfg, total * 1e-3, rate=0.0)
    sim = Simulator(cfg, rate=0.0, stop=total * 1e-3)
    for k in chunks:
        sim.step(k)
    res = sim.result()
    assert np.array_equal(res.x_end, one.x_end)
    assert res.metrics["energy_leg"] == one.metrics["energy_leg"]


int_value = st.one_of(st.integers(-5, 5), st.integers(-2**70, 2**70),
                      st.sampled_from([2**31 - 1, 2**31, -2**31, -2**31 - 1, 2**32 + 2, 2**63]))


@profile(30)
@given(st.sampled_from(["integrator", "ground_enabled", "mirror_legs", "gear_model",
                        "setpoint_rule", "trunk_mode", "max_steps"]), int_value)
def test_int_fields_are_kept_or_refused_never_truncated(name, value):
    cfg = bb.experiment(3)
    try:
        setattr(cfg, name, value)
    except ValueError as e:
        assert not -2**31 <= value < 2**31 and name in str(e)
        return
    assert getattr(cfg, name) == value
    try:
        bb.simulate(cfg, 0.002, rate=0.0)
    except (ValueError, SimulationError) as e:   # a value the model refuses, by its name
        assert isinstance(e, SimulationError) or str(e).split(":")[0] in bb.sim.FIELDS, e


@profile(8)
@given(st.lists(st.tuples(st.sampled_from([0, 1, 2, 3, 4]), st.sampled_from(
    [None, ("kp", 0.0), ("kp", 1e3), ("h_max", -1.0), ("max_steps", 3)])), min_size=1,
    max_size=5), st.sampled_from([1, 2]))
def test_batch_slots_are_each_configs_own_run(items, threads):
    cfgs = []
    for n, change in items:
        c = bb.experiment(n)
        if change is not None:
            name, value = change
            setattr(c, name, np.full((2, 3), value) if name == "kp" else value)
        cfgs.append(c)
    out = bb.simulate_many(cfgs, 0.02, threads=threads, progress=False)
    assert len(out) == len(cfgs)
    for c, r in zip(cfgs, out):
        try:
            ref = bb.simulate(c, 0.02, rate=0.0)
        except (ValueError, SimulationError) as e:
            assert isinstance(r, SimulationError), f"{c}: {e} alone, {r} in the batch"
            continue
        assert not isinstance(r, Exception), r
        assert np.array_equal(r.x_end, ref.x_end)
        assert r.metrics["energy_leg"] == ref.metrics["energy_leg"]
