"""Environment steps per second and simulated seconds per wall second of a random policy, on
one core: biobiped.gym.HopEnv at 50 Hz control beside gymnasium's Hopper-v5 (if mujoco is
installed), in the same run (docs/gym.md).

    PYTHONPATH=python python benchmarks/bench_gym.py [seconds per case]
"""
import sys, time
import numpy as np
import gymnasium
import biobiped.gym  # noqa: F401  (registers BioBiped/*)


def bench(make, seconds):
    env = make()
    env.action_space.seed(0)
    env.reset(seed=0)
    n = episodes = 0
    sim_t = 0.0
    w = time.perf_counter()
    while time.perf_counter() - w < seconds:
        _, _, te, tr, _ = env.step(env.action_space.sample())
        n += 1
        sim_t += env.unwrapped.dt
        if te or tr:
            episodes += 1
            env.reset()
    wall = time.perf_counter() - w
    return n / wall, sim_t / wall, episodes, env.unwrapped.dt


seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 10.0
cases = [(f"BioBiped/{t}-v0 {c}", lambda t=t, c=c: gymnasium.make(f"BioBiped/{t}-v0", control=c))
         for t in ("Hop", "Forward", "Balance") for c in ("voltage", "setpoint")]
try:
    import mujoco  # noqa: F401
    cases.append(("Hopper-v5", lambda: gymnasium.make("Hopper-v5")))
except ImportError:
    pass
print(f"{'environment':32s} {'steps/s':>9s} {'sim s/wall s':>13s} {'episodes':>9s} {'dt [s]':>7s}")
for name, make in cases:
    try:
        sps, rt, ep, dt = bench(make, seconds)
    except ImportError as e:   # Hopper-v5 imports imageio for its renderer
        print(f"{name:32s} not available here: {type(e).__name__}: {e}")
        continue
    print(f"{name:32s} {sps:9.0f} {rt:13.1f} {ep:9d} {dt:7.3f}")
