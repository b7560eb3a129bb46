"""The MuJoCo bridge (issue 21; docs/mujoco.md): the export loads without warnings, and the
exported model's multibody dynamics equals the simulator's at random states.

Identities, at N_STATES random states of joints, rotors and speeds for BioBiped1's runs 0-4
in every trunk mode (fixed, guide, planar, boom), and for every shipped model file and its
distinct variants (motors sea, none and direct):

- the joint-space mass matrix: ours against mujoco.mj_fullM;
- the bias forces (gravity and velocity products): ours against qfrc_bias;
- the passive forces (the structures' springs, the b-SEA's and the joints' and rotors'
  viscous damping): ours against qfrc_passive;
- every tendon's length and Jacobian (ten_length, ten_J) against our structures' lengths
  and moment arms (u-SEA: L(q) + r_m |theta|; b-SEA: theta - q);
- every spatial tendon's tension, recovered from MuJoCo's mj_passive with the other tendons'
  stiffness off, against our structures' forces (measured <= 2.6e-12 of the largest);
- heel and toe positions and velocities against the sites';
- the whole forward dynamics (structures, motors at the built-in control's voltages, no
  ground, no Coulomb friction, efficiency 1): our accelerations against qacc.

MuJoCo's coordinates are ours scaled (a u-SEA's rotor is the wound length s = r_m theta):
qvel_mj = T qvel, so M = T^T M_mj T and Q = T^T Q_mj (biobiped.mujoco.coordinates).

Tolerances. Every quantity is computed by two independent codes in double precision from the
same parameters (the MJCF writes every number with repr, which reads back bit for bit):
the differences are rounding, amplified by the recursions and by cancellation. Measured over
the 20 cases x 1,000 states (docs/mujoco.md): M 3.2e-13, bias 5.4e-14, passive 3.4e-15,
lengths 5.6e-15, ten_J 1.2e-11 (a moment arm computed as a cross product that nearly cancels
when the tendon passes close to a joint axis, relative to the row's largest entry), contact
points 1.1e-13, qacc 2.2e-12 (the mass matrix's condition number, ~1e4, on the rounding).
TOL = 1e-10 relative to each quantity's largest entry is above all of them (by 8x for ten_J,
by 45x or more for the rest) and far below any modelling difference: a wrong sign, frame or
inertia convention gives 1e-3 to O(1) (test_identity_tolerance_catches_a_wrong_model); the
rotor bodies' 1e-14 kg, which MuJoCo requires, give 4e-12 of the smallest mass-matrix entry.
"""
import subprocess
import sys
import zlib
import warnings

import numpy as np
import pytest

import biobiped
from biobiped import _core

mujoco = pytest.importorskip("mujoco")
import biobiped.mujoco as bm  # noqa: E402

N_STATES = 1000
TOL = 1e-10
MODES = (0, 1, 2, 3)
RUNS = (0, 1, 2, 3, 4)


def config(run, mode, **edits):
    c = biobiped.experiment(run)
    c.trunk_mode = mode
    if mode == 0 and c.trunk_height <= 0:
        c.trunk_height = 0.6  # a held trunk needs a height (runs 0, 3, 4 start on the ground)
    for k, v in edits.items():
        setattr(c, k, v)
    return c


def compiled(c):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bm.ExportWarning)
        xml = bm.export(c)
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m)


def sea(c, l, j):
    return bm._motor_mode(c, l, j) == bm.MOTOR_SEA


