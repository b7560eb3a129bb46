"""BioBiped1 presets: Table III, the documented defaults, and replacing them."""
import numpy as np
import pytest

import biobiped as bb
from biobiped import presets

N_PER_MM = 1000.0


def test_table3_is_what_the_legs_contain():
    for exp, rows in presets.TABLE3.items():
        leg = presets.leg(exp)
        assert set(leg.structures) == {"glil", *rows}
        assert leg.glil.k == 280.0
        for name, (k, ap, q0) in rows.items():
            s = getattr(leg, name)
            assert s.k == pytest.approx(k * N_PER_MM)
            if name == "gas":
                assert s.q0 == pytest.approx(tuple(np.radians(q0)))
                assert np.hypot(*s.fixed) == pytest.approx(presets.AP_RADIUS[ap[0] - 1])
                assert np.hypot(*s.attach) == pytest.approx(presets.AP_RADIUS[ap[1] - 1])
            else:
                assert s.q0 == pytest.approx(np.radians(q0))
                assert np.hypot(*s.attach) == pytest.approx(presets.AP_RADIUS[ap - 1])


def test_attachment_points_span_the_paper_range():
    assert presets.AP_RADIUS[0] == pytest.approx(0.0364)
    assert presets.AP_RADIUS[-1] == pytest.approx(0.0665)
    assert all(np.diff(presets.AP_RADIUS) > 0)


def test_defaults_are_replaceable():
    p = presets.defaults()
    p["r_m"] = 0.02
    p["fixed"]["vas"] = (0.04, 0.2)
    v = presets.vas(preset=p)
    assert v.r_m == 0.02 and v.fixed == (0.04, 0.2)
    assert presets.vas().r_m != 0.02  # the stored defaults are untouched
    # The preset's k/ap/q0 are the defaults of experiment 0; Table III's values win in 1..4,
    # where the geometry still comes from the preset.
    assert presets.leg(0, preset={"k": {"vas": 10e3}}).vas.k == 10e3
    leg = presets.leg(1, preset={"k": {"vas": 10e3}, "r_m": 0.02})
    assert leg.vas.k == 15e3 and leg.vas.r_m == 0.02
    assert presets.vas(k=1.0, ap=1, q0=0.0).k == 1.0
    assert presets.gas(ap=(2, 3)).attach == presets.gas(ap=(1, 3)).attach


def test_bad_presets_raise():
    with pytest.raises(ValueError, match="preset: unknown key 'rm'"):
        presets.leg(1, preset={"rm": 0.1})
    with pytest.raises(ValueError, match="unknown structure 'vass'"):
        presets.leg(1, preset={"k": {"vass": 1.0}})
    with pytest.raises(ValueError, match="experiment: must be 0..4"):
        presets.leg(7)
    with pytest.raises(ValueError, match="attachment number must be 1..5"):
        presets.vas(ap=6)
    with pytest.raises(ValueError, match="r_m: must be >= 0"):
        presets.vas(preset={"r_m": -1.0})
    with pytest.raises(ValueError, match="name: unknown structure"):
        presets.structure("soleus")


def test_sign_conventions_on_biobiped1():
    """docs/conventions.md: knee extensor VAS tau > 0, flexor PL < 0; ankle SOL and GAS < 0, TA > 0."""
    qk = np.radians(np.linspace(-85, -5, 17))
    qa = np.radians(np.linspace(-40, 30, 15))
    assert np.all(presets.vas().evaluate(qk, 3.0).tau_joint > 0)
    assert np.all(presets.pl().evaluate(qk).tau_joint <= 0)
    assert np.all(presets.pl().evaluate(qk).moment_arm < 0)
    assert np.all(presets.sol().evaluate(qa, 2.0).tau_joint < 0)
    assert np.all(presets.ta().evaluate(qa).moment_arm > 0)
    assert np.all(presets.gas().evaluate(np.radians(-20), qa).moment_arm[:, 1] < 0)
