"""Gymnasium environments on the BioBiped simulator (optional extra ``[gym]``; importing
``biobiped`` never imports gymnasium, importing ``biobiped.gym`` does).

>>> import gymnasium, biobiped.gym            # the import registers the environments
>>> env = gymnasium.make("BioBiped/Forward-v0")
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

``gymnasium.make("biobiped.gym:BioBiped/Hop-v0")`` imports the module itself. Registered:
``BioBiped/Hop-v0`` (hop in place), ``BioBiped/Forward-v0`` (run forward),
``BioBiped/Balance-v0`` (stand). docs/gym.md documents the spaces element by element, the
rewards, the ends of an episode, determinism, vectorisation and the measured speed.
"""
from __future__ import annotations

import math

import numpy as np
import gymnasium
from gymnasium import spaces

from . import sim as _sim
from .control import as_model, balance_model, total_mass
from .simulator import Simulator

__all__ = ["HopEnv", "OBSERVATION_NAMES", "TASKS", "CONTROLS", "register_envs"]

TASKS = ("hop", "forward", "balance")
CONTROLS = ("voltage", "setpoint")

#: The observation, element by element (SI units; docs/gym.md).
OBSERVATION_NAMES = (
    ["z (hip height) [m]", "pitch (trunk, > 0 leans back) [rad]", "xdot (hip forward speed) [m/s]",
     "zdot (hip vertical speed) [m/s]", "pitchdot [rad/s]"]
    + [f"q[{l}][{j}] ({j} angle) [rad]" for l in range(2) for j in ("hip", "knee", "ankle")]
    + [f"qdot[{l}][{j}] [rad/s]" for l in range(2) for j in ("hip", "knee", "ankle")]
    + [f"theta[{l}][{j}] ({j} motor angle) [rad]" for l in range(2) for j in ("hip", "knee", "ankle")]
    + [f"thetadot[{l}][{j}] [rad/s]" for l in range(2) for j in ("hip", "knee", "ankle")]
    + [f"grf_y[{l}][{p}] (vertical ground force) [N]" for l in range(2) for p in ("heel", "toe")])

#: Bounds of the observation: the simulator's own state ranges (a state beyond them ends a
#: run with BB_ERR_DIVERGED: hip height [-1, 100] m, speeds max_speed, angles BB_MAX_ANGLE =
#: 1e5 rad) and 1e5 N of ground force; the observation is clipped into them.
_ANGLE, _FORCE = 1e5, 1e5

#: Defaults per task: healthy ranges, reward weights, the time limit.
_TASK_DEFAULTS = {
    "hop": dict(forward_reward_weight=0.0, height_reward_weight=10.0, drift_cost_weight=1.0,
                pitch_cost_weight=0.0, healthy_z_min=0.35, healthy_pitch=0.5),
    "forward": dict(forward_reward_weight=1.0, height_reward_weight=0.0, drift_cost_weight=0.0,
                    pitch_cost_weight=0.0, healthy_z_min=0.35, healthy_pitch=0.5),
    "balance": dict(forward_reward_weight=0.0, height_reward_weight=0.0, drift_cost_weight=1.0,
                    pitch_cost_weight=10.0, healthy_z_min=0.45, healthy_pitch=0.2),
}