def random_states(c, n, rng):
    """n states in our layout: trunk, joints and rotors over the ranges a run visits and
    beyond (speeds of several rad/s); u-SEA motor angles of both signs. The rotor slots of a
    motor that is not sea keep the initial state's values (none: the anchor the export
    fixes; direct: constants the dynamics does not read)."""
    x0, _ = biobiped.sim.initial_state(c)
    nt = c.trunk_mode and {1: 1, 2: 3, 3: 2}[c.trunk_mode]
    nq = nt + 6
    X = np.tile(x0, (n, 1))
    lo = {"z": 0.2, "x": -1.0, "pitch": -0.6}
    hi = {"z": 0.9, "x": 1.0, "pitch": 0.6}
    for i, key in enumerate(("z", "x", "pitch")[:nt]):
        X[:, i] = rng.uniform(lo[key], hi[key], n)
    jlo, jhi = np.array([-1.0, -2.2, -0.9]), np.array([1.5, 0.1, 0.8])
    for l in range(2):
        X[:, nt + 3 * l:nt + 3 * l + 3] = rng.uniform(jlo, jhi, (n, 3))
        th = rng.uniform(-1.5, 3.0, (n, 3))
        thd = rng.uniform(-20, 20, (n, 3))
        for j in range(3):
            if sea(c, l, j):
                X[:, 2 * nq + 3 * l + j] = th[:, j]
                X[:, 2 * nq + 6 + 3 * l + j] = thd[:, j]
    X[:, nq:2 * nq] = rng.uniform(-5, 5, (n, nq))
    return X


def mapping(c, m):
    """MuJoCo dof of each of our coordinates (links, then rotors) and its scale."""
    coords = bm.coordinates(c)
    idx = np.array([m.joint(name).dofadr[0] for _, name, _, _ in coords])
    scale = np.array([s for _, _, s, _ in coords])
    assert sorted(idx) == list(range(m.nv)), "every MuJoCo dof is one of ours"
    return idx, scale


def dense_ten_J(m, d):
    J = np.zeros((m.ntendon, m.nv))
    for t in range(m.ntendon):
        a, k = m.ten_J_rowadr[t], m.ten_J_rownnz[t]
        J[t, m.ten_J_colind[a:a + k]] = d.ten_J[a:a + k]
    return J


def ours_tendons(c, x):
    """Our length and Jacobian (in our coordinates: links then rotors) of every exported
    tendon, by name, from the structures' own evaluate()."""
    nt = len(bm.ROOT_JOINTS[c.trunk_mode])
    nq = nt + 6
    out = {}
    for l, leg in enumerate(c.legs):
        q = x[nt + 3 * l:nt + 3 * l + 3]
        th = x[2 * nq + 3 * l:2 * nq + 3 * l + 3]
        for name in biobiped.STRUCTURES:
            s = getattr(leg, name)
            if s is None:
                continue
            J = np.zeros(nq + 6)
            kind = biobiped.structures.KINDS[name]
            joints = [bm.JOINT_NAMES.index(j) for j in biobiped.SPANS[name]]
            if kind == "bsea":
                J[nt + 3 * l] = -1.0
                if sea(c, l, 0):
                    L = th[0] - q[0]
                    J[nq + 3 * l] = 1.0
                else:  # anchored: the fixed tendon is -q, its rest length -theta_a
                    L = -q[0]
            elif kind == "biarticular":
                ev = s.evaluate(q[joints[0]], q[joints[1]])
                L = float(ev["length"])
                ma = np.asarray(ev["moment_arm"])
                J[nt + 3 * l + joints[0]] = -ma[0]
                J[nt + 3 * l + joints[1]] = -ma[1]
            else:
                j = joints[0]
                ev = s.evaluate(q[j], th[j]) if kind == "usea" else s.evaluate(q[j])
                L = float(ev["length"])
                J[nt + 3 * l + j] = -float(ev["moment_arm"])
                if kind == "usea":
                    L += s.r_m * abs(th[j])
                    if sea(c, l, j):
                        J[nq + 3 * l + j] = s.r_m * np.sign(th[j])
            out[f"{bm.LEG_NAMES[l]}_{name}"] = (L, J)
    return out


def relerr(a, b):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(np.max(np.abs(a)), np.max(np.abs(b)), 1e-300)
    return float(np.max(np.abs(a - b)) / scale)


EXACT = dict(winding_band=0.0, motor_efficiency=np.ones((2, 3)), joint_coulomb=np.zeros((2, 3)),
             motor_coulomb=np.zeros((2, 3)), ground_enabled=0, mirror_legs=0)


def identities(run, mode, n, seed=0):
    """The largest relative differences over n random states (a dict)."""
    return identities_of(config(run, mode, **EXACT), n, seed + 97 * run + 13 * mode)


