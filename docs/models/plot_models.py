"""The pictures of the shipped model variants (docs/models/*.png) and the figures of
docs/simulator.md, "Motors: sea, none, direct": each model's run 3 on the guide (the planar
model free in the plane), joint angles and total ground force over 2 s, and the 5 s metrics.

    PYTHONPATH=python python docs/models/plot_models.py
"""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import biobiped  # noqa: E402
import biobiped.model as bm  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
NAMES = ("biobiped1", "biobiped1_no_ankle_motors", "biobiped1_rigid", "biobiped1_planar")


def main():
    for name in NAMES:
        m = biobiped.load_model(bm.MODELS[name], variant="run3")
        r = biobiped.simulate(m, 5.0)
        e = r.metrics
        print(f"{name}: energy per leg {e['energy_leg']:.1f} J (hip, knee, ankle "
              f"{', '.join(f'{x:.1f}' for x in e['energy_joint'])}), hop height "
              f"{1000 * e['hop_height']:.1f} mm over {e['nflights']} flights, duty factor "
              f"{e['duty_factor'][0]:.2f}, peak GRF {e['peak_grf']:.2f} mg")
        s = biobiped.simulate(m, 2.0, rate=500)
        t = s.t
        fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
        for j, jn in enumerate(("hip", "knee", "ankle")):
            ax[0].plot(t, s.series["q"][:, 0, j], label=jn)
        ax[0].set_ylabel("left joint angle [rad]")
        ax[0].legend(loc="upper right", fontsize=8)
        ax[1].plot(t, s.series["grf_y"].sum(axis=(1, 2)), color="k")
        ax[1].set_ylabel("total vertical GRF [N]")
        ax[1].set_xlabel("t [s]")
        ax[0].set_title(f"models/{name}.json, variant run3: 2 s")
        fig.tight_layout()
        fig.savefig(os.path.join(HERE, name + ".png"), dpi=80)
        plt.close(fig)


if __name__ == "__main__":
    main()
