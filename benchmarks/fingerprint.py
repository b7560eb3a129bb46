"""Bit-identity fingerprint of the simulator, for changes that must not change any result.

    python benchmarks/fingerprint.py [--save FILE] [--compare FILE]

Runs experiments 0-4 with mirrored legs on and off under all four integrators (the explicit
ones for 2 s, and not on the hopping runs without mirroring), a Python controller, a
trajectory and the alternate gait, and hashes every metric but the right-hand-side count,
the final state and every output channel at 500 Hz (``--exclude`` leaves named ones out). One line per case: its name, the hash (12 hex digits) and the
accepted steps. ``--compare`` exits 1 and names the cases whose hash differs from a file that
``--save`` wrote. Used for the exact shortcuts of docs/simulator.md, "Cost of a step": a
rewrite of the arithmetic that keeps every hash is bit for bit the same simulator. It takes a
few seconds.
"""
from __future__ import annotations

import argparse
import hashlib
import sys

import numpy as np

import biobiped


#: Output channels and metrics left out of the hashes (``--exclude``): those added since the
#: file compared with was saved, so that a build with more channels compares with an older one.
EXCLUDE = set()


def _hash(r, metrics=True) -> str:
    h = hashlib.sha1()
    if metrics:
        for k in sorted(set(r.metrics) - {"nrhs"} - EXCLUDE):
            h.update(repr(r.metrics[k]).encode())
    # The time series by name (dir() does not list them: they live in r.series), then the
    # arrays among the attributes (t, x_end).
    arrays = dict(r.series)
    for name in dir(r):
        v = getattr(r, name, None)
        if isinstance(v, np.ndarray):
            arrays[name] = v
    for name in sorted(set(arrays) - EXCLUDE):
        h.update(name.encode())
        h.update(np.ascontiguousarray(arrays[name]).tobytes())
    return h.hexdigest()[:12]


def cases():
    """(name, hash, steps) of every case."""
    for e in range(5):
        for mirror in (1, 0):
            for integ, extra in ((0, {}), (1, {"h_fixed": 5e-4}), (2, {}), (3, {"h_fixed": 1e-4})):
                if integ in (2, 3) and e in (3, 4) and mirror == 0:
                    continue
                c = biobiped.experiment(e)
                c.mirror_legs = mirror
                c.integrator = integ
                for k, v in extra.items():
                    setattr(c, k, v)
                try:
                    r = biobiped.simulate(c, 2.0 if integ in (2, 3) else 10.0, rate=500,
                                          progress=False)
                except biobiped.SimulationError as err:
                    r = err.result
                yield f"run {e} mirror {mirror} integrator {integ}", _hash(r), r.metrics["nsteps"]

    def voltage(t, obs):
        return {"voltage": np.full((2, 3), 2.0 * np.sin(10 * t))}

    r = biobiped.simulate(biobiped.experiment(3), 2.0, controller=voltage, rate=500,
                          progress=False)
    yield "controller", _hash(r, metrics=False), r.metrics["nsteps"]
    tt = np.linspace(0, 2, 41)
    th = np.zeros((41, 2, 3)) + 0.3 + 0.1 * np.sin(tt)[:, None, None]
    r = biobiped.simulate(biobiped.experiment(4), 2.0, trajectory=(tt, th), rate=500,
                          progress=False)
    yield "trajectory", _hash(r, metrics=False), r.metrics["nsteps"]
    c = biobiped.experiment(3)
    c.phase = [0.0, 0.5]
    r = biobiped.simulate(c, 5.0, rate=500, progress=False)
    yield "alternate gait", _hash(r), r.metrics["nsteps"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--save", help="write the lines to this file")
    ap.add_argument("--compare", help="compare with the lines of this file")
    ap.add_argument("--exclude", default="",
                    help="comma-separated output channels and metrics to leave out of the "
                         "hashes (those added since the compared file was saved)")
    a = ap.parse_args(argv)
    EXCLUDE.update(n for n in a.exclude.split(",") if n)
    lines = []
    for name, h, steps in cases():
        lines.append(f"{name}: {h} {steps}")
        print(lines[-1], flush=True)
    if a.save:
        with open(a.save, "w") as f:
            f.write("\n".join(lines) + "\n")
    if a.compare:
        with open(a.compare) as f:
            old = dict(line.rstrip("\n").split(": ", 1) for line in f if ": " in line)
        new = dict(line.split(": ", 1) for line in lines)
        differ = [k for k in new if old.get(k) != new[k]]
        print("identical" if not differ else "differs: " + "; ".join(differ))
        return 1 if differ else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