def mujoco_tendon_forces(m, d, spatial):
    """Each spatial tendon's tension as MuJoCo applies it: with every other tendon's stiffness
    off, mj_passive's spring force is -J_t^T f_t, so f_t = -(J_t . qfrc_spring) / |J_t|^2."""
    k0 = m.tendon_stiffness.copy()
    J = dense_ten_J(m, d)
    f = {}
    for t in spatial:
        m.tendon_stiffness[:] = 0.0
        m.tendon_stiffness[t] = k0[t]
        mujoco.mj_passive(m, d)
        jj = J[t] @ J[t]
        f[t] = -(J[t] @ d.qfrc_spring) / jj if jj > 0 else 0.0
    m.tendon_stiffness[:] = k0
    mujoco.mj_passive(m, d)
    return f


def identities_of(c, n, seed=0):
    """The largest relative differences over n random states of the model c (a dict); c has
    what MuJoCo cannot express turned off (EXACT)."""
    mode = c.trunk_mode
    m, d = compiled(c)
    idx, sc = mapping(c, m)
    nt = len(bm.ROOT_JOINTS[mode])
    nq = nt + 6
    fields, legs = c._c_fields(), c._leg_tuples()
    rng = np.random.default_rng(seed)
    X = random_states(c, n, rng)
    err = dict.fromkeys(("M", "bias", "passive", "length", "ten_J", "force", "contact_pos",
                         "contact_vel", "qacc"), 0.0)
    Mf = np.zeros((m.nv, m.nv))
    names = [m.tendon(t).name for t in range(m.ntendon)]
    spatial = [t for t in range(m.ntendon) if m.tendon_num[t] and
               m.wrap_type[m.tendon_adr[t]] == mujoco.mjtWrap.mjWRAP_SITE]
    sites = [f"{leg}_{p}" for leg in bm.LEG_NAMES for p in ("heel", "toe")]
    direct = np.array([[bm._motor_mode(c, l, j) == bm.MOTOR_DIRECT for j in range(3)]
                       for l in range(2)])
    # Our rotor coordinates MuJoCo has (sea motors), as indices 3 l + j.
    rot = [i - 2 * nq for i, _, _, kind in bm.coordinates(c) if kind == "rotor"]
    damp_link = np.concatenate([np.zeros(nt), np.ravel(c.joint_damping)])
    damp_rotor = np.ravel(c.motor_damping)[rot]
    act = [(bm.LEG_NAMES.index(m.actuator(i).name.split("_")[0]),
            bm.JOINT_NAMES.index(m.actuator(i).name.split("_")[1])) for i in range(m.nu)]
    for x in X:
        ours = _core.sim_dynamics(fields, legs, x)
        bm.set_state(c, m, d, x)
        d.ctrl[:] = [ours["voltage"][l][j] for l, j in act]
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, Mf)
        Mmj = sc[:, None] * Mf[np.ix_(idx, idx)] * sc[None, :]
        Mours = np.zeros((nq + len(rot), nq + len(rot)))
        Mours[:nq, :nq] = ours["M"]  # a direct motor's armature is on its joint's diagonal
        Mours[nq:, nq:] = np.diag(np.ravel(c.motor_inertia)[rot])
        err["M"] = max(err["M"], relerr(Mmj, Mours))
        bias = np.concatenate([ours["bias"], np.zeros(len(rot))])
        err["bias"] = max(err["bias"], relerr(sc * d.qfrc_bias[idx], bias))
        qd = x[nq:2 * nq]
        thd = x[2 * nq + 6:2 * nq + 12][rot]
        damp = damp_link + np.concatenate([np.zeros(nt), np.ravel(np.where(direct, c.motor_damping, 0.0))])
        passive = np.concatenate([ours["tau_structures"] - damp * qd,
                                  np.ravel(ours["rotor_load"])[rot] - damp_rotor * thd])
        err["passive"] = max(err["passive"], relerr(sc * d.qfrc_passive[idx], passive))
        J = dense_ten_J(m, d)[:, idx] * sc[None, :]
        ot = ours_tendons(c, x)
        assert set(ot) == set(names)
        for t, name in enumerate(names):
            L, Jo = ot[name]
            Jo = np.concatenate([Jo[:nq], Jo[nq:][rot]])
            err["length"] = max(err["length"], abs(d.ten_length[t] - L) / max(abs(L), 1e-300))
            err["ten_J"] = max(err["ten_J"], relerr(J[t], Jo))
        fm = mujoco_tendon_forces(m, d, spatial)
        fo = {f"{bm.LEG_NAMES[l]}_{s}": ours["force"][l][k] for l in range(2)
              for k, s in enumerate(biobiped.STRUCTURES)}
        scale = max([abs(fo[names[t]]) for t in spatial] + [abs(v) for v in fm.values()] + [1e-300])
        for t in spatial:
            err["force"] = max(err["force"], abs(fm[t] - fo[names[t]]) / scale)
        v6 = np.zeros(6)
        for k, s in enumerate(sites):
            sid = m.site(s).id
            pos = d.site_xpos[sid][[0, 2]]
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, sid, v6, 0)
            err["contact_pos"] = max(err["contact_pos"], relerr(pos, ours["contact_pos"][k]))
            err["contact_vel"] = max(err["contact_vel"],
                                     relerr(v6[[3, 5]], ours["contact_vel"][k]))
        acc = np.concatenate([ours["qdd"], np.ravel(ours["thdd"])[rot]])
        err["qacc"] = max(err["qacc"], relerr(d.qacc[idx] / sc, acc))
    return err


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("run", RUNS)
def test_identities(run, mode):
    err = identities(run, mode, N_STATES)
    bad = {k: v for k, v in err.items() if not v <= TOL}
    assert not bad, f"run {run}, trunk_mode {mode}: {bad} (all: {err})"


