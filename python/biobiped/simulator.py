"""Step-by-step simulation: the MuJoCo / Gymnasium loop over the C simulator's data block.

>>> import biobiped
>>> sim = biobiped.Simulator(biobiped.experiment(3))
>>> for k in range(2000):                        # 2 s at the default 1 kHz control period
...     obs = sim.observe()                      # every channel now, named as in SimResult
...     sim.set_control(theta_desired=..., thetadot_desired=...)   # or voltage=...
...     sim.step()
>>> sim.result().energy                          # a SimResult of what has been run

The model lives in C (``bb_sim_model``), the state of the run in one ``bb_sim_data`` block;
``step`` releases the GIL and integrates with the model's adaptive integrator (sub-steps,
outputs and metrics on the way). docs/simulator.md, "Control", states the control modes.
"""
from __future__ import annotations

import math
import time

import numpy as np

from . import _core, sim as _simmod
from .sim import (CHANNEL_GROUPS, SimConfig, SimResult, SimulationError, _budget_config,
                  _progress_callback, _split, initial_state)

__all__ = ["Simulator", "CONTROL_KEYS"]

#: What a controller may return (a dict with some of these keys, or None to keep the inputs).
CONTROL_KEYS = ("voltage", "theta_desired", "thetadot_desired", "interpolate")

_GROUPS = tuple((name, g[4], *(g[3] or (1, 1))) for name, g in CHANNEL_GROUPS.items())
#: Without the budget, observe() leaves its channels out (they are NaN).
_GROUPS_NO_BUDGET = tuple(g for g in _GROUPS if not g[0].startswith("budget_"))


