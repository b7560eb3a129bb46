"""The figure docs/planar_standing.png: BioBiped1 (run 3) standing on a planar root with the
stretched set-points held, from the initial state and from the stance settled 3 s on the guide
(docs/simulator.md, "The trunk"; the figures are tests/c/sim/test_sim_planar.c's).

    python benchmarks/planar_standing.py
"""
import numpy as np, matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import biobiped

def standing(x0=None, mode="planar"):
    c = biobiped.experiment(3); c.trunk_mode = mode
    s = biobiped.Simulator(c, rate=1000, x0=x0)
    th = s.result().setpoints["theta_stretched"]
    s.set_control(theta_desired=th, thetadot_desired=np.zeros((2, 3)), interpolate=False)
    s.reset(x0)
    s.advance_to(5.0)
    return s.result()

a = standing()
g = standing(mode="guide")
xg = g.x_end
x0 = np.concatenate([[xg[0], 0, 0], xg[1:7], [0, 0, 0], xg[8:14], xg[14:]])
b = standing(x0)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
for r, lab in ((a, "from the initial state"), (b, "from the stance settled 3 s on the guide")):
    ax1.plot(r.t, np.degrees(r.pitch), label=lab)
    ax2.plot(r.t, np.degrees(r.pitch), label=lab)
for ax in (ax1, ax2):
    ax.axhspan(-1, 1, color="0.85", label="within 1 deg")
    ax.set_xlabel("t [s]"); ax.set_ylabel("trunk pitch [deg] (> 0: leaning back)")
ax1.set_title("BioBiped1 (run 3) standing on a planar root, set-points held")
ax2.set_xlim(0, 1.0); ax2.set_ylim(-40, 10); ax2.set_title("the first second")
ax1.legend(fontsize=8, loc="lower left")
ax1.text(1.9, -60, "fallen: after about 1 s the trunk lies below\nthe ground (only heel and toe touch it)",
         fontsize=8)
fig.tight_layout()
fig.savefig("docs/planar_standing.png", dpi=110)
for r, n in ((a, "a"), (b, "b")):
    p = np.abs(np.degrees(r.pitch))
    print(n, "1deg", r.t[np.argmax(p > 1)], "10deg", r.t[np.argmax(p > 10)], "90deg", r.t[np.argmax(p > 90)], "max", p.max(), "x end", r.x[-1])