SHIPPED = ("biobiped1", "biobiped1_no_ankle_motors", "biobiped1_rigid", "biobiped1_planar")
VARIANTS = (None, "run0", "run1", "run2", "run3", "run4")


def shipped(model, variant, **edits):
    c = biobiped.load_model(model, variant)
    for k, v in edits.items():
        setattr(c, k, v)
    return c


def _signature(model, variant):
    """What the export of a model depends on: its fields and structures."""
    c = shipped(model, variant)
    return repr((c._c_fields(), c._leg_tuples()))


def distinct_models():
    """Every shipped model's variants, once per distinct model (a variant equal to another,
    or to the file's default, is tested once)."""
    seen, out = set(), []
    for model in SHIPPED:
        for v in VARIANTS:
            sig = _signature(model, v)
            if sig not in seen:
                seen.add(sig)
                out.append((model, v))
    return out


@pytest.mark.parametrize("model,variant", distinct_models())
def test_identities_shipped_models(model, variant):
    """The identities for each shipped model file and each of its distinct variants: motors
    sea, none (the no-ankle-motors model's SOL anchored) and direct (the rigid model's
    armature and joint actuators), every trunk mode the files use; tendon forces included."""
    c = shipped(model, variant, **EXACT)
    err = identities_of(c, N_STATES, seed=zlib.crc32(f"{model} {variant}".encode()))
    bad = {k: v for k, v in err.items() if not v <= TOL}
    assert not bad, f"{model} {variant}: {bad} (all: {err})"


@pytest.mark.parametrize("model", SHIPPED)
def test_shipped_model_exports_and_steps(model):
    c = shipped(model, None)
    m, d = compiled(c)
    x, _ = biobiped.sim.initial_state(c)
    bm.set_state(c, m, d, x)
    for _ in range(200):
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning)
    assert np.all(np.isfinite(d.qpos))
    modes = np.asarray(c.motor_mode)
    names = {m.joint(i).name for i in range(m.njnt)}
    for l, leg in enumerate(bm.LEG_NAMES):
        for j, jn in enumerate(bm.JOINT_NAMES):
            assert (f"{leg}_{jn}_rotor" in names) == (modes[l, j] == 0)
            has_act = any(m.actuator(i).name == f"{leg}_{jn}_motor" for i in range(m.nu))
            assert has_act == (modes[l, j] != 1)
            if modes[l, j] == 2:
                jid = m.joint(f"{leg}_{jn}").id
                assert m.dof_armature[m.jnt_dofadr[jid]] == c.motor_inertia[l][j]
                assert m.actuator(f"{leg}_{jn}_motor").trnid[0] == jid


