"""Issue 8: the readings of the paper, named and tested. Equal set-points in runs 1-4, the foot
under the hip in both postures, a gear that never creates energy, the attachment-point
numbering, the gain unit and the energy window by name, and the shape of run 3's ground
forces."""
import math

import numpy as np
import pytest

import biobiped as bb
from biobiped import sim

DEG = math.pi / 180.0


def foot_x(cfg, q, leg=0):
    """Horizontal position of (heel, toe) relative to the hip axis at joint angles q (rad),
    by the forward kinematics of docs/conventions.md, written out here independently of C:
    segment angles are sums of the joint angles above, thigh and shank hang along -y."""
    a1, a2, a3 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    ankle = cfg.thigh_length[leg] * math.sin(a1) + cfg.shank_length[leg] * math.sin(a2)
    ankle_y = -cfg.thigh_length[leg] * math.cos(a1) - cfg.shank_length[leg] * math.cos(a2)
    out = []
    for p in (cfg.heel[leg], cfg.toe[leg]):
        out.append((ankle + math.cos(a3) * p[0] - math.sin(a3) * p[1],
                    ankle_y + math.sin(a3) * p[0] + math.cos(a3) * p[1]))
    return out


# ---- 1. the same trajectories in every run ------------------------------------------------

def test_setpoints_are_equal_in_runs_1_to_4():
    sp = {n: bb.simulate(bb.experiment(n), 0.01, rate=0, progress=False).setpoints
          for n in (1, 2, 3, 4)}
    for n in (2, 3, 4):
        for key in ("theta_stretched", "theta_bent"):
            np.testing.assert_array_equal(sp[n][key], sp[1][key])


def test_balance_rule_is_kept_and_moves_the_setpoints():
    """Today's former rule, by name: the knee's stretched set-point changes once PL is
    attached (the issue's 1.338, 1.528 rad with the old postures)."""
    sp = {n: bb.simulate(bb.experiment(n, setpoint_rule="balance"), 0.01, rate=0,
                         progress=False).setpoints for n in (1, 2, 3)}
    k = [sp[n]["theta_stretched"][0, 1] for n in (1, 2, 3)]
    assert k[1] > k[0] + 0.05 and k[2] > k[1] + 0.05
    assert bb.experiment(1).option("setpoint_rule") == "own"


# ---- 2. postures that fit the guide -------------------------------------------------------

def test_toe_is_under_the_hip_in_both_postures():
    cfg = bb.experiment(3)
    for q in (cfg.posture_stretched, cfg.posture_bent):
        for leg in (0, 1):
            (hx, hy), (tx, ty) = foot_x(cfg, q[leg], leg)
            assert abs(tx) < 1e-9                 # the contact point straight under the hip
            assert hy > ty                        # the toe is the lowest point
    # The documented values (docs/parameters.md): hip 3 / 20 deg, knee -10 / -52 deg.
    np.testing.assert_allclose(np.degrees(cfg.posture_stretched[0, :2]), [3, -10])
    np.testing.assert_allclose(np.degrees(cfg.posture_bent[0, :2]), [20, -52])
    # SOL's rest angle is 3 deg: both ankle set-points lie below it.
    assert np.all(np.degrees(cfg.posture_stretched[:, 2]) < 3)
    assert np.all(np.degrees(cfg.posture_bent[:, 2]) < 3)


def test_the_former_postures_put_the_toe_in_front_of_the_hip():
    """The check above can fail: the postures before issue 8 had the toe 7.3 and 4.0 cm in
    front of the hip."""
    cfg = bb.experiment(3)
    for q, cm in (((3, -10, -20), 7.3), ((20, -50, -2), 4.0)):
        tx = foot_x(cfg, np.radians(q))[1][0]
        assert abs(100 * tx - cm) < 0.1


# ---- 3. a gear that cannot create energy --------------------------------------------------

@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_lower_efficiency_never_lowers_the_consumed_energy(n):
    """At a tight tolerance: at the default rtol 1e-3 the hop on the ground is sensitive to the
    steps by a few per cent (docs/simulator.md, "Numerics"); run 4 then gives 502.0 J at
    mu = 1 and 499.7 J at 0.85, and 495.5 / 499.5 J at rtol 1e-5."""
    energies = []
    for mu in (1.0, 0.85, 0.7, 0.6):
        cfg = bb.experiment(n)
        assert cfg.option("gear_model") == "physical"
        cfg.rtol = 1e-5
        cfg.motor_efficiency = np.full((2, 3), mu)
        energies.append(bb.simulate(cfg, 10.0, rate=0, progress=False).energy["leg"])
    assert all(b >= a for a, b in zip(energies, energies[1:])), energies


