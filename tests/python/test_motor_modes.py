"""Motor modes (SimConfig.motor_mode: "sea", "none", "direct"; docs/simulator.md, "Motors: sea,
none, direct") from Python, and the shipped models that use them: each loads, runs 1 s and
round-trips bit for bit."""
import numpy as np
import pytest

import biobiped
import biobiped.model as bm


def test_names():
    c = biobiped.experiment(3)
    assert (c.option("motor_mode") == "sea").all()
    c.motor_mode = "none"
    assert (c.motor_mode == 1.0).all()
    c.motor_mode = [["sea", "sea", "none"], ["sea", "sea", 1]]
    assert c.motor_mode.tolist() == [[0, 0, 1], [0, 0, 1]]
    assert list(c.option("motor_mode")[1]) == ["sea", "sea", "none"]
    with pytest.raises(ValueError, match="motor_mode: must be one of 'sea', 'none', 'direct'"):
        c.motor_mode = "rigid"


def test_none_ankles_consume_nothing():
    c = biobiped.experiment(3)
    c.motor_mode[:, 2] = 1
    r = biobiped.simulate(c, 1.0, rate=200)
    assert np.all(r.metrics["energy_motors"][:, 2] == 0.0)
    assert np.all(r.series["power"][:, :, 2] == 0.0)
    assert r.metrics["energy_motors"][0, 1] > 0.0


def test_direct_needs_its_structure_detached():
    c = biobiped.experiment(3)
    c.motor_mode[:, 1] = 2
    with pytest.raises(ValueError, match="motor_mode.0..1.: a direct motor drives the knee "
                       "itself.*detach its u-SEA vas"):
        biobiped.simulate(c, 0.1)


@pytest.mark.parametrize("name, modes", [("biobiped1_no_ankle_motors", ["sea", "sea", "none"]),
                                         ("biobiped1_rigid", ["direct"] * 3),
                                         ("biobiped1_planar", ["sea"] * 3)])
def test_shipped_models_load_run_and_round_trip(name, modes, tmp_path):
    m = biobiped.load_model(bm.MODELS[name])
    assert list(m.option("motor_mode")[0]) == modes
    r = biobiped.simulate(m, 1.0)
    assert r.metrics["t_end"] == pytest.approx(1.0)
    m.save(tmp_path / "m.json")
    m2 = biobiped.load_model(tmp_path / "m.json")
    for f in ("motor_mode", "motor_kt", "kp", "trunk_mode"):
        assert np.array_equal(getattr(m, f), getattr(m2, f)), f
    assert m.to_dict() == m2.to_dict()
