"""Controllers for the hopper, written against :func:`biobiped.simulate`'s ``controller=``.

>>> import biobiped
>>> from biobiped.control import ApexHeightController
>>> c = ApexHeightController([(0.0, 0.10), (8.0, 0.15)])   # 10 cm, then 15 cm from t = 8 s
>>> res = biobiped.simulate(biobiped.experiment(3), 16.0, controller=c)
>>> c.hops[-1]                                              # (touchdown time, apex, target)

``examples/hop_height.c`` is the same controller in C, through the control callback; the two
give the same hops (tests/python/test_control.py). docs/simulator.md, "Control", describes it.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["ApexHeightController", "plot_apex", "controller_model", "CONTROLLER_POSTURES",
           "as_model", "total_mass", "push_state", "BALANCE_POSTURE", "balance_model",
           "BalanceController"]

#: The postures the controller was tuned on, in degrees (hip, knee, ankle), which put the
#: foot under the hip (the simulator's defaults are the guide postures). With those the
#: stretched ankle is at -56 deg, and the ankle wind-up no longer moves the apex (measured:
#: 16 cm whatever the target), so the controller keeps its own model until it is retuned.
CONTROLLER_POSTURES = {"stretched": (3.0, -10.0, -20.0), "bent": (20.0, -50.0, -2.0)}


def controller_model(n: int = 3):
    """Experiment ``n`` as the apex-height controller was tuned on it: eq. (2)'s gear
    (``gear_model="paper"``), set-points balancing all the structures
    (``setpoint_rule="balance"``), :data:`CONTROLLER_POSTURES` and the tolerance
    ``rtol = 1e-3`` (the default then). examples/hop_control.h sets up the C twin the same
    way."""
    from . import sim
    cfg = sim.experiment(n, gear_model="paper", setpoint_rule="balance")
    cfg.rtol = 1e-3
    cfg.posture_stretched = np.radians([CONTROLLER_POSTURES["stretched"]] * 2)
    cfg.posture_bent = np.radians([CONTROLLER_POSTURES["bent"]] * 2)
    return cfg


class ApexHeightController:
    """Raibert-style control of the apex height: one thrust per stance, adjusted each flight
    from the last apex.

    The gait is event-driven, not clock-driven: from touchdown (vertical ground force above
    ``contact_force``) the legs yield on their tendons; from the bottom of the stance (the hip
    starts to rise) to liftoff the knee and ankle motors wind their tendons up to the push-off
    set-points, the landing set-points plus ``knee_windup`` and the adjusted ankle wind-up; in
    flight they return to the landing set-points (the stretched posture's, read at t = 0). The
    knee and ankle motors take voltages from a PD law computed here every control period
    (``kp`` [V/rad], ``kd`` [V s/rad]: gains that are stable and fast at a 1 kHz zero-order
    hold, unlike Table IV's), the hips hold their stretched set-points with the model's PD law.

    Apex: the highest hip height of a flight, above the hip height standing in the stretched
    posture (the starting one; the ``hop_height`` metric's reference). At each touchdown the
    pushing leg's ankle wind-up moves by ``gain`` [rad/m] times the apex error (an integral
    law), within ``ankle_range``. Pushing off with the ankle lifts the robot (SOL plantarflexes
    the foot); a knee wind-up alone barely leaves the ground.

    ``alternate=True`` hops on one leg at a time, the legs in turn (antiphase): the other leg
    is retracted by ``retract`` (hip, knee, ankle offsets of its set-points [rad]: the hip
    flexed, the u-SEA motors unwound so that PL and TA flex the knee and dorsiflex the foot).

    ``targets``: (start time [s], apex [m]) pairs in time order. ``hops`` records every
    flight: (touchdown time, apex, target, ankle wind-up of the leg that pushed, that leg).
    The figures behind the defaults are in docs/simulator.md ("An apex-height controller").
    """

    def __init__(self, targets, *, gain: float = 2.0, knee_windup: float = 0.2,
                 ankle_windup: float = 0.3, ankle_range=(0.15, 0.6), kp: float = 100.0,
                 kd: float = 2.0, contact_force: float = 1.0, alternate: bool = False,
                 retract=(0.3, -0.8, -0.5)):
        targets = [(float(t), float(h)) for t, h in targets]
        if not targets or any(b[0] < a[0] for a, b in zip(targets, targets[1:])):
            raise ValueError("targets: expected (start time, apex) pairs in time order")
        self.targets = targets
        self.gain, self.knee_windup = float(gain), float(knee_windup)
        self.ankle = [float(ankle_windup)] * 2
        self.ankle_range = (float(ankle_range[0]), float(ankle_range[1]))
        self.kp, self.kd, self.contact_force = float(kp), float(kd), float(contact_force)
        self.alternate = bool(alternate)
        self.retract = tuple(float(r) for r in retract)
        self.hops = []
        self._phase = None

    def target(self, t: float) -> float:
        """The commanded apex at time t [m]."""
        h = self.targets[0][1]
        for start, apex in self.targets:
            if t >= start:
                h = apex
        return h

    def _touchdown(self, t, obs):
        """Whether the leg(s) to land touch the ground."""
        if not self.alternate:
            return obs["grf"] > self.contact_force
        f = obs["grf_y"]
        return f[self._leg, 0] + f[self._leg, 1] > self.contact_force

    def __call__(self, t, obs):
        if self._phase is None:
            self._land = np.array(obs["theta"], dtype=float)
            self._z0 = obs["z"]
            self._phase, self._thrust, self._zmax, self._leg = "stance", False, obs["z"], 0
        z, zdot = obs["z"], obs["zdot"]
        if self._phase == "flight":
            self._zmax = max(self._zmax, z)
            if self._touchdown(t, obs):
                pushed = 1 - self._leg if self.alternate else 0
                apex, h = self._zmax - self._z0, self.target(t)
                self.hops.append((t, apex, h, self.ankle[pushed], pushed))
                lo, hi = self.ankle_range
                a = min(hi, max(lo, self.ankle[pushed] + self.gain * (h - apex)))
                if self.alternate:
                    self.ankle[pushed] = a
                else:
                    self.ankle = [a, a]
                self._phase, self._thrust = "stance", False
        else:
            if not self._thrust and zdot > 0.0 and t > 0.05:
                self._thrust = True   # the bottom of the stance
            if not obs["grf"] > self.contact_force and t > 0.05:
                self._phase, self._zmax = "flight", z
                if self.alternate:
                    self._leg = 1 - self._leg
        return self._command(obs)

    def _command(self, obs):
        goal = self._land.copy()
        hip = np.full((2, 3), math.nan)
        hip[:, 0] = self._land[:, 0]
        legs = (self._leg,) if self.alternate else (0, 1)
        if self._phase == "stance" and self._thrust:
            for l in legs:
                goal[l, 1] += self.knee_windup
                goal[l, 2] += self.ankle[l]
        if self.alternate:
            # The leg that is not (or not next) on the ground is kept out of the way.
            o = 1 - self._leg
            hip[o, 0] += self.retract[0]
            goal[o, 1] += self.retract[1]
            goal[o, 2] += self.retract[2]
        u = self.kp * (goal - obs["theta"]) - self.kd * obs["thetadot"]
        u[:, 0] = math.nan
        return {"voltage": u, "theta_desired": hip, "interpolate": False}

    def apexes(self, start: float = 0.0, end: float = math.inf) -> np.ndarray:
        """The apexes of the flights that landed in [start, end) [m]."""
        return np.array([a for t, a, *_ in self.hops if start <= t < end])


def plot_apex(controller, ax=None, title=None):
    """Commanded against achieved apex, hop by hop: each flight's apex at its touchdown time
    (per pushing leg when alternating) and the commanded apex as a step line [cm]. Returns the
    figure (matplotlib, imported here)."""
    import matplotlib.pyplot as plt

    if not controller.hops:
        raise ValueError("controller: has no hops yet (run a simulation with it first)")
    hops = np.array([h[:3] + (h[4],) for h in controller.hops])
    fig = ax.figure if ax is not None else plt.figure(figsize=(8, 3.5))
    ax = ax if ax is not None else fig.add_subplot(111)
    t_end = hops[-1, 0] + 0.5
    steps = [(start, apex) for start, apex in controller.targets] + [(t_end, None)]
    for (t0, h), (t1, _) in zip(steps, steps[1:]):
        ax.plot([t0, t1], [100 * h, 100 * h], color="black", linewidth=1.5,
                label="commanded" if t0 == steps[0][0] else None)
        ax.fill_between([t0, t1], 100 * h - 1, 100 * h + 1, color="0.85", linewidth=0,
                        label="commanded ± 1 cm" if t0 == steps[0][0] else None)
    legs = (0, 1) if controller.alternate else (0,)
    for leg, color in zip(legs, ("tab:blue", "tab:orange")):
        sel = hops[:, 3] == leg
        label = f"achieved (pushed by leg {leg})" if controller.alternate else "achieved"
        ax.plot(hops[sel, 0], 100 * hops[sel, 1], "o", color=color, markersize=4, label=label)
    ax.set_xlabel("touchdown time [s]")
    ax.set_ylabel("apex above standing [cm]")
    ax.set_title(title or "apex height: commanded and achieved")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    return fig


# ---- locomotion in the plane (docs/locomotion.md) -------------------------------------------

def as_model(model=3, name: str = "model"):
    """A copy of ``model``: a :class:`biobiped.SimConfig`, or an experiment number (0..4) for
    ``biobiped.experiment(n)``. The controllers and the Gymnasium environment take their robot
    this way, so that a model read from a file passes as a SimConfig."""
    from . import sim
    if isinstance(model, sim.SimConfig):
        return model.copy()
    if isinstance(model, (int, np.integer)) and not isinstance(model, bool):
        return sim.experiment(int(model))
    raise TypeError(f"{name}: expected a SimConfig or an experiment number, got "
                    f"{type(model).__name__}")


def total_mass(config) -> float:
    """The robot's mass [kg]: the trunk and both legs' segments."""
    f = config.fields()
    return float(f["trunk_mass"] + np.sum(f["seg_mass"]))


def push_state(config, impulse: float, x0=None) -> np.ndarray:
    """The state ``x0`` (default: the initial state) after a horizontal push of ``impulse``
    [N s] at the trunk (> 0 forward): the trunk's forward speed ``xdot`` changes by impulse /
    total mass, every other entry as it was. The push is an instantaneous change of speed of
    the whole robot (the joints keep their speeds); pass it to ``Simulator.reset(x0=...)`` or
    ``simulate(..., x0=...)``. Needs a free trunk ("planar" or "boom")."""
    from . import sim
    x, names = sim.initial_state(config)
    if x0 is not None:
        x = np.array(x0, dtype=float)
        if x.shape != (len(names),):
            raise ValueError(f"x0: expected {len(names)} entries ({config.trunk_mode!r} trunk), "
                             f"got shape {x.shape}")
    key = "xdot (hip forward speed)"
    if key not in names:
        raise ValueError(f"config: a push needs a free trunk (trunk_mode 'planar' or 'boom'), "
                         f"not {config.option('trunk_mode')!r}")
    impulse = float(impulse)
    if not math.isfinite(impulse):
        raise ValueError(f"impulse: must be finite (got {impulse})")
    x = np.array(x, dtype=float)
    x[names.index(key)] += impulse / total_mass(config)
    return x


#: The balance controller's standing posture (hip, knee, ankle) [deg]: flat-footed (the sole
#: level at pitch 0: hip + knee + ankle = 0) with the centre of mass 1.8 cm in front of the
#: ankle, the ankle just below SOL's rest angle (3 deg). docs/locomotion.md, "Balance", says
#: why the guide's posture on the toes cannot stand and why this one.
BALANCE_POSTURE = (-1.0, -2.0, 3.0)


def balance_model(model=3, posture=BALANCE_POSTURE):
    """``model`` (a SimConfig or an experiment number) on the planar root, standing in
    ``posture`` [deg] (both postures: the motion is the controller's), with set-points that
    balance every structure at each joint (``setpoint_rule="balance"``: PL's 370 N at the
    nearly straight knee is then carried by VAS instead of folding the knee)."""
    cfg = as_model(model)
    cfg.trunk_mode = "planar"
    cfg.setpoint_rule = "balance"
    p = np.radians(np.broadcast_to(np.asarray(posture, dtype=float), (2, 3)))
    cfg.posture_stretched = p
    cfg.posture_bent = p
    return cfg


class BalanceController:
    """Standing balance on a free trunk through the motors' set-points (every motor on its
    model PD law, Table IV's gains):

    - **hip** (pitch servo): ``theta_hip = q_hip + pitch_gain pitch + pitch_rate_gain
      pitchdot``, a torque of the hip b-SEA that turns the trunk back to upright (the b-SEA's
      stiffness makes the motor angle's lead over the hip a torque);
    - **knee**: ``theta_knee = theta_set + knee_gain (q_set - q) - knee_rate_gain qdot``
      (VAS is an extensor: winding it extends the knee);
    - **ankle** (ankle strategy, the balance proper): ``theta_ankle = theta_set + x_gain e +
      xdot_gain xdot`` with e the hip's forward offset from where it stood over the feet at
      the first call; SOL pulls the body back when it moves forward. The SOL motor angle stays
      at or above ``ankle_floor`` (the winding reverses at 0).

    ``theta_set`` are the model's stretched set-points (``balance_model`` gives balanced
    ones). A callable for ``simulate(..., controller=)``; :meth:`set_points` is the same law
    for a :class:`Simulator` loop. C twin: examples/balance_control.h."""

    def __init__(self, config, *, pitch_gain: float = 2.0, pitch_rate_gain: float = 0.3,
                 knee_gain: float = 5.0, knee_rate_gain: float = 0.1, x_gain: float = 10.0,
                 xdot_gain: float = 5.0, ankle_floor: float = 0.01):
        from .simulator import Simulator
        cfg = as_model(config, "config")
        sp = Simulator(cfg, rate=0.0).result().setpoints
        self.theta_set = np.array(sp["theta_stretched"], dtype=float)
        self.q_set = np.array(cfg.posture_stretched, dtype=float)
        self.pitch_gain, self.pitch_rate_gain = float(pitch_gain), float(pitch_rate_gain)
        self.knee_gain, self.knee_rate_gain = float(knee_gain), float(knee_rate_gain)
        self.x_gain, self.xdot_gain = float(x_gain), float(xdot_gain)
        self.ankle_floor = float(ankle_floor)
        self.x_ref = None

    def set_points(self, obs) -> np.ndarray:
        """The motors' reference angles (2, 3) [rad] for the observation ``obs``."""
        q, qdot = obs["q"], obs["qdot"]
        e = obs["x"] - float(np.mean(obs["foot_x"]))
        if self.x_ref is None:
            self.x_ref = e
        e -= self.x_ref
        th = self.theta_set.copy()
        th[:, 0] = q[:, 0] + self.pitch_gain * obs["pitch"] + self.pitch_rate_gain * obs["pitchdot"]
        th[:, 1] += self.knee_gain * (self.q_set[:, 1] - q[:, 1]) - self.knee_rate_gain * qdot[:, 1]
        th[:, 2] = np.maximum(th[:, 2] + self.x_gain * e + self.xdot_gain * obs["xdot"],
                              self.ankle_floor)
        return th

    def __call__(self, t, obs):
        return {"theta_desired": self.set_points(obs), "thetadot_desired": np.zeros((2, 3))}
