"""Dynamic agreement of the two engines (issue 21, docs/mujoco.md "Dynamic agreement").

In the air (runs 1 and 2, trunk held): both engines get **the same voltages**, the voltages
our built-in PD run of that experiment applies, sampled at the control period (1 ms) and held
over it (zero-order hold: the same piecewise-constant input in both). Losses equal in both: gear
efficiency 1, no winding band (the construction is then exact), Coulomb friction off; the viscous
damping, back-EMF and copper losses are in both. Ours at rtol 1e-8 (ROS34PW2, stopping at every
control instant), MuJoCo's RK4 at a 10 us step (100 steps per control period, run through
``mujoco.rollout``). Compared: the six joint angles at 1 kHz (RMS over time and joints) and the
consumed energy, eq. (27) (positive electrical power u i of each motor, i = (u - k_v thetadot) / R),
MuJoCo's integrated by the trapezoidal rule over its steps.

On the ground (run 3, trunk on its guide, ``ground_run3``): open-loop voltages would let the
two runs drift apart once the contact laws differ, so the run is closed loop in both: our
built-in PD law on its raised-cosine reference (continuous), and the same law in MuJoCo
evaluated at every RK4 step from its state and held over the step, the 24 V saturation in
both. Reported side by side, not tuned: duty factor, ground clearance, consumed energy.

    python benchmarks/mujoco_agreement.py [--plot docs/mujoco_agreement.png]
"""
from __future__ import annotations

import argparse
import warnings

import numpy as np

import biobiped
import biobiped.mujoco as bm

DURATION = 2.0
MJ_STEP = 1e-5
RTOL = 1e-8


def exact(c):
    """The losses set equal in both engines."""
    c.winding_band = 0.0
    c.motor_efficiency = np.ones((2, 3))
    c.joint_coulomb = np.zeros((2, 3))
    c.motor_coulomb = np.zeros((2, 3))
    c.mirror_legs = 0
    return c


def config(run):
    c = exact(biobiped.experiment(run))
    c.rtol = RTOL
    return c


def voltages(c, duration=DURATION):
    """The voltages of our built-in PD run at each control instant k T: (n, 2, 3)."""
    sim = biobiped.Simulator(c, rate=0.0)
    n = int(round(duration / sim.period))
    U = np.zeros((n, 2, 3))
    for k in range(n):
        U[k] = np.asarray(sim.observe()["u"])
        sim.step(1)
    return U


def ours(c, U):
    """Our run under the held voltages U: (t, joint angles (n+1, 6), energy (2, 3))."""
    sim = biobiped.Simulator(c, rate=1.0 / c.control_period)
    for k in range(len(U)):
        sim.set_control(voltage=U[k])
        sim.step(1)
    r = sim.result()
    q = np.asarray(r.q).reshape(len(r.t), 6)
    return np.asarray(r.t), q, np.asarray(r.metrics["energy_whole"])


def mujoco_run(c, U, step=MJ_STEP, integrator="RK4"):
    """MuJoCo's run of the exported model under U (held over each control period)."""
    import mujoco
    from mujoco import rollout
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bm.ExportWarning)
        m = mujoco.MjModel.from_xml_string(bm.export(c))
    m.opt.timestep = step
    m.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    d = mujoco.MjData(m)
    x0, _ = biobiped.sim.initial_state(c)
    bm.set_state(c, m, d, x0)
    mujoco.mj_forward(m, d)
    per = int(round(c.control_period / step))
    act = [(bm.LEG_NAMES.index(m.actuator(i).name.split("_")[0]),
            bm.JOINT_NAMES.index(m.actuator(i).name.split("_")[1])) for i in range(m.nu)]
    ctrl = np.repeat(np.array([[Uk[l, j] for l, j in act] for Uk in U]), per, axis=0)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.zeros(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, s0, spec)
    state, _ = rollout.rollout(m, d, s0[None], ctrl[None])
    S = np.vstack([s0[None], state[0]])
    qpos, qvel = S[:, 1:1 + m.nq], S[:, 1 + m.nq:1 + m.nq + m.nv]
    jq = [m.joint(f"{leg}_{jn}").qposadr[0] for leg in bm.LEG_NAMES for jn in bm.JOINT_NAMES]
    q = qpos[::per, jq]
    # actuator velocity: the rotor's speed (a u-SEA's slide scaled by its gear 1/r_m)
    gear = m.actuator_gear[:, 0]
    dof = [m.jnt_dofadr[m.actuator_trnid[i, 0]] for i in range(m.nu)]
    w = qvel[:, dof] * gear[None, :]
    energy = np.zeros((2, 3))
    for i, (l, j) in enumerate(act):
        R, kv = float(c.motor_resistance[l][j]), float(c.motor_kv[l][j])
        u = ctrl[:, i]
        pa = np.maximum(u * (u - kv * w[:-1, i]) / R, 0.0)
        pb = np.maximum(u * (u - kv * w[1:, i]) / R, 0.0)
        energy[l, j] = 0.5 * step * float(np.sum(pa + pb))
    return np.arange(len(q)) * c.control_period, q, energy


