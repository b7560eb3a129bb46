"""Both engines on the same robot at the same accuracy: biobiped's simulator against MuJoCo
on the model biobiped.mujoco.export writes (issue 21, docs/mujoco.md "Both engines").

    python benchmarks/bench_mujoco.py [--duration 2] [--repeat 2] [--only run3] [--json]
    python benchmarks/bench_mujoco.py --batch [--runs 200] [--threads 2]

Workloads: Table III's runs 1-4 (biobiped.experiment(n), the variants run1-run4 of
models/biobiped1.json) and run 3 of models/biobiped1_planar.json (free planar trunk), each for
--duration seconds of the built-in motion: the PD law of every motor on its raised-cosine
reference. The same model in both engines: the losses MuJoCo cannot express off in ours
(Coulomb friction, gear efficiency 1, winding band 0); the control is the same law in MuJoCo,
exactly: a `general` actuator whose bias is the PD's feedback,
force = k_t/R (kp theta_ref + kd thetadot_ref) - k_t/R kp theta - k_t/R (kd + k_v) thetadot,
with the reference part as the control, precomputed at every MuJoCo step and held over it, so
that MuJoCo runs open-loop through mujoco.rollout (its steps in C, no Python per step). The
supply's saturation is not in MuJoCo's law: the table says where ours saturates (none of these
workloads does). The ground is the only difference (Hunt-Crossley against MuJoCo's soft
contact), so each engine is measured against its own converged run.

Accuracy: the consumed energy (eq. (27), positive electrical power summed over the six motors,
MuJoCo's by the trapezoidal rule over its steps) within 1 % of that engine's own converged
value (ours adaptive at rtol 1e-9; MuJoCo's RK4 at 5 us). For each engine and method the
coarsest setting of a ladder that reaches it and stays within it at every finer setting: ours adaptive (rtol 1e-2 ... 1e-7) and fixed-step
ROS34PW2 (h 2 ms ... 10 us); MuJoCo implicitfast and RK4 (timestep 2 ms ... 10 us). Speed:
simulated seconds per wall second, one core, this process, best of --repeat.

--batch: 200 runs of run 4 with GAS stiffness varied over 0.5x-1.5x, MuJoCo's rollout (a
model per run, --threads MjData, the GIL released) against biobiped.simulate_many with the same
threads, each engine at the setting its run-4 row chose.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings

import numpy as np

import biobiped
import biobiped.mujoco as bm

try:
    import mujoco
    from mujoco import rollout
except ImportError:  # pragma: no cover
    sys.exit(bm.INSTALL_HINT)

RTOLS = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6, 1e-7)
HS = (2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5)
MJ_STEPS = (2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5)
REF_RTOL, REF_DT = 1e-9, 5e-6
TOL = 0.01
CHUNK = 100_000  # MuJoCo steps per rollout call (memory)


def workload(name):
    if name == "planar":
        c = biobiped.load_model("biobiped1_planar", "run3")
    else:
        c = biobiped.experiment(int(name[-1]))
    c.joint_coulomb = np.zeros((2, 3))
    c.motor_coulomb = np.zeros((2, 3))
    c.motor_efficiency = np.ones((2, 3))
    c.winding_band = 0.0
    c.max_steps = 10**8
    return c


# ---- ours --------------------------------------------------------------------------------

def ours(c, T, rtol=None, h=None):
    c = c.copy()
    if h is not None:
        c.integrator, c.h_fixed = 1, h
    else:
        c.integrator, c.rtol = 0, rtol
    sim = biobiped.Simulator(c, rate=0.0)
    w = time.perf_counter()
    sim.advance_to(T)
    wall = time.perf_counter() - w
    m = sim.result().metrics
    return float(np.sum(m["energy_whole"])), wall, float(np.max(m["max_command_voltage"]))


# ---- MuJoCo ------------------------------------------------------------------------------

class MJ:
    """The exported model with the PD law in its actuators, and its reference."""

    def __init__(self, c, integrator, dt):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", bm.ExportWarning)
            m = mujoco.MjModel.from_xml_string(bm.export(c))
        m.opt.integrator = {"implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
                            "RK4": mujoco.mjtIntegrator.mjINT_RK4}[integrator]
        m.opt.timestep = dt
        self.act = [(bm.LEG_NAMES.index(m.actuator(i).name.split("_")[0]),
                     bm.JOINT_NAMES.index(m.actuator(i).name.split("_")[1]))
                    for i in range(m.nu)]
        pick = lambda f: np.array([np.asarray(f)[l][j] for l, j in self.act], dtype=float)
        self.kp, self.kd = pick(c.kp), pick(c.kd)
        self.R, self.kt, self.kv = pick(c.motor_resistance), pick(c.motor_kt), pick(c.motor_kv)
        g = self.kt / self.R
        m.actuator_ctrllimited[:] = 0
        m.actuator_biasprm[:, 0] = 0.0
        m.actuator_biasprm[:, 1] = -g * self.kp
        m.actuator_biasprm[:, 2] = -g * (self.kd + self.kv)
        self.m, self.c, self.dt = m, c, dt
        self.gear = m.actuator_gear[:, 0].copy()
        self.dof = np.array([m.jnt_dofadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
        self.adr = np.array([m.jnt_qposadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
        sim = biobiped.Simulator(c, rate=0.0)
        sim.step(1)
        sp = sim.result().setpoints
        self.ths, self.thb = pick(sp["theta_stretched"]), pick(sp["theta_bent"])
        self.phase = np.array([np.asarray(c.phase)[l] for l, _ in self.act], dtype=float)

    def reference(self, t):
        """The built-in raised cosine (docs/simulator.md) at times t: (n, nu) each."""
        a = 2 * np.pi * (t[:, None] / self.c.period + self.phase[None, :])
        d = (self.thb - self.ths)[None, :]
        th = self.ths[None, :] + d * (1 - np.cos(a)) / 2
        thd = d * np.sin(a) / 2 * 2 * np.pi / self.c.period
        return th, thd

    def initial(self):
        d = mujoco.MjData(self.m)
        x0, _ = biobiped.sim.initial_state(self.c)
        bm.set_state(self.c, self.m, d, x0)
        mujoco.mj_forward(self.m, d)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        s0 = np.empty(mujoco.mj_stateSize(self.m, spec))
        mujoco.mj_getState(self.m, d, s0, spec)
        return d, s0

    def controls(self, T):
        n = int(round(T / self.dt))
        t = np.arange(n) * self.dt
        th, thd = self.reference(t)
        return self.kp * th + self.kd * thd, th, thd

    def run(self, T, energy=True):
        """(energy [J] or None, wall [s]): rollout in chunks, the energy from the states."""
        d, s0 = self.initial()
        ctrl, th, thd = self.controls(T)
        m, nq = self.m, self.m.nq
        wall, E, s = 0.0, 0.0, s0
        for a in range(0, len(ctrl), CHUNK):
            cc = ctrl[a:a + CHUNK]
            w = time.perf_counter()
            state, _ = rollout.rollout(m, d, s[None], cc[None])
            wall += time.perf_counter() - w
            S = np.vstack([s[None], state[0]])
            s = state[0, -1].copy()
            if not np.all(np.isfinite(s)):
                return float("nan"), wall
            if energy:
                qp = S[:, 1 + self.adr] * self.gear
                qv = S[:, 1 + nq + self.dof] * self.gear
                p = []
                for k in (slice(0, -1), slice(1, None)):
                    u = self.kp * (th[a:a + CHUNK] - qp[k]) + self.kd * (thd[a:a + CHUNK] - qv[k])
                    p.append(np.maximum(u * (u - self.kv * qv[k]) / self.R, 0.0).sum(axis=1))
                E += 0.5 * self.dt * float(np.sum(p[0] + p[1]))
        return E, wall


def mj(c, T, integrator, dt, energy=True):
    return MJ(c, integrator, dt).run(T, energy)


def coarsest(ladder, fn, ref):
    """The coarsest setting of the ladder (coarse to fine) whose energy is within TOL of ref
    and stays within it at every finer setting (so that a lucky coarse step that happens to
    land near ref is not chosen), and the errors of all."""
    errs = {}
    for s in ladder:
        try:
            e = fn(s)
        except Exception:
            e = float("nan")
        errs[s] = abs(e - ref) / ref if np.isfinite(e) else float("inf")
    chosen = None
    for s in reversed(ladder):
        if errs[s] > TOL:
            break
        chosen = s
    return chosen, errs


def best_wall(fn, repeat):
    return min(fn() for _ in range(repeat))


def bench(name, T, repeat):
    c = workload(name)
    e_ref, _, vmax = ours(c, T, rtol=REF_RTOL)
    rows = []
    for label, ladder, fn in (
            ("adaptive ROS34PW2, rtol", RTOLS, lambda s: ours(c, T, rtol=s)),
            ("fixed ROS34PW2, h [s]", HS, lambda s: ours(c, T, h=s))):
        s, errs = coarsest(ladder, lambda s: fn(s)[0], e_ref)
        if s is None:
            rows.append(dict(engine="biobiped", method=label, setting=None, errs=errs))
            continue
        wall = best_wall(lambda: fn(s)[1], repeat)
        rows.append(dict(engine="biobiped", method=label, setting=s, err=errs[s], wall=wall,
                         speed=T / wall, errs=errs))
    m_ref, _ = mj(c, T, "RK4", REF_DT)
    for integ in ("implicitfast", "RK4"):
        s, errs = coarsest(MJ_STEPS, lambda s: mj(c, T, integ, s)[0], m_ref)
        if s is None:
            rows.append(dict(engine="MuJoCo", method=f"{integ}, timestep [s]", setting=None,
                             errs=errs))
            continue
        wall = best_wall(lambda: mj(c, T, integ, s, energy=False)[1], repeat)
        rows.append(dict(engine="MuJoCo", method=f"{integ}, timestep [s]", setting=s,
                         err=errs[s], wall=wall, speed=T / wall, errs=errs))
    return dict(workload=name, energy_ours=e_ref, energy_mujoco=m_ref, max_voltage=vmax,
                limit=float(c.voltage_limit), rows=rows)


def batch(T, nruns, threads, rtol, mj_integ, mj_dt):
    """MuJoCo's rollout over nruns models (GAS stiffness varied) against simulate_many."""
    base = workload("run4")
    scales = np.linspace(0.5, 1.5, nruns)
    cfgs = []
    for f in scales:
        c = base.copy()
        for leg in c.legs:
            leg.gas.k = leg.gas.k * f
        c.rtol = rtol
        cfgs.append(c)
    w = time.perf_counter()
    runs = biobiped.simulate_many(cfgs, T, threads=threads)
    ours_wall = time.perf_counter() - w
    assert len(runs) == nruns
    one = MJ(base, mj_integ, mj_dt)
    models = []
    tid = one.m.tendon("left_gas").id, one.m.tendon("right_gas").id
    for f in scales:
        m = MJ(base, mj_integ, mj_dt).m
        for t in tid:
            m.tendon_stiffness[t] *= f
        models.append(m)
    d, s0 = one.initial()
    ctrl, _, _ = one.controls(T)
    datas = [mujoco.MjData(models[0]) for _ in range(threads)]
    w = time.perf_counter()
    state, _ = rollout.rollout(models, datas, s0[None], ctrl[None])
    mj_wall = time.perf_counter() - w
    ok = int(np.sum(np.all(np.isfinite(state[:, -1]), axis=1)))
    return dict(runs=nruns, threads=threads, duration=T, ours_wall=ours_wall, ours_rtol=rtol,
                mujoco_wall=mj_wall, mujoco=f"{mj_integ} {mj_dt:g} s", mujoco_finite=ok,
                ratio=mj_wall / ours_wall)