def test_identity_tolerance_catches_a_wrong_model():
    """The identities are not vacuous: the trunk's inertia about its hip axis instead of its
    centre of mass (a convention slip) shows at O(1e-2), far above TOL."""
    c = config(3, 2, winding_band=0.0, ground_enabled=0, mirror_legs=0)
    m, d = compiled(c)
    idx, sc = mapping(c, m)
    mc = np.array(c.trunk_com)
    m.body_inertia[m.body("trunk").id] += c.trunk_mass * (mc @ mc)
    x, _ = biobiped.sim.initial_state(c)
    ours = _core.sim_dynamics(c._c_fields(), c._leg_tuples(), x)
    bm.set_state(c, m, d, x)
    mujoco.mj_forward(m, d)
    Mf = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, Mf)
    nq = len(ours["M"])
    Mmj = (sc[:, None] * Mf[np.ix_(idx, idx)] * sc[None, :])[:nq, :nq]
    assert relerr(Mmj, ours["M"]) > 1e-3


def test_usea_winding_band_error():
    """The u-SEA construction is exact for |theta| >= winding_band and, inside the band,
    shorter than our smoothed winding by w(theta) r_m - |theta| r_m <= 3/8 band r_m (its
    measured value is in docs/mujoco.md)."""
    c = config(3, 1, ground_enabled=0)
    m, d = compiled(c)
    b = c.winding_band
    r = c.legs[0].vas.r_m
    t = m.tendon("left_vas").id
    nt, nq = 1, 7
    x, _ = biobiped.sim.initial_state(c)
    worst_in, worst_out = 0.0, 0.0
    for th in np.concatenate([np.linspace(-2 * b, 2 * b, 401), [0.0, 0.3, -0.7]]):
        x[2 * nq + 1] = th
        bm.set_state(c, m, d, x)
        mujoco.mj_forward(m, d)
        ev = c.legs[0].vas.evaluate(x[nt + 1], abs(th))
        w = abs(th) if abs(th) >= b else b * (0.375 + (th / b) ** 2 * (0.75 - 0.125 * (th / b) ** 2))
        ours_dl = float(ev["length"]) - c.legs[0].vas.rest_length + w * r
        dl_mj = d.ten_length[t] - m.tendon_lengthspring[t][1]
        if abs(th) < b:
            worst_in = max(worst_in, ours_dl - dl_mj)
            assert -1e-15 <= ours_dl - dl_mj <= 3 / 8 * b * r * (1 + 1e-9)
        else:
            worst_out = max(worst_out, abs(ours_dl - dl_mj))
    assert worst_out < 1e-15
    assert worst_in == pytest.approx(3 / 8 * b * r, rel=1e-9)  # reached at theta = 0


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("run", RUNS)
def test_export_loads_and_steps_without_warnings(run, mode):
    m, d = compiled(config(run, mode))
    x, _ = biobiped.sim.initial_state(config(run, mode))
    bm.set_state(config(run, mode), m, d, x)
    for _ in range(200):
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning), [w.number for w in d.warning]
    assert np.all(np.isfinite(d.qpos))
    names = {m.joint(i).name for i in range(m.njnt)}
    assert {"left_hip", "right_ankle", "left_knee_rotor"} <= names
    assert ("root_pitch" in names) == (mode == 2)
    assert ("root_z" in names) == (mode != 0)


def test_export_names_what_it_cannot_express():
    c = biobiped.experiment(3)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        xml = bm.export(c)
    assert rec and all(issubclass(w.category, bm.ExportWarning) for w in rec)
    messages = " | ".join(str(w.message) for w in rec)
    for feature in ("motor_efficiency", "frictionloss", "winding_band", "Hunt-Crossley", "control"):
        assert feature in messages
    assert "Not exact: motor_efficiency" in xml
    exact = config(1, 0, winding_band=0.0, motor_efficiency=np.ones((2, 3)),
                   joint_coulomb=np.zeros((2, 3)), motor_coulomb=np.zeros((2, 3)))
    assert [f for f, _ in bm.export_notes(exact)] == [bm.export_notes(exact)[0][0]]
    assert "control" in bm.export_notes(exact)[0][0]