class HopEnv(gymnasium.Env):
    """BioBiped on the planar root (trunk z, x and pitch free) as a Gymnasium environment.

    - ``model``: a :class:`biobiped.SimConfig` or an experiment number (default 3); its trunk
      is made planar. Task "balance" stands it in the flat-footed posture of
      :func:`biobiped.control.balance_model`; "hop" and "forward" keep the model's postures.
    - ``task``: "hop" (hop in place: reward for the hip's height above standing, cost for
      horizontal speed), "forward" (reward for forward speed, as Hopper-v5), "balance" (stand:
      costs for pitch and horizontal speed).
    - ``control``: "voltage" (the action is the six motor voltages [V], within +-voltage_limit)
      or "setpoint" (the action is the six motors' reference angles [rad] as offsets from the
      stretched posture's set-points, within +-``setpoint_range``, tracked by the model's PD
      laws; each is reached at the end of the step along a cubic from where the reference is).
      Action order: (leg 0 hip, knee, ankle, leg 1 hip, knee, ankle).
    - ``control_period`` [s]: the duration of one :meth:`step`, ``self.dt`` (default 0.02 s,
      50 Hz); the action is held over it.
    - ``time_limit`` [s]: ``truncated`` when the episode's time reaches it.

    Reward per step, in the style of Hopper-v5: ``forward_reward_weight (x1 - x0) / dt +
    height_reward_weight max(z - z_stand, 0) + healthy_reward - drift_cost_weight |xdot| -
    pitch_cost_weight pitch^2 - ctrl_cost_weight E`` with E [J] the electrical energy the six
    motors consumed during the step (eq. (27): positive power only), the natural control cost
    of this robot. ``terminated`` when the hip's height drops below ``healthy_z_min`` or the
    pitch leaves +-``healthy_pitch``, or when the simulator fails (a state out of range, the
    step-size control); ``info["reason"]`` says which. Actions outside the space are clipped;
    a non-finite action raises ValueError. ``reset(seed=s)`` draws the initial speeds
    (uniform within +-``reset_noise_scale``) from the env's generator: the same seed gives the
    same episode bit for bit.
    """

    metadata = {"render_modes": []}

    def __init__(self, model=3, task: str = "hop", control: str = "voltage",
                 control_period: float = 0.02, *, time_limit: float = 10.0,
                 healthy_reward: float = 1.0, ctrl_cost_weight: float = 1e-3,
                 forward_reward_weight=None, height_reward_weight=None, drift_cost_weight=None,
                 pitch_cost_weight=None, healthy_z_min=None, healthy_pitch=None,
                 reset_noise_scale: float = 5e-3, setpoint_range: float = 1.5,
                 render_mode=None):
        if task not in TASKS:
            raise ValueError(f"task: expected one of {TASKS}, got {task!r}")
        if control not in CONTROLS:
            raise ValueError(f"control: expected one of {CONTROLS}, got {control!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode: this environment does not render (got {render_mode!r})")
        for name, v in (("control_period", control_period), ("time_limit", time_limit)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                    or not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: expected a finite number of seconds > 0, got {v!r}")
        self.render_mode = None
        self.task, self.control = task, control
        cfg = balance_model(model) if task == "balance" else as_model(model)
        cfg.trunk_mode = "planar"
        cfg.control_period = float(control_period)
        self.config = cfg
        self.dt = float(control_period)
        self.time_limit = float(time_limit)
        w = dict(_TASK_DEFAULTS[task])
        for k, v in (("forward_reward_weight", forward_reward_weight),
                     ("height_reward_weight", height_reward_weight),
                     ("drift_cost_weight", drift_cost_weight),
                     ("pitch_cost_weight", pitch_cost_weight), ("healthy_z_min", healthy_z_min),
                     ("healthy_pitch", healthy_pitch)):
            if v is not None:
                w[k] = float(v)
        self.weights = w
        self.healthy_reward, self.ctrl_cost_weight = float(healthy_reward), float(ctrl_cost_weight)
        self.reset_noise_scale = float(reset_noise_scale)
        self._sim = Simulator(cfg, rate=0.0)
        self._x_init, names = _sim.initial_state(cfg)
        self._speeds = [i for i, n in enumerate(names) if n.split(" ")[0] in
                        ("zdot", "xdot", "pitchdot") or n.startswith("qdot")]
        self.theta_set = np.array(self._sim.result().setpoints["theta_stretched"], dtype=float)
        self.z_stand = float(self._x_init[0])
        self.mass = total_mass(cfg)
        if control == "voltage":
            v = float(cfg.voltage_limit)
            self.action_space = spaces.Box(-v, v, shape=(6,), dtype=np.float64)
        else:
            r = float(setpoint_range)
            if not (math.isfinite(r) and r > 0):
                raise ValueError(f"setpoint_range: expected a finite angle > 0 [rad], got {r!r}")
            self.action_space = spaces.Box(-r, r, shape=(6,), dtype=np.float64)
        ms = float(cfg.max_speed)
        blocks = [([-1.0, -_ANGLE, -ms, -ms, -ms], [100.0, _ANGLE, ms, ms, ms]),
                  (-_ANGLE, _ANGLE), (-ms, ms), (-_ANGLE, _ANGLE), (-ms, ms), (0.0, _FORCE)]
        lo = np.concatenate([np.broadcast_to(b[0], (5,) if i == 0 else (4,) if i == 5 else (6,))
                             for i, b in enumerate(blocks)])
        hi = np.concatenate([np.broadcast_to(b[1], (5,) if i == 0 else (4,) if i == 5 else (6,))
                             for i, b in enumerate(blocks)])
        self._lo, self._hi = lo, hi
        self.observation_space = spaces.Box(lo, hi, dtype=np.float64)
        self._obs_now = None

    # ---- the Gymnasium API ------------------------------------------------------------------

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        x0 = self._x_init.copy()
        s = self.reset_noise_scale
        x0[self._speeds] += self.np_random.uniform(-s, s, size=len(self._speeds))
        self._sim.set_control()
        self._sim.reset(x0)
        self._energy = 0.0
        o = self._sim.observe()
        self._obs_now = o
        return self._observation(o), self._info(o, {})

    def step(self, action):
        if self._obs_now is None:
            raise RuntimeError("step: call reset() first")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (6,):
            raise ValueError(f"action: expected shape (6,) (leg 0 hip, knee, ankle, leg 1 ...), "
                             f"got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: must be finite, got {a.tolist()}")
        a = np.clip(a, self.action_space.low, self.action_space.high).reshape(2, 3)
        if self.control == "voltage":
            self._sim.set_control(voltage=a)
        else:
            self._sim.set_control(theta_desired=self.theta_set + a,
                                  thetadot_desired=np.zeros((2, 3)))
        before = self._obs_now
        reason = None
        try:
            self._sim.step(1)
        except _sim.SimulationError as e:
            reason = f"simulation stopped: {e}"
        o = self._sim.observe()
        self._obs_now = o
        energy = float(np.sum(o["energy_t"])) - float(np.sum(before["energy_t"]))
        w = self.weights
        speed = (o["x"] - before["x"]) / self.dt
        parts = {
            "reward_forward": w["forward_reward_weight"] * speed,
            "reward_height": w["height_reward_weight"] * max(o["z"] - self.z_stand, 0.0),
            "reward_healthy": self.healthy_reward,
            "cost_drift": w["drift_cost_weight"] * abs(o["xdot"]),
            "cost_pitch": w["pitch_cost_weight"] * o["pitch"] ** 2,
            "cost_ctrl": self.ctrl_cost_weight * energy,
        }
        if reason is None:
            if not o["z"] >= w["healthy_z_min"]:
                reason = f"fell: hip height {o['z']:.3f} m below healthy_z_min {w['healthy_z_min']:g} m"
            elif not abs(o["pitch"]) <= w["healthy_pitch"]:
                reason = f"fell: pitch {o['pitch']:.3f} rad beyond +-healthy_pitch {w['healthy_pitch']:g} rad"
        terminated = reason is not None
        if terminated:
            parts["reward_healthy"] = 0.0
        reward = (parts["reward_forward"] + parts["reward_height"] + parts["reward_healthy"]
                  - parts["cost_drift"] - parts["cost_pitch"] - parts["cost_ctrl"])
        truncated = (not terminated) and self._sim.time >= self.time_limit - 1e-9 * self.time_limit
        info = self._info(o, parts)
        info["energy"] = energy
        info["forward_speed"] = speed
        if terminated:
            info["reason"] = reason
        elif truncated:
            info["reason"] = f"time limit {self.time_limit:g} s"
        return self._observation(o), float(reward), terminated, bool(truncated), info

    def close(self):
        self._obs_now = None

    # ---- helpers ----------------------------------------------------------------------------

    def _observation(self, o) -> np.ndarray:
        v = np.concatenate([[o["z"], o["pitch"], o["xdot"], o["zdot"], o["pitchdot"]],
                            np.ravel(o["q"]), np.ravel(o["qdot"]), np.ravel(o["theta"]),
                            np.ravel(o["thetadot"]), np.ravel(o["grf_y"])]).astype(np.float64)
        v = np.nan_to_num(v, nan=0.0)
        return np.clip(v, self._lo, self._hi)

    def _info(self, o, parts) -> dict:
        info = {"t": float(o["t"]), "x": float(o["x"]), "z": float(o["z"]),
                "pitch": float(o["pitch"])}
        info.update(parts)
        return info


_REGISTERED = {"BioBiped/Hop-v0": "hop", "BioBiped/Forward-v0": "forward",
               "BioBiped/Balance-v0": "balance"}


def register_envs():
    """Register BioBiped/Hop-v0, Forward-v0 and Balance-v0 with gymnasium (done on import)."""
    for env_id, task in _REGISTERED.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point="biobiped.gym:HopEnv",
                               kwargs={"task": task}, disable_env_checker=False)


register_envs()
