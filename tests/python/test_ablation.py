"""biobiped.ablate: every subset of a set of structures through sweep_hop, ranked.
Short runs (1 s) of two or three structures."""
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import biobiped
from biobiped import ablation, batch

DUR = 1.0


@pytest.fixture(scope="module")
def study():
    return biobiped.ablate(4, ("ta", "gas", "rf"), (), duration=DUR, threads=2, progress=False)


def test_one_row_per_subset_ranked(study):
    assert len(study.rows) == 2**3
    assert sorted(tuple(r["present"]) for r in study.rows) == sorted(
        tuple(s for s, keep in zip(("ta", "gas", "rf"), bits) if keep)
        for bits in np.ndindex(2, 2, 2))
    assert [r["rank"] for r in study.rows] == list(range(1, 9))
    # Ranked: hopping rows by energy first, then the others, failures last.
    order = [(r["failed"], not r["hops"]) for r in study.rows]
    assert order == sorted(order)
    for group in (True, False):
        e = [r["energy.leg"] for r in study.rows if r["hops"] == group and not r["failed"]]
        assert e == sorted(e)
    for r in study.rows:
        assert set(r["present"]) | set(r["removed"]) == {"ta", "gas", "rf"}
        assert r["hops"] == (r["flights"] >= study.min_flights and r["hop_height"] > 0)
    # run 4 attaches ta and gas but not rf: that row is the config as given.
    assert [r["present"] for r in study.rows if r["baseline"]] == [["ta", "gas"]]


def test_full_and_baseline_rows_are_plain_simulate_bit_for_bit(study):
    cfg = biobiped.experiment(4)
    base = biobiped.simulate(cfg, DUR).metrics
    row = study.row(["ta", "gas"])
    assert row["energy.leg"] == base["energy_leg"]
    assert row["peak_grf"] == base["peak_grf"] and row["flights"] == base["nflights"]
    assert row["duty_factor"] == float(np.mean(base["duty_factor"]))
    # The full set: run 4 plus run 0's rf on both legs.
    full = cfg.copy()
    for leg, src in zip(full.legs, biobiped.experiment(0).legs):
        leg.rf = src.rf
    m = biobiped.simulate(full, DUR).metrics
    assert study.row(["ta", "gas", "rf"])["energy.leg"] == m["energy_leg"]
    assert study.row(["ta", "gas", "rf"])["hop_height"] == m["hop_height"]


def test_removed_structure_is_absent():
    cfg = ablation.subset(4, ["gas"], ("ta", "gas"))
    assert all(leg.ta is None and leg.gas is not None for leg in cfg.legs)
    r = biobiped.simulate(cfg, 0.5, rate=200.0)
    ta = biobiped.STRUCTURES.index("ta")
    for ch in ("force", "tau_proximal", "tau_distal"):     # (time, leg, structure)
        assert not np.any(r.series[ch][:, :, ta]), ch
    full = biobiped.simulate(biobiped.experiment(4), 0.5, rate=200.0)
    assert np.all(np.any(full.series["force"][:, :, ta], axis=0))    # on both legs
    # The row of that subset is this very run.
    a = biobiped.ablate(4, ("ta", "gas"), (), duration=0.5, threads=1, progress=False)
    assert a.row(["gas"])["energy.leg"] == r.metrics["energy_leg"]


def test_executor_gives_the_same_rows(study):
    with ThreadPoolExecutor(2) as ex:
        b = biobiped.ablate(4, ("ta", "gas", "rf"), (), duration=DUR, executor=ex, chunk=3,
                            progress=False)
    assert b.rows == study.rows


def test_failures_are_reported_in_their_rows():
    cfg = biobiped.experiment(4)
    cfg.max_speed = 2.0                 # every run fails at once (step size)
    a = biobiped.ablate(cfg, ("ta", "gas"), (), duration=DUR, threads=1, progress=False)
    assert len(a.rows) == 4
    for r in a.rows:
        assert r["failed"] and not r["hops"] and r["energy.leg"] is None
        assert "BB_ERR_STEPSIZE" in r["message"]
    assert "BB_ERR_STEPSIZE" in a.table()
    bad = biobiped.experiment(4)
    bad.trunk_mass = -1.0               # cannot be set up
    a = biobiped.ablate(bad, ("gas",), ("ankle",), duration=DUR, threads=1, progress=False)
    assert all(r["failed"] and "BB_ERR_INVALID" in r["message"] and "trunk_mass" in r["message"]
               for r in a.rows)