def test_the_printed_gear_is_kept_and_creates_energy():
    """gear_model="paper" (eq. (2) as printed): with mu = 0.7 a run costs less than with a
    lossless gear, the issue's finding, which is why it is not the default."""
    e = {}
    for mu in (1.0, 0.7):
        cfg = bb.experiment(3, gear_model="paper")
        cfg.motor_efficiency = np.full((2, 3), mu)
        e[mu] = bb.simulate(cfg, 10.0, rate=0, progress=False).energy["leg"]
    assert e[0.7] < e[1.0]


# ---- 4. the ambiguities by name -----------------------------------------------------------

def test_option_names_and_errors():
    cfg = bb.experiment(3, gear_model="paper", gain_unit="torque", setpoint_rule="balance",
                        energy_window="steady")
    assert cfg.gear_model == 0 and cfg.gain_unit == 1 and cfg.setpoint_rule == 0
    assert cfg.energy_window == 1
    assert [cfg.option(f) for f in ("gear_model", "gain_unit", "setpoint_rule",
                                    "energy_window")] == ["paper", "torque", "balance", "steady"]
    cfg.gear_model = "physical"
    assert cfg.gear_model == 1
    for arg, bad in (("gear_model", "ideal"), ("gain_unit", "amps"),
                     ("setpoint_rule", "none"), ("energy_window", "partial"),
                     ("ap_numbering", "middle-first")):
        with pytest.raises(ValueError, match=arg) as err:
            bb.experiment(3, **{arg: bad})
        choices = sim.AP_NUMBERINGS if arg == "ap_numbering" else sim.OPTIONS[arg]
        assert all(repr(c) in str(err.value) for c in choices)
    with pytest.raises(ValueError, match="gain_unit: must be one of 'voltage', 'torque'"):
        cfg.gain_unit = "volts"
    with pytest.raises(ValueError, match="gear_model"):
        sim.simulate(_with_int(bb.experiment(3), "gear_model", 7), 0.1, progress=False)


def _with_int(cfg, name, value):
    cfg.__dict__["_fields"][name] = value
    return cfg


def test_ap_numbering_reverses_the_attachment_radii():
    near = bb.experiment(2)
    far = bb.experiment(2, ap_numbering="far-first")
    assert near.ap_numbering == "near-first" and far.ap_numbering == "far-first"
    r = bb.presets.AP_RADIUS
    # PL sits at AP1 in run 2 (Table III), VAS at AP5: the radii swap.
    assert math.hypot(*near.legs[0].pl.attach) == pytest.approx(r[0])
    assert math.hypot(*far.legs[0].pl.attach) == pytest.approx(r[4])
    assert math.hypot(*far.legs[0].vas.attach) == pytest.approx(r[0])
    assert far.copy().ap_numbering == "far-first"
    with pytest.raises(AttributeError, match="ap_numbering"):
        far.ap_numbering = "near-first"


