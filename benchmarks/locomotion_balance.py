"""The figure docs/locomotion_balance.png: BioBiped1 standing on the planar root under
biobiped.control.BalanceController (flat-footed posture), unpushed and after horizontal pushes
at the trunk (docs/locomotion.md, "Balance"; the figures are tests/python/test_locomotion.py's).

    PYTHONPATH=python python benchmarks/locomotion_balance.py
"""
import numpy as np, matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import biobiped
from biobiped.control import BalanceController, balance_model, push_state

cfg = balance_model(3)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
for imp in (0.0, 2.0, 4.0, 5.0, -0.5, -1.0):
    r = biobiped.simulate(cfg, 10.0, controller=BalanceController(cfg),
                          x0=push_state(cfg, imp), rate=200)
    p = np.degrees(r.pitch)
    fell = np.abs(p) > 2
    lab = f"push {imp:+g} N s" + (f" (|pitch| > 2 deg at {r.t[np.argmax(fell)]:.2f} s)" if fell.any() else "")
    print(lab, "max |pitch|", np.abs(p).max(), "x range", r.x.min(), r.x.max(), "x end", r.x[-1])
    k = r.t <= (r.t[np.argmax(fell)] + 0.3 if fell.any() else 10.0)
    ax1.plot(r.t[k], p[k], label=lab)
    ax2.plot(r.t[k], 100 * r.x[k], label=lab)
ax1.axhspan(-2, 2, color="0.88", label="target: within 2 deg")
ax1.set_ylim(-10, 10); ax1.set_xlabel("t [s]"); ax1.set_ylabel("trunk pitch [deg] (> 0 leans back)")
ax1.set_title("balance on the planar root: pitch")
ax2.set_ylim(-15, 15); ax2.set_xlabel("t [s]"); ax2.set_ylabel("hip forward position x [cm]")
ax2.set_title("hip position (push at t = 0 as a trunk speed change)")
ax1.legend(fontsize=7, loc="lower right")
fig.tight_layout()
fig.savefig("docs/locomotion_balance.png", dpi=110)