def agreement(run, step=MJ_STEP):
    c = config(run)
    U = voltages(c)
    t, qo, eo = ours(c, U)
    tm, qm, em = mujoco_run(c, U, step)
    n = min(len(qo), len(qm))
    rms = float(np.sqrt(np.mean((qo[:n] - qm[:n]) ** 2)))
    de = float(abs(em.sum() - eo.sum()) / eo.sum())
    return dict(run=run, rms=rms, energy_ours=float(eo.sum()), energy_mujoco=float(em.sum()),
                energy_rel=de, t=t[:n], q_ours=qo[:n], q_mujoco=qm[:n])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot", default=None)
    a = ap.parse_args(argv)
    res = [agreement(r) for r in (1, 2)]
    for r in res:
        print(f"run {r['run']}: joint angles RMS {r['rms']:.2e} rad, energy ours "
              f"{r['energy_ours']:.4f} J, MuJoCo {r['energy_mujoco']:.4f} J "
              f"({100 * r['energy_rel']:.3f} %)")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        for ax, r in zip(axes, res):
            for k, name in enumerate(("hip", "knee", "ankle")):
                ax.plot(r["t"], r["q_ours"][:, k], color=f"C{k}", lw=2.5, alpha=0.5,
                        label=f"left {name}, biobiped")
                ax.plot(r["t"], r["q_mujoco"][:, k], color=f"C{k}", lw=1, ls="--",
                        label=f"left {name}, MuJoCo RK4")
            ax.set_title(f"run {r['run']} in the air, the same voltages: RMS {r['rms']:.1e} rad, "
                         f"energy {r['energy_ours']:.2f} J vs {r['energy_mujoco']:.2f} J")
            ax.set_ylabel("joint angle [rad]")
        axes[0].legend(ncol=3, fontsize=7)
        axes[1].set_xlabel("t [s]")
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)
        print(f"wrote {a.plot}")


if __name__ == "__main__":
    main()


def ground_run3(duration=5.0, step=2e-5):
    """Run 3 on the ground in both engines, closed loop: our built-in PD law (continuous) and
    the same law in MuJoCo's loop, evaluated at every MuJoCo step (RK4) from the state and our
    raised-cosine reference (the voltage held over the step). The same model with the losses
    of `exact`. Returns {engine: (duty factor per leg, clearance per leg [m], energy [J])}."""
    import mujoco
    c = exact(biobiped.experiment(3))
    c.rtol = 1e-6
    r = biobiped.simulate(c, duration, rate=500.0)
    out = {"biobiped": (np.asarray(r.metrics["duty_factor"]),
                        np.asarray(r.metrics["ground_clearance"]),
                        float(np.sum(r.metrics["energy_whole"])))}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bm.ExportWarning)
        m = mujoco.MjModel.from_xml_string(bm.export(c))
    m.opt.timestep = step
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    d = mujoco.MjData(m)
    x0, _ = biobiped.sim.initial_state(c)
    bm.set_state(c, m, d, x0)
    mujoco.mj_forward(m, d)
    ref = biobiped.Simulator(c, rate=0.0)
    act = [(bm.LEG_NAMES.index(m.actuator(i).name.split("_")[0]),
            bm.JOINT_NAMES.index(m.actuator(i).name.split("_")[1])) for i in range(m.nu)]
    kp = np.array([np.asarray(c.kp)[l][j] for l, j in act])
    kd = np.array([np.asarray(c.kd)[l][j] for l, j in act])
    R = np.array([np.asarray(c.motor_resistance)[l][j] for l, j in act])
    kv = np.array([np.asarray(c.motor_kv)[l][j] for l, j in act])
    gear = m.actuator_gear[:, 0]
    lim = float(c.voltage_limit)
    n = int(round(duration / step))
    skip = int(round(float(c.metrics_skip) / step))
    feet = [[m.geom(f"{leg}_{p}").id for p in ("heel", "toe")] for leg in bm.LEG_NAMES]
    sites = [[m.site(f"{leg}_{p}").id for p in ("heel", "toe")] for leg in bm.LEG_NAMES]
    touch = np.zeros((n, 2), bool)
    low = np.zeros((n, 2))
    energy = 0.0
    f6 = np.zeros(6)
    for k in range(n):
        th_ref, thd_ref = ref.builtin_reference(k * step)
        th_ref, thd_ref = np.asarray(th_ref), np.asarray(thd_ref)
        th = d.actuator_length.copy()
        thd = d.actuator_velocity.copy()
        u = np.array([kp[i] * (th_ref[l, j] - th[i]) + kd[i] * (thd_ref[l, j] - thd[i])
                      for i, (l, j) in enumerate(act)])
        u = np.clip(u, -lim, lim)
        d.ctrl[:] = u
        p0 = np.maximum(u * (u - kv * thd) / R, 0.0)
        mujoco.mj_step(m, d)
        p1 = np.maximum(u * (u - kv * d.actuator_velocity) / R, 0.0)
        energy += 0.5 * step * float(np.sum(p0 + p1))
        for l in range(2):
            low[k, l] = min(d.site_xpos[s][2] for s in sites[l])
        for i in range(d.ncon):
            con = d.contact[i]
            g = con.geom2 if con.geom1 == m.geom("ground").id else con.geom1
            for l in range(2):
                if g in feet[l]:
                    mujoco.mj_contactForce(m, d, i, f6)
                    if f6[0] > 0:
                        touch[k, l] = True
    duty, clear = np.zeros(2), np.zeros(2)
    for l in range(2):
        tl = touch[skip:, l]
        duty[l] = tl.mean()
        # complete flights: from a lift-off to the next touch-down
        peaks, start = [], None
        for k in range(1, len(tl)):
            if tl[k - 1] and not tl[k]:
                start = k
            elif start is not None and not tl[k - 1] and tl[k]:
                peaks.append(low[skip + start:skip + k, l].max())
                start = None
        clear[l] = np.mean(peaks) if peaks else 0.0
    out["MuJoCo"] = (duty, clear, energy)
    return out
