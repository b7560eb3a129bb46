"""Both engines on the same robot at the same accuracy: biobiped's simulator against MuJoCo
on the model biobiped.mujoco.export writes (issue 21, docs/mujoco.md).

    python benchmarks/bench_mujoco.py [--duration 1.0] [--repeat 3] [--json]

The workload is a passive drop of run 3's robot (trunk on the vertical guide, the run's five
structures): released 5 cm above its standing height with every motor shorted (0 V: the
back-EMF brakes the rotors), it lands on heel and toe and folds at the knee. Both engines
run the same model with the parts MuJoCo cannot express switched off in ours (Coulomb
friction 0, gear efficiency 1, winding band 0; docs/mujoco.md), so each model is exactly the
other's but for the ground contact (Hunt-Crossley against MuJoCo's soft contact).

Accuracy is measured against each engine's own converged trajectory, not against the other
engine (the contact laws differ): ours at rtol 1e-10, MuJoCo's RK4 at 2.5e-6 s. The error of a
run is the RMS over 1 kHz samples of the hip height [m] and the six joint angles [rad]. Ours
runs at its default rtol (1e-4); MuJoCo, with implicitfast and with RK4, at the largest
timestep in a ladder (2 ms to 10 us) whose error is at most ours, or the finest with the
error it reaches. Speed: simulated seconds per wall second,
in this process, one core, best of --repeat; MuJoCo through mujoco.rollout (the steps in
C, no Python per step), ours through biobiped.Simulator (one call, in C).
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

RATE = 1000.0
DROP = 0.05
LADDER = (2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5, 1e-5)
REF_DT = 2.5e-6  # MuJoCo's reference: RK4 at a quarter of the ladder's finest step


def robot():
    c = biobiped.experiment(3)
    c.joint_coulomb = np.zeros((2, 3))
    c.motor_coulomb = np.zeros((2, 3))
    c.motor_efficiency = np.ones((2, 3))
    c.winding_band = 0.0
    c.max_steps = 10**8
    x0, _ = biobiped.sim.initial_state(c)
    x0[0] += DROP
    return c, x0


def samples_ours(c, x0, duration, rtol, atol=None):
    c = c.copy()
    c.rtol = rtol
    if atol is not None:
        c.atol = atol
    sim = biobiped.Simulator(c, rate=RATE, x0=x0)
    sim.set_control(voltage=np.zeros((2, 3)))
    w = time.perf_counter()
    sim.advance_to(duration)
    wall = time.perf_counter() - w
    r = sim.result()
    y = np.column_stack([r.z, np.reshape(r.q, (len(r.t), 6))])
    return y, wall


def mujoco_model(c, integrator, dt):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bm.ExportWarning)
        m = mujoco.MjModel.from_xml_string(bm.export(c))
    m.opt.integrator = {"implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
                        "RK4": mujoco.mjtIntegrator.mjINT_RK4}[integrator]
    m.opt.timestep = dt
    return m


def samples_mujoco(c, x0, duration, integrator, dt):
    m = mujoco_model(c, integrator, dt)
    d = mujoco.MjData(m)
    bm.set_state(c, m, d, x0)
    d.ctrl[:] = 0.0
    mujoco.mj_forward(m, d)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, s0, spec)
    nstep = int(round(duration / dt))
    ctrl = np.zeros((1, nstep, m.nu))
    w = time.perf_counter()
    state, _ = rollout.rollout(m, d, s0[None, :], ctrl, nstep=nstep)
    wall = time.perf_counter() - w
    every = int(round(1.0 / (RATE * dt)))
    qpos = np.vstack([s0[1:1 + m.nq], state[0, every - 1::every, 1:1 + m.nq]])
    cols = [m.joint("root_z").qposadr[0]] + [
        m.joint(f"{leg}_{j}").qposadr[0] for leg in bm.LEG_NAMES for j in bm.JOINT_NAMES]
    return qpos[:, cols], wall


def rms(a, b):
    n = min(len(a), len(b))
    return float(np.sqrt(np.mean((a[:n] - b[:n]) ** 2)))


def best(fn, repeat):
    walls = []
    for _ in range(repeat):
        y, wall = fn()
        walls.append(wall)
    return y, min(walls)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=1.0)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    T = a.duration
    c, x0 = robot()
    ref_ours, _ = samples_ours(c, x0, T, 1e-10, 1e-10)
    y, wall = best(lambda: samples_ours(c, x0, T, c.rtol), a.repeat)
    rows = [{"engine": "biobiped", "method": f"ROS34PW2 adaptive, rtol {c.rtol:g} (default)",
             "error": rms(y, ref_ours), "wall": wall, "speed": T / wall}]
    target = rows[0]["error"]
    ref_mj, _ = samples_mujoco(c, x0, T, "RK4", REF_DT)
    ladder = {}
    for integ in ("implicitfast", "RK4"):
        chosen = None
        for dt in LADDER:
            try:
                ym, _ = samples_mujoco(c, x0, T, integ, dt)
                e = rms(ym, ref_mj) if np.all(np.isfinite(ym)) else float("inf")
            except Exception:  # an unstable step
                e = float("inf")
            ladder[f"{integ} {dt:g}"] = e
            if e <= target:
                chosen = dt
                break
        note = ""
        if chosen is None:  # none reaches ours: the finest, with the error it has
            chosen, note = LADDER[-1], f" (does not reach {target:.2g})"
        ym, wall = best(lambda: samples_mujoco(c, x0, T, integ, chosen), a.repeat)
        rows.append({"engine": "MuJoCo", "method": f"{integ}, timestep {chosen:g} s{note}",
                     "error": rms(ym, ref_mj), "wall": wall, "speed": T / wall})
    # The two converged trajectories side by side: what the contact laws alone change.
    between = rms(ref_ours, ref_mj)
    out = {"duration": T, "mujoco": mujoco.__version__, "load": os.getloadavg()[0],
           "rows": rows, "ladder": ladder, "engines_apart_rms": between}
    if a.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"passive drop of run 3's robot, {T:g} s simulated; MuJoCo {mujoco.__version__}; "
          f"load average {out['load']:.2f}")
    print(f"{'engine':9} {'method':58} {'RMS error':>10} {'wall [s]':>9} {'sim s / wall s':>15}")
    for r in rows:
        print(f"{r['engine']:9} {r['method']:58} {r['error']:10.2e} {r['wall']:9.4f} "
              f"{r['speed']:15.1f}")
    for r in rows[1:]:
        if np.isfinite(r["speed"]):
            print(f"biobiped / MuJoCo {r['method'].split(',')[0]}: "
                  f"{rows[0]['speed'] / r['speed']:.2f}x")
    print(f"MuJoCo's ladder (RMS error against its RK4 {REF_DT:g} s):",
          ", ".join(f"{k} {v:.2e}" for k, v in ladder.items()))
    print(f"the two converged trajectories differ by {between:.3g} RMS (the contact laws)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