class Simulator:
    """A simulation of ``config`` that advances on request.

    ``copy.copy(sim)`` (or ``deepcopy``) is a checkpoint: an independent simulator at the
    same instant, with its own copy of the C data block and of the rows recorded so far;
    stepping one leaves the other unchanged. A Simulator cannot be pickled (the message says
    how to carry a run to another process).

    ``rate`` [Hz] samples the time series of :meth:`result` (0: metrics only). The control
    period ``config.control_period`` (default 1 ms) is the unit of :meth:`step`. ``stop``
    [s], when given, is a known end: no integrator step goes beyond it, so that stepping to it
    takes exactly the steps of ``simulate(config, stop)`` (the same numbers, bit for bit, for
    the built-in control). ``budget`` as for :func:`biobiped.simulate`: True integrates the
    energy budget, None (default) follows ``config.energy_budget``.

    Control (docs/simulator.md): every motor starts on the built-in PD control of the paper's
    raised cosine; :meth:`set_control` gives motors a voltage or a reference angle (with its
    speed) of their own, :meth:`set_trajectory` a tabulated reference.
    """

    def __init__(self, config: SimConfig, *, rate: float = 500.0, x0=None, stop=None,
                 budget=None):
        if not isinstance(config, SimConfig):
            raise TypeError(f"config: expected a SimConfig (biobiped.experiment(n)), got "
                            f"{type(config).__name__}")
        rate = _real(rate, "rate")
        if not (rate >= 0 and math.isfinite(rate)):
            raise ValueError(f"rate: must be a finite number of Hz >= 0 (got {rate})")
        self.config = _budget_config(config, budget).copy()
        self.period = float(self.config.control_period)
        self._sim = _core.Simulator(self.config._c_fields(), self.config._leg_tuples(), rate,
                                    _GROUPS if self.config.energy_budget else _GROUPS_NO_BUDGET,
                                    float(_simmod.MAX_OUTPUT_BYTES))
        self._names = None
        self._stop = None
        self._wall = 0.0
        self.reset(x0)
        if stop is not None:
            self.set_stop(stop)

    # A Simulator made without __init__ (Simulator.__new__(Simulator)) has no C block: every
    # call says so instead of failing on a missing attribute.
    _sim = None   # replaced below by _Uninitialised(), which says so on any use

    def __copy__(self):
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new.config = self.config.copy()
        new._sim = self._sim.copy()
        return new

    def __deepcopy__(self, memo):
        return self.__copy__()

    def __reduce_ex__(self, protocol):
        return self._sim.__reduce__()   # raises TypeError, saying how to checkpoint

    # ---- the loop ---------------------------------------------------------------------------

    def reset(self, x0=None):
        """Start over at time 0 from the initial state (``biobiped.sim.initial_state``) or
        from ``x0``; the control inputs stay as set."""
        self._sim.reset(None if x0 is None else np.asarray(x0, dtype=float))
        self._wall = 0.0

    def step(self, n: int = 1):
        """Advance by ``n`` control periods (``config.control_period`` each); the time after
        the k-th period since the reset is exactly k periods. Raises SimulationError (with
        the result so far) when the integrator fails, KeyboardInterrupt on Ctrl-C."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"n: expected an int number of control periods, got "
                            f"{type(n).__name__}")
        if n < 1:
            raise ValueError(f"n: must be >= 1 (got {n})")
        k = math.floor(self.time / self.period + 1e-9)
        most = self.max_duration
        if n > most / self.period + 1:
            shown = str(int(n)) if n < 10**15 else f"{float(n):.3g}" if n < 10**300 else \
                f"10**{len(str(int(n))) - 1}"
            raise ValueError(f"n: {shown} control periods of {self.period:g} s reach beyond the "
                             f"longest run of this model, {most:g} s (max_steps steps; raise "
                             f"config.max_steps to run longer)")
        self.advance_to((k + int(n)) * self.period)

    def advance_to(self, t: float, progress=None):
        """Advance to time ``t`` [s] (any time after the current one)."""
        t = _real(t, "t")
        if not math.isfinite(t):
            raise ValueError(f"t: must be a finite time [s] (got {t})")
        if self._stop is not None and abs(t - self._stop) <= 1e-9 * self._stop:
            t = self._stop
        w = time.perf_counter()
        try:
            rc, code, message = self._sim.advance(t, progress)
        finally:
            self._wall += time.perf_counter() - w
        if rc != 0:
            raise SimulationError(f"{code}: {message}", code, self.result())

    @property
    def max_duration(self) -> float:
        """The longest time a run of this model can take [s]: max_steps steps of the largest
        step (h_max, or h_fixed for the fixed-step integrators)."""
        return self._sim.max_duration

    @property
    def time(self) -> float:
        """The current time [s]."""
        return self._sim.time

    @property
    def state(self) -> np.ndarray:
        """A copy of the current state (entries named by :attr:`state_names`)."""
        return self._sim.state

    @property
    def state_names(self) -> list:
        if self._names is None:
            self._names = initial_state(self.config)[1]
        return self._names

    def observe(self) -> dict:
        """Every output channel at the current instant, named as in :class:`SimResult`:
        numbers for the scalars ("t", "z", "zdot", "grf"), arrays per leg and joint (2, 3),
        per leg and structure (2, 8) or per leg and contact point (2, 2). The budget's
        channels (``budget_*``) only with the budget on (``budget=True``)."""
        return self._sim.observe()

    def set_control(self, voltage=None, theta_desired=None, thetadot_desired=None,
                    interpolate: bool = True):
        """The control of every motor from now on, each argument a (2, 3) array (leg, joint)
        or None; NaN leaves a motor to the others:

        - ``voltage`` [V]: the motor gets this voltage (saturated at ``voltage_limit``);
        - ``theta_desired`` [rad] (with ``thetadot_desired`` [rad/s], default 0): the motor's
          PD law tracks this reference. With ``interpolate`` (the default) it is a point the
          reference reaches at the end of the next step, along a cubic from where it is
          (angle and speed continuous, as a motor driver interpolates a set-point stream);
          otherwise it is held from now on (zero-order hold);
        - a motor in neither keeps its tabulated trajectory, if it follows one, or goes back
          to the built-in control (``set_control()`` restores the built-in everywhere).

        Held set-points cost energy with Table IV's stiff hip loop: written every 1 ms, the
        built-in reference as held set-points spends 1.8 % more at the hip than the built-in
        run, as interpolated points within 0.1 % (tests/c/sim/test_sim_control.c)."""
        self._sim.set_control(voltage, theta_desired, thetadot_desired, bool(interpolate))

    def set_trajectory(self, t, theta_desired, period: float = 0.0):
        """A tabulated reference for the PD laws: knots ``t`` [s] (increasing) and
        ``theta_desired`` of shape (len(t), 2, 3) [rad], interpolated by a cubic spline (C2:
        the reference speed is continuous, so is the voltage). ``period`` > 0 repeats it with
        that period; 0 holds its end values (at rest). Motors whose column is NaN throughout
        keep their control; ``set_trajectory(None, None)`` removes the table."""
        if t is None:
            self._sim.set_trajectory(None)
            return
        t = np.ascontiguousarray(t, dtype=float)
        theta = np.array(theta_desired, dtype=float)
        if t.ndim != 1:
            raise ValueError(f"trajectory t: expected a 1-D array of times, got shape {t.shape}")
        if theta.shape != (len(t), 2, 3):
            raise ValueError(f"trajectory theta_desired: expected shape ({len(t)}, 2, 3), got "
                             f"{theta.shape}")
        nan = np.isnan(theta)
        mask = nan.all(axis=0)
        if (nan.any(axis=0) & ~mask).any():
            l, j = np.argwhere(nan.any(axis=0) & ~mask)[0]
            raise ValueError(f"trajectory theta_desired[:, {l}, {j}]: NaN in some rows only "
                             f"(NaN throughout leaves a motor out)")
        theta[:, mask] = 0.0
        period = _real(period, "period")
        self._sim.set_trajectory(t, theta.reshape(len(t), 6), period,
                                 (~mask).astype(np.intc).reshape(6))

    def set_stop(self, t: float):
        """A known end (see the class): no integrator step goes beyond ``t`` [s]."""
        t = _real(t, "stop")
        if not (t > 0 and math.isfinite(t)):
            raise ValueError(f"stop: must be a finite time > 0 (got {t})")
        self._stop = t
        self._sim.set_stop(t)

    def builtin_reference(self, t: float = None):
        """The built-in motion's reference at time ``t`` (default: now): (theta, thetadot),
        each (2, 3) [rad, rad/s]."""
        return self._sim.builtin_reference(self.time if t is None else _real(t, "t"))

    def result(self) -> SimResult:
        """A :class:`SimResult` of everything run since the reset."""
        out = self._sim.result()
        t, series = _split(out["data"], budget="budget" in out["metrics"])
        return SimResult(t=t, series=series, metrics=out["metrics"], config=self.config.copy(),
                         duration=self.time, wall_time=self._wall,
                         setpoints={k: out[k] for k in ("theta_stretched", "theta_bent",
                                                        "clamped_stretched", "clamped_bent")},
                         x_end=out["x_end"])

    def __repr__(self):
        return f"Simulator({self.config!r}, t = {self.time:.6g} s)"


class _Uninitialised:
    """The C block of a Simulator made without __init__: every use raises a clear error."""

    def __getattr__(self, name):
        raise RuntimeError("Simulator: not initialised (make one with "
                           "biobiped.Simulator(config))")


Simulator._sim = _Uninitialised()


def _real(x, name):
    if isinstance(x, bool):
        raise TypeError(f"{name}: expected a number, got bool")
    try:
        return float(x)
    except OverflowError:
        raise ValueError(f"{name}: a number with {len(str(abs(int(x))))} digits is too large "
                         f"for a float") from None
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a number, got {type(x).__name__}") from None


def run_controlled(config, duration, rate, x0, progress, controller, trajectory):
    """simulate() with a controller or a trajectory (see biobiped.simulate)."""
    sim = Simulator(config, rate=rate, x0=x0, stop=duration)
    if duration > sim.max_duration:
        c = sim.config
        h = ("h_max", c.h_max) if c.integrator in (0, 2) else ("h_fixed", c.h_fixed)
        raise ValueError(f"duration: {duration:g} s cannot finish within max_steps = "
                         f"{c.max_steps} steps of at most {h[0]} = {h[1]:g} s (at most "
                         f"{sim.max_duration:g} s; raise max_steps to run longer)")
    # the output's size, checked as simulate's is, before the first step
    sim._sim.reserve(duration)
    if controller is not None and not callable(controller):
        raise TypeError(f"controller: expected a callable f(t, obs), got "
                        f"{type(controller).__name__}")
    if trajectory is not None:
        if not isinstance(trajectory, (tuple, list)) or len(trajectory) not in (2, 3):
            raise TypeError("trajectory: expected (t, theta_desired) or (t, theta_desired, "
                            "period)")
        sim.set_trajectory(*trajectory)
    bar, cb = _progress_callback(progress)
    w = time.perf_counter()
    try:
        if controller is None:
            sim.advance_to(duration, cb)
        else:
            _control_loop(sim, duration, controller, cb)
    finally:
        if bar is not None:
            bar.close()
    res = sim.result()
    res.wall_time = time.perf_counter() - w
    return res


def _control_loop(sim, duration, controller, progress):
    n = max(1, int(math.ceil(duration / sim.period - 1e-9)))
    show = progress is not None
    for k in range(n):
        t = sim.time
        try:
            cmd = controller(t, sim.observe())
            if cmd is not None:
                if not isinstance(cmd, dict):
                    raise TypeError(f"controller: must return a dict with keys from "
                                    f"{CONTROL_KEYS} or None, got {type(cmd).__name__}")
                bad = set(cmd) - set(CONTROL_KEYS)
                if bad:
                    raise ValueError(f"controller: unknown keys {sorted(bad)}; expected "
                                     f"some of {CONTROL_KEYS}")
                sim.set_control(**cmd)
        except Exception as e:
            raise SimulationError(f"controller raised {type(e).__name__} at t = {t:.6f} s: {e}",
                                  "BB_ERR_INTERRUPTED", sim.result()) from e
        if show and k % 100 == 0 and progress(t, duration):
            raise SimulationError(f"BB_ERR_INTERRUPTED: interrupted at t = {t:.6f} s",
                                  "BB_ERR_INTERRUPTED", sim.result())
        sim.advance_to(min((k + 1) * sim.period, duration))