def test_export_refuses_what_is_not_a_config():
    with pytest.raises(TypeError, match="config: expected a biobiped.SimConfig"):
        bm.export({"trunk_mode": 1})


def test_export_is_deterministic_and_reads_back_exactly():
    c = biobiped.experiment(4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bm.ExportWarning)
        a, b = bm.export(c), bm.export(c.copy())
    assert a == b
    m = mujoco.MjModel.from_xml_string(a)
    assert m.body_mass[m.body("left_shank").id] == c.seg_mass[0][1]
    assert m.tendon_stiffness[m.tendon("left_gas").id] == c.legs[0].gas.k


def test_import_biobiped_does_not_import_mujoco():
    code = ("import sys, biobiped, biobiped.cli; biobiped.experiment(3); "
            "print('mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**__import__("os").environ})
    assert out.stdout.strip() == "False"


def test_cli_export_mjcf(tmp_path, capsys):
    from biobiped.cli import main
    path = tmp_path / "robot.xml"
    assert main(["export", "mjcf", "--experiment", "3", "-o", str(path), "--check"]) == 0
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.nu == 6 and m.nq == 13
    assert "not exact: motor_efficiency" in capsys.readouterr().out
    assert main(["export", "mjcf", "--experiment", "1", "--trunk-mode", "planar",
                 "-o", str(path)]) == 0
    assert mujoco.MjModel.from_xml_path(str(path)).nq == 15
    assert main(["export", "mjcf", "-o", str(tmp_path / "missing" / "robot.xml")]) == 2
    assert "-o: the folder" in capsys.readouterr().err


def test_cli_export_shipped_model(tmp_path, capsys):
    from biobiped.cli import main
    path = tmp_path / "rigid.xml"
    assert main(["export", "mjcf", "biobiped1_rigid", "--variant", "run3", "-o", str(path),
                 "--check"]) == 0
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.nu == 6 and m.nq == 7  # root_z and six joints: no rotor joints
    assert main(["export", "mjcf", "no_such_model", "-o", str(path)]) == 2
    assert "MODEL: no model file" in capsys.readouterr().err
    assert main(["export", "mjcf", "--variant", "run1", "-o", str(path)]) == 2
    assert "--variant: needs MODEL" in capsys.readouterr().err


def test_save_refuses_an_unwritable_path(tmp_path):
    c = biobiped.load_model("biobiped1")
    with pytest.raises(FileNotFoundError, match="path: the folder"):
        bm.save(c, tmp_path / "missing" / "robot.xml", warn=False)
    with pytest.raises(IsADirectoryError, match="path: cannot write"):
        bm.save(c, tmp_path, warn=False)
    assert bm.save(c, tmp_path / "ok.xml", warn=False) == tmp_path / "ok.xml"


def test_without_mujoco_the_bridge_says_how_to_install(monkeypatch, tmp_path, capsys):
    """With the import of mujoco failing (sys.modules entry None), load and the CLI's --check
    name the extra; export itself needs no mujoco, and the CLI says how to load the file."""
    from biobiped.cli import main
    monkeypatch.setitem(sys.modules, "mujoco", None)
    c = biobiped.load_model("biobiped1")
    with pytest.raises(ImportError, match=r'pip install "biobiped\[mujoco\]"'):
        bm.load(c)
    assert "<mujoco" in bm.export(c, warn=False)
    path = tmp_path / "robot.xml"
    assert main(["export", "mjcf", "biobiped1", "-o", str(path), "--check"]) == 2
    assert 'pip install "biobiped[mujoco]"' in capsys.readouterr().err
    assert main(["export", "mjcf", "biobiped1", "-o", str(path)]) == 0
    assert 'pip install "biobiped[mujoco]"' in capsys.readouterr().out