def test_torque_gains_set_the_voltage_through_the_current():
    """gain_unit="torque": the command is u = R / k_t (kp e + kd edot) + k_v thetadot."""
    cfg = bb.experiment(1, gain_unit="torque")
    r = bb.simulate(cfg, 1.0, rate=1000.0, progress=False)
    e = r.theta_des - r.theta
    ed = r.thetadot_des - r.thetadot
    g = cfg.motor_resistance / cfg.motor_kt
    u = g * (cfg.kp * e + cfg.kd * ed) + cfg.motor_kv * r.thetadot
    np.testing.assert_allclose(r.u_command, u, rtol=1e-9, atol=1e-9)
    v = bb.simulate(bb.experiment(1), 1.0, rate=1000.0, progress=False)
    np.testing.assert_allclose(v.u_command, cfg.kp * (v.theta_des - v.theta) +
                               cfg.kd * (v.thetadot_des - v.thetadot), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("n", [2, 3])
def test_energy_windows(n):
    """"whole" is the energy channel at the end; "steady" is what it gains after
    metrics_skip; both are always in the metrics."""
    r = bb.simulate(bb.experiment(n), 5.0, rate=1000.0, progress=False)
    s = bb.simulate(bb.experiment(n, energy_window="steady"), 5.0, rate=1000.0,
                    progress=False)
    i = int(np.argmin(np.abs(r.t - r.config.metrics_skip)))
    assert abs(r.t[i] - r.config.metrics_skip) < 1e-12
    whole = r.energy_t[-1]
    steady = r.energy_t[-1] - r.energy_t[i]
    np.testing.assert_allclose(r.metrics["energy_whole"], whole, rtol=1e-9)
    np.testing.assert_allclose(r.metrics["energy_steady"], steady, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(s.metrics["energy_motors"], r.metrics["energy_steady"])
    np.testing.assert_allclose(r.metrics["energy_motors"], r.metrics["energy_whole"])
    assert s.energy["leg"] < r.energy["leg"]


# ---- 7. the shape of run 3's ground forces ------------------------------------------------

@pytest.fixture(scope="module")
def run3():
    return bb.simulate(bb.experiment(3), 10.0, rate=1000.0, progress=False)


def test_run3_lands_in_one_contact_event(run3):
    """With the foot under the hip the toe lands and the heel stays up: heel strikes in at
    most 5 % of the contacts (the issue measured them in every contact before)."""
    a = sim.contact_analysis(run3)
    assert a["contacts"] >= 40
    assert a["heel_strikes"] <= 0.05 * a["contacts"]
    old = bb.experiment(3)
    old.posture_stretched = np.radians([[3, -10, -20]] * 2)
    old.posture_bent = np.radians([[20, -50, -2]] * 2)
    b = sim.contact_analysis(bb.simulate(old, 10.0, rate=1000.0, progress=False))
    assert b["heel_strikes"] >= 0.5 * b["contacts"]


def test_run3_humps(run3):
    """On the default ground (k = 2.7e5 N/m^1.5) the toe's impact makes a second hump
    (about 2 per contact); on a soft ground within the calibration's bounds (7e4) the force
    is single-humped in at least 90 % of the contacts, as the paper reports."""
    a = sim.contact_analysis(run3)
    assert a["humps_per_contact"] > 1.5
    cfg = bb.experiment(3)
    cfg.ground_stiffness = 7e4
    soft = sim.contact_analysis(bb.simulate(cfg, 10.0, rate=1000.0, progress=False))
    assert soft["single_humped"] >= 0.9 and soft["heel_strikes"] == 0
    assert soft["roughness"] < a["roughness"]


def test_hump_counter():
    t = np.linspace(0, 1, 201)
    one = np.sin(np.pi * t)
    two = one + 0.5 * np.exp(-((t - 0.25) / 0.03) ** 2)
    assert sim._humps(one, 0.1) == 1
    assert sim._humps(two, 0.1 * two.max()) == 2
    assert sim._humps(one + 0.01 * np.sin(40 * np.pi * t), 0.1) == 1   # ripple is no hump


def test_run4_against_run3_at_a_converged_tolerance():
    """Run 4 (GAS added) against run 3 at rtol 1e-5, where both are converged to about 1 %:
    lower mean ground-force peaks, as in the paper, but less energy and a lower clearance
    (measured E4/E3 = 0.94, 12.3 against 13.5 cm; the paper 1.13, 14 and 13 cm)."""
    r = {}
    for n in (3, 4):
        cfg = bb.experiment(n)
        cfg.rtol = 1e-5
        r[n] = bb.simulate(cfg, 10.0, rate=0, progress=False)
    assert r[4].mean_peak_grf < r[3].mean_peak_grf
    assert r[4].energy["leg"] < r[3].energy["leg"]
    assert r[4].ground_clearance < r[3].ground_clearance


def test_stance_rule_is_equal_in_runs_1_to_4_and_allows_for_the_load():
    """setpoint_rule="stance": the own structure holds the posture against half the weight at
    the toe, so the set-points wind the tendons further than "own" (knee 77.7 against 76.7 deg,
    ankle 82.2 against 79.1 deg), the same in runs 1-4; run 3 lands without heel strikes."""
    sp = {n: bb.simulate(bb.experiment(n, setpoint_rule="stance"), 0.01, rate=0,
                         progress=False).setpoints["theta_stretched"] for n in (1, 2, 3, 4)}
    own = bb.simulate(bb.experiment(1), 0.01, rate=0, progress=False).setpoints
    for n in (2, 3, 4):
        np.testing.assert_array_equal(sp[n], sp[1])
    assert np.all(sp[1][:, 1:] > own["theta_stretched"][:, 1:])
    # The toe is under the hip: the load has no lever on it, the hip set-point stays.
    np.testing.assert_allclose(sp[1][:, 0], own["theta_stretched"][:, 0], atol=1e-12)
    r = bb.simulate(bb.experiment(3, setpoint_rule="stance"), 10.0, rate=1000.0, progress=False)
    assert sim.contact_analysis(r)["heel_strikes"] == 0
