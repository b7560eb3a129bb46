"""biobiped.calibration and `biobiped calibrate` (issue 8): the configurations of each
hypothesis, the score, the caps inside the loop, and a quick study through the command line
(every hypothesis appears with the keys the issue names)."""
import json
import math

import numpy as np
import pytest

import biobiped as bb
from biobiped import calibration as cal
from biobiped.cli import main


@pytest.fixture(scope="module")
def capsys_module():
    """A quick study of every hypothesis through the CLI (3 evaluations each, ~20 s)."""
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["calibrate", "--budget", "3", "--json"])
    assert rc == 0
    return json.loads(buf.getvalue())


def test_quick_study_has_every_hypothesis_and_the_keys(capsys_module):
    d = capsys_module
    names = [r["hypothesis"] for r in d["records"]]
    assert names == [h.name for h in cal.HYPOTHESES] and len(names) == 16
    for r in d["records"]:
        for key in ("hypothesis", "params", "ratios", "duty_factor", "ground_clearance",
                    "residual", "reproduced", "predictions"):
            assert key in r, key
        assert set(r["params"]) == set(cal.PARAMETERS)
        assert isinstance(r["reproduced"], bool)
        for k, v in r["params"].items():
            b = cal.PARAMETERS[k]
            assert b.low - 1e-9 <= v <= b.high + 1e-9
        if r["ratios"]:
            assert set(cal.FITTED_RATIOS) <= set(r["ratios"])
            assert "E4/E3" in r["predictions"] and "grf_3" in r["predictions"]
    assert d["budget"] == 3 and d["verdict"]["evaluations"] <= 16 * 3
    assert set(d["verdict"]) >= {"reproduced_by", "closest", "min_E3/E2_with_E2/E1_within_15"}


def test_at_most_8_parameters_with_sources():
    assert len(cal.PARAMETERS) <= 8
    for name, b in cal.PARAMETERS.items():
        assert b.low < b.default <= b.high or b.low <= b.default < b.high, name
        assert b.source and b.unit
    assert cal.PARAMETERS["r_m"].low == 0.020 and cal.PARAMETERS["r_m"].high == 0.045
    assert (cal.PARAMETERS["efficiency"].low, cal.PARAMETERS["efficiency"].high) == (0.6, 0.85)
    assert (cal.PARAMETERS["leg_share"].low, cal.PARAMETERS["leg_share"].high) == (0.2, 0.4)
    assert (cal.PARAMETERS["friction"].low, cal.PARAMETERS["friction"].high) == (0.5, 2.0)


def test_configure_puts_the_toe_under_the_hip_and_maps_the_options():
    rng = np.random.default_rng(3)
    for h in (cal.HYPOTHESES[0], cal.HYPOTHESES[-1]):
        for _ in range(5):
            params = cal._to_params(rng.random(len(cal.PARAMETERS)))
            cfg = cal.configure(3, h, params)
            for q in (cfg.posture_stretched, cfg.posture_bent):
                x = _toe_x(cfg, q[0])
                assert abs(x) < 1e-9
            assert cfg.option("gear_model") == h.gear_model
            assert cfg.option("gain_unit") == h.gain_unit
            assert cfg.option("setpoint_rule") == h.setpoint_rule
            assert cfg.ap_numbering == h.ap_numbering
            total = cfg.trunk_mass + np.sum(cfg.seg_mass)
            assert total == pytest.approx(10.0)
            assert np.sum(cfg.seg_mass) / total == pytest.approx(params["leg_share"])
            np.testing.assert_allclose(cfg.motor_efficiency, params["efficiency"])
    # The closed form agrees with C's bb_sim_guide_ankle (the default postures).
    cfg = bb.experiment(3)
    for q in (cfg.posture_stretched[0], cfg.posture_bent[0]):
        assert cal.guide_ankle(cfg, q[0], q[1]) == pytest.approx(q[2], abs=1e-12)
    with pytest.raises(ValueError, match="params: unknown parameter 'mass'"):
        cal.configure(3, cal.HYPOTHESES[0], {"mass": 1.0})


def _toe_x(cfg, q):
    a1, a2, a3 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    ax = cfg.thigh_length[0] * math.sin(a1) + cfg.shank_length[0] * math.sin(a2)
    return ax + math.cos(a3) * cfg.toe[0][0] - math.sin(a3) * cfg.toe[0][1]


def _figs(energies, duty=0.30, clearance=0.13):
    f = {}
    for n in (1, 2, 3):
        e = dict(zip(("hip", "knee", "ankle"), energies[n]))
        f[n] = {**e, "leg": sum(energies[n]), "duty_factor": duty if n == 3 else 0.0,
                "ground_clearance": clearance if n == 3 else 0.0, "flights": 23,
                "limit_fraction": 0.0}
    return f


def test_score_of_table5_is_zero_and_the_scale_is_free():
    t = cal.TARGETS["energy"]
    s = cal.score(_figs(t))
    assert s["objective"] == pytest.approx(0.0, abs=1e-20) and s["scale"] == pytest.approx(1.0)
    s3 = cal.score(_figs({n: tuple(3.7 * x for x in t[n]) for n in t}))
    assert s3["objective"] == pytest.approx(0.0, abs=1e-18) and s3["scale"] == pytest.approx(3.7)
    # One joint 15 % off: one tolerance unit before the scale takes its share.
    off = {n: tuple(t[n]) for n in t}
    off[2] = (t[2][0] * 1.15, t[2][1], t[2][2])
    s = cal.score(_figs(off))
    assert 0.8 < s["objective"] < 1.0
    assert cal.score(_figs(t, duty=0.35))["objective"] == pytest.approx(1.0)
    # Not hopping, or at the voltage limit, violates a constraint.
    assert cal.score(_figs(t, clearance=0.0))["constraints"][0] > 0
    f = _figs(t)
    f[2]["limit_fraction"] = 0.02
    assert cal.score(f)["constraints"][1] > 0


def test_caps_inside_the_loop_are_counted_as_failures():
    h = cal.HYPOTHESES[0]
    ev = cal.evaluate(h, None, runs=(3,), max_steps=2500)
    assert ev.failures == {3: "steps"} and not ev.figures
    ev = cal.evaluate(h, None, runs=(3,), wall=0.0, duration=60.0)   # the callback comes at 10 Hz
    assert ev.failures == {3: "wall"}
    f = cal.fit(h, 2, max_steps=2500, predict=False)
    assert f.failures == {"steps": 2 * 3} and f.evaluations == 2 and not f.reproduced
    with pytest.raises(ValueError, match="budget"):
        cal.fit(h, 1)


def test_hypothesis_names_and_cli_errors(capsys):
    assert cal.Hypothesis.parse("paper/far-first/torque/balance") in cal.HYPOTHESES
    with pytest.raises(ValueError, match="hypothesis"):
        cal.Hypothesis.parse("paper/far/torque/balance")
    assert main(["calibrate", "--budget", "x"]) == 2
    assert "--budget" in capsys.readouterr().err
    assert main(["calibrate", "--hypothesis", "nope"]) == 2