def fmt(v):
    return "-" if v is None else f"{v:g}"


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=2.0)
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--only", default=None, help="one workload: run1..run4 or planar")
    p.add_argument("--batch", action="store_true")
    p.add_argument("--runs", type=int, default=200)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--rtol", type=float, default=1e-4, help="--batch: ours")
    p.add_argument("--mj", default="implicitfast 1e-4", help="--batch: MuJoCo's integrator, step")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if a.batch:
        integ, dt = a.mj.split()
        r = batch(a.duration, a.runs, a.threads, a.rtol, integ, float(dt))
        r["load"] = os.getloadavg()[0]
        print(json.dumps(r, indent=1) if a.json else
              f"{r['runs']} runs of run 4 (GAS k x0.5..1.5), {r['duration']:g} s, "
              f"{r['threads']} threads, load {r['load']:.2f}: simulate_many (rtol "
              f"{r['ours_rtol']:g}) {r['ours_wall']:.2f} s, MuJoCo rollout ({r['mujoco']}) "
              f"{r['mujoco_wall']:.2f} s ({r['mujoco_finite']} finite): MuJoCo / ours "
              f"{r['ratio']:.2f}x")
        return 0
    names = [a.only] if a.only else ["run1", "run2", "run3", "run4", "planar"]
    out = []
    for n in names:
        r = bench(n, a.duration, a.repeat)
        out.append(r)
        if a.json:
            continue
        print(f"{n}: converged energy ours {r['energy_ours']:.3f} J, MuJoCo "
              f"{r['energy_mujoco']:.3f} J; ours' largest demand {r['max_voltage']:.1f} V "
              f"(limit {r['limit']:g}); load {os.getloadavg()[0]:.2f}", flush=True)
        for row in r["rows"]:
            print(f"    ladder: " + ", ".join(f"{fmt(k)} {v:.1e}" for k, v in row["errs"].items()))
            if row["setting"] is None:
                print(f"  {row['engine']:9} {row['method']:26} none within 1 %: "
                      + ", ".join(f"{fmt(k)} {v:.1e}" for k, v in row["errs"].items()))
            else:
                print(f"  {row['engine']:9} {row['method']:26} {fmt(row['setting']):>7}  "
                      f"energy error {row['err']:.1e}  wall {row['wall']:.4f} s  "
                      f"{row['speed']:8.1f} sim s / wall s", flush=True)
    if a.json:
        print(json.dumps(out, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