def test_to_dict_table_and_figure(study, tmp_path):
    d = study.to_dict()
    assert d["runs"] == 8 and d["structures"] == ["ta", "gas", "rf"] and d["motors"] == []
    assert study.table().splitlines()[0].startswith("| rank | present | removed | motors off |")
    assert d["rows"] == study.rows and d["metrics"]["energy.leg"] == "J"
    assert study.table().count("\n") == 2 + 8 - 1
    fig = study.figure()
    fig.savefig(tmp_path / "a.png")
    assert (tmp_path / "a.png").stat().st_size > 10_000


@pytest.mark.parametrize("kw, match", [
    (dict(structures=("ta", "achilles")), r"structures: 'achilles' is not a structure"),
    (dict(structures=("ta", "gas", "ta")), r"structures: ta given twice"),
    (dict(structures=()), r"structures: name at least one"),
    (dict(structures=("ta", "gas"), max_runs=7), r"structures: 2 structures and 2 motors make "
                                                 r"16 subsets, more than max_runs = 7"),
    (dict(motors=("knee", "toe")), r"motors: 'toe' is not a joint's motor; known: hip, knee, "
                                   r"ankle"),
    (dict(motors=("ankle", "ankle")), r"motors: ankle given twice"),
])
def test_bad_arguments_are_refused_by_name(kw, match):
    kw.setdefault("structures", ("ta",))
    kw.setdefault("motors", ("knee", "ankle"))
    with pytest.raises(ValueError, match=match):
        biobiped.ablate(4, duration=DUR, progress=False, **kw)


def test_structure_without_parameters_is_refused():
    src = biobiped.experiment(3)         # attaches no gas either
    with pytest.raises(ValueError, match=r"structures: gas is attached neither"):
        biobiped.ablate(3, ("gas",), duration=DUR, source=src, progress=False)
    cfg = biobiped.experiment(3)
    cfg.motor_mode[:, 2] = 1             # no ankle motor to remove
    with pytest.raises(ValueError, match=r"motors: the configuration has no ankle motor"):
        biobiped.ablate(cfg, ("gas",), ("ankle",), duration=DUR, progress=False)


def test_motor_axes():
    a = biobiped.ablate(3, ("ta",), ("knee", "ankle"), duration=DUR, threads=2, progress=False)
    assert len(a.rows) == 2**3 and a.motors == ("knee", "ankle")
    assert sorted((tuple(r["present"]), tuple(r["motors_off"])) for r in a.rows) == sorted(
        (p, m) for p in ((), ("ta",)) for m in ((), ("knee",), ("ankle",), ("knee", "ankle")))
    assert [r["motors_off"] for r in a.rows if r["baseline"]] == [[]]
    for r in a.rows:
        assert r["motors_on"] == [m for m in ("knee", "ankle") if m not in r["motors_off"]]
        for m in r["motors_off"]:       # a motor that is off consumes exactly nothing
            assert r[f"energy.{m}"] == 0.0
    # A row without the ankle motor is simulate() of that configuration, bit for bit.
    cfg = ablation.subset(3, ["ta"], ("ta",), motors_off=["ankle"])
    assert cfg.option("motor_mode")[0].tolist() == ["sea", "sea", "none"]
    m = biobiped.simulate(cfg, DUR).metrics
    assert a.row(["ta"], ["ankle"])["energy.leg"] == m["energy_leg"]
    assert a.row(["ta"], ["ankle"])["energy.knee"] == m["energy_joint"][1]
    assert "| ankle |" in a.table() and "knee+ankle" in a.table()


def test_sweep_attached_axis_checks():
    with pytest.raises(ValueError, match=r"grid\['gas.attached'\]: expected values 1"):
        biobiped.sweep_hop(4, {"gas.attached": [1, 0.5]}, duration=DUR, progress=False)
    with pytest.raises(ValueError, match=r"grid\['rf.attached'\]: the configuration does not "
                                         r"attach rf"):
        biobiped.sweep_hop(4, {"rf.attached": [1, 0]}, duration=DUR, progress=False)
    with pytest.raises(ValueError, match=r"grid\['knee.motor'\]: expected values 1"):
        biobiped.sweep_hop(4, {"knee.motor": [2]}, duration=DUR, progress=False)
    cfg = biobiped.experiment(4)
    cfg.motor_mode = "none"
    with pytest.raises(ValueError, match=r"grid\['hip.motor'\]: the configuration has no motor"):
        biobiped.sweep_hop(cfg, {"hip.motor": [1, 0]}, duration=DUR, progress=False)
    s = biobiped.sweep_hop(4, {"gas.attached": [1, 0]}, ("energy.leg",), DUR, threads=1,
                           progress=False)
    assert s.axes[0].unit == "1"
    assert s["energy.leg"].values[0] == biobiped.simulate(biobiped.experiment(4), DUR).metrics[
        "energy_leg"]
    assert batch._apply(biobiped.experiment(4), ("gas.attached",), [0.0]).legs[1].gas is None
