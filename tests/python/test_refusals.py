"""Regression tests of issue 10's defects 2, 5 and 7 (the API side): outputs that share memory,
objects never set up, and smaller refusals. Each failed before its fix."""
import pickle
import subprocess
import sys

import numpy as np
import pytest

import biobiped as bb
from biobiped import _core, presets, structures
from biobiped.cli import main

Q = np.linspace(-1.0, 0.0, 4)


# ---- defect 2: out= arrays that share memory -------------------------------------------------

def test_the_same_array_for_two_outputs_is_refused():
    a = np.zeros(4)
    with pytest.raises(ValueError, match=r"out\['force'\] and out\['tau_joint'\]|"
                                         r"out\['tau_joint'\] and out\['force'\]"):
        presets.vas().evaluate(Q, 1.0, out={"tau_joint": a, "force": a})
    assert not a.any()                   # refused before anything was written


def test_partly_overlapping_views_are_refused():
    b = np.zeros(8)
    with pytest.raises(ValueError, match="share memory"):
        presets.vas().evaluate(Q, 1.0, out={"tau_joint": b[:4], "force": b[1:5]})
    g = np.zeros((2, 4, 2))
    with pytest.raises(ValueError, match=r"out\['lever'\] and out\['tau_joint'\]"):
        presets.gas().evaluate(Q, 0.1, out={"lever": g[0], "tau_joint": g[0, ::-1]})
    m = np.zeros((4, 2))
    with pytest.raises(ValueError, match="share memory"):
        presets.pl().evaluate(Q, out={"lever_vector": m, "force": m[:, 1]})


def test_disjoint_views_of_one_buffer_are_fine():
    vas = presets.vas()
    fresh = vas.evaluate(Q, 1.0)
    buf = np.zeros(8)
    e = vas.evaluate(Q, 1.0, out={"tau_joint": buf[::2], "force": buf[1::2]})
    np.testing.assert_array_equal(buf[::2], fresh.tau_joint)
    np.testing.assert_array_equal(buf[1::2], fresh.force)
    assert e.tau_joint.base is buf or np.shares_memory(e.tau_joint, buf)
    two = np.zeros((4, 2))
    vas.evaluate(Q, 1.0, out={"tau_joint": two[:, 0], "tau_motor": two[:, 1]})
    np.testing.assert_array_equal(two, np.stack([fresh.tau_joint, fresh.tau_motor], axis=1))


def test_an_output_that_aliases_an_input_is_correct():
    vas = presets.vas()
    q = np.linspace(-1.4, 0.2, 1000)
    want = vas.evaluate(q, 0.9)
    same = q.copy()
    vas.evaluate(same, 0.9, out={"tau_joint": same})          # written over its own input
    np.testing.assert_array_equal(same, want.tau_joint)
    th = np.full(1000, 0.9)
    vas.evaluate(q, th, out={"force": th})
    np.testing.assert_array_equal(th, want.force)
    # partly overlapping an input: the input is read as it was
    buf = np.concatenate([q, [0.0]])
    vas.evaluate(buf[:-1], 0.9, out={"elongation": buf[1:]})
    np.testing.assert_array_equal(buf[1:], want.elongation)
    # a grid whose axis is overwritten by its output
    axis = np.linspace(-1.0, 0.0, 5)
    grid = np.zeros((5, 5))
    want_grid = vas.evaluate(axis[:, None], axis[None, :]).force
    vas.evaluate(axis[:, None], axis[None, :], out={"force": grid})
    np.testing.assert_array_equal(grid, want_grid)


def test_leg_outputs_are_fresh_and_inputs_unchanged():
    leg = presets.leg(0)
    q = np.array([[0.1, -0.6, 0.1]] * 3)
    th = np.array([[0.2, 0.9, 0.5]] * 3)
    keep = q.copy(), th.copy()
    e = leg.evaluate(q, th)
    for name in e.keys():
        assert not np.shares_memory(e[name], q) and not np.shares_memory(e[name], th)
        for other in e.keys():
            if other != name:
                assert not np.shares_memory(e[name], e[other])
    np.testing.assert_array_equal(q, keep[0])
    np.testing.assert_array_equal(th, keep[1])
    with pytest.raises(TypeError):
        leg.evaluate(q, th, out={"tau_joint": np.zeros((3, 3))})   # Leg takes no out=


# ---- defect 5: objects never set up ---------------------------------------------------------

@pytest.mark.parametrize("core, args", [(_core._Mono, (0.1, 0.2)), (_core._Biart, (0.1, 0.2)),
                                        (_core._BSEA, (0.1, 0.2))])
def test_an_object_made_by_new_alone_refuses_to_evaluate(core, args):
    obj = core.__new__(core)
    with pytest.raises(ValueError, match="never set up"):
        obj.evaluate(*args)


def test_a_subclass_that_skips_init_refuses_to_evaluate_and_to_join_a_leg():
    class Lazy(bb.USEA):
        def __init__(self):
            pass                                   # no super().__init__

    lazy = Lazy()
    with pytest.raises(ValueError, match="Lazy was never set up"):
        lazy.evaluate(0.1, 0.2)
    with pytest.raises(ValueError, match=r"Leg\.vas: .*never set up"):
        bb.Leg(vas=lazy).evaluate(np.zeros(3), np.zeros(3))
    from biobiped import design
    with pytest.raises(ValueError, match=r"^structure: .*never set up"):
        design.fit_torque_curve(lazy, Q, np.zeros(4), ["k"], {"k": (0.0, 1e4)}, theta=0.5)


class _Tampered:
    """A pickle whose state bypasses the constructor: cls.__new__(cls) and nothing else."""

    def __init__(self, cls):
        self.cls = cls

    def __reduce__(self):
        return (self.cls.__new__, (self.cls,))


@pytest.mark.parametrize("cls", [bb.USEA, bb.Passive, bb.Biarticular, bb.BSEA])
def test_a_tampered_pickle_refuses_to_evaluate(cls):
    obj = pickle.loads(pickle.dumps(_Tampered(cls)))
    assert type(obj) is cls
    args = (0.1,) if cls is bb.Passive else (0.1, 0.2)
    with pytest.raises(ValueError, match="never set up"):
        obj.evaluate(*args)
    # parameters tampered with are refused by the constructor, as ever
    name = {bb.BSEA: "glil", bb.USEA: "vas", bb.Passive: "pl", bb.Biarticular: "gas"}[cls]
    params = presets.structure(name).params()
    params["k"] = float("nan")
    with pytest.raises(ValueError, match=r"\.k:"):
        pickle.loads(pickle.dumps(_TamperedParams(cls, params)))


class _TamperedParams:
    def __init__(self, cls, params):
        self.cls, self.params = cls, params

    def __reduce__(self):
        return (structures._rebuild, (self.cls, self.params))


def test_objects_that_were_set_up_still_work_after_a_failed_change():
    vas = presets.vas()
    with pytest.raises(ValueError):
        vas.k = -1.0
    assert np.isfinite(vas.evaluate(0.1, 0.2).tau_joint)


# ---- defect 7: smaller refusals -------------------------------------------------------------

def test_leg_evaluate_names_the_argument():
    leg = presets.leg(0)
    with pytest.raises(TypeError, match=r"^q: expected real numbers"):
        leg.evaluate(["a", "b", "c"], np.zeros(3))
    with pytest.raises(TypeError, match=r"^theta: expected real numbers"):
        leg.evaluate(np.zeros(3), [1, "x", 2])
    with pytest.raises(TypeError, match=r"^qdot:"):
        leg.evaluate(np.zeros(3), np.zeros(3), qdot="fast")


def test_leg_evaluate_refuses_complex_input_like_the_structures():
    leg = presets.leg(0)
    with pytest.raises(TypeError, match="q"):
        presets.vas().evaluate(np.array([0.1 + 0.2j]), 0.1)
    with pytest.raises(TypeError, match=r"^q: .*complex"):
        leg.evaluate(np.array([0.1, -0.5 + 1j, 0.0]), np.zeros(3))
    with pytest.raises(TypeError, match=r"^thetadot: .*complex"):
        leg.evaluate(np.zeros(3), np.zeros(3), thetadot=np.zeros(3, complex))


def test_usea_needs_theta_passive_does_not():
    with pytest.raises(TypeError, match="missing required argument 'theta'"):
        presets.vas().evaluate(0.1)
    assert np.isfinite(presets.pl().evaluate(-0.5).tau_joint)
    assert np.isfinite(presets.vas().evaluate(q=-0.5, theta=0.0).tau_joint)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_table_refuses_a_non_finite_theta_cleanly(value, capsys):
    with pytest.raises(SystemExit) as e:
        main(["table", f"--theta={value}"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--theta" in err and "finite" in err and "Traceback" not in err
    run = subprocess.run([sys.executable, "-m", "biobiped", "table", f"--theta={value}"],
                         capture_output=True, text=True)
    assert run.returncode == 2 and "Traceback" not in run.stderr and run.stdout == ""


# ---- the upper limits the classes' docstrings state (docs/parameters.md, "Valid ranges") ----

@pytest.mark.parametrize("make, name, limit, over", [
    (presets.glil, "k", 1e9, 1.001e9),
    (presets.glil, "d", 1e6, 1.001e6),
    (presets.vas, "k", 1e9, 1.001e9),
    (presets.vas, "r_m", 1.0, 1.001),
    (presets.vas, "q0", 2 * np.pi, 2 * np.pi + 1e-3),
    (presets.vas, "q0", -2 * np.pi, -2 * np.pi - 1e-3),
    (presets.pl, "k", 1e9, 1.001e9),
    (presets.pl, "q0", 2 * np.pi, 2 * np.pi + 1e-3),
    (presets.gas, "k", 1e9, 1.001e9),
    (presets.gas, "q0", (2 * np.pi, 0.0), (2 * np.pi + 1e-3, 0.0)),
])
def test_documented_limits_are_the_ones_set_up_applies(make, name, limit, over):
    s = make()
    assert f"{name} :" in type(s).__doc__          # the parameter is documented ...
    setattr(s, name, limit)                        # ... its limit is accepted ...
    with pytest.raises(ValueError, match=name):    # ... and just beyond it refused by name
        setattr(s, name, over)


@pytest.mark.parametrize("make, name", [(presets.vas, "fixed"), (presets.pl, "attach"),
                                        (presets.gas, "offset")])
def test_points_beyond_ten_metres_are_refused(make, name):
    s = make()
    p = np.asarray(getattr(s, name), float)
    direction = p / np.linalg.norm(p)
    with pytest.raises(ValueError, match=name):
        setattr(s, name, tuple(direction * 10.001))
