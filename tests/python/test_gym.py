"""biobiped.gym (issue 22): the Gymnasium environments pass gymnasium's checker, are
deterministic under reset(seed=), end an episode on a fall or the time limit with the reason
in info, refuse bad actions, and the core package never imports gymnasium."""
import subprocess
import sys
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import biobiped.gym as bg  # noqa: E402


def test_core_does_not_import_gymnasium():
    code = "import sys, biobiped, biobiped.control; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout.strip()
    assert out == "False"


@pytest.mark.parametrize("task", bg.TASKS)
@pytest.mark.parametrize("control", bg.CONTROLS)
def test_check_env(task, control):
    env = bg.HopEnv(task=task, control=control)
    with warnings.catch_warnings():
        # gymnasium recommends actions normalised to [-1, 1]; ours are SI (volts, radians)
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (len(bg.OBSERVATION_NAMES),) == (33,)


def _episode(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out, rewards = [obs], []
    for a in actions:
        obs, r, te, tr, info = env.step(a)
        out.append(obs)
        rewards.append(r)
        if te or tr:
            break
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("control", bg.CONTROLS)
def test_reset_seed_is_deterministic_bit_for_bit(control):
    env = bg.HopEnv(task="forward", control=control)
    actions = np.random.default_rng(7).uniform(env.action_space.low, env.action_space.high,
                                                (40, 6))
    a, ra = _episode(env, 3, actions)
    _episode(env, 11, actions[::-1])          # another episode in between
    b, rb = _episode(env, 3, actions)
    assert a.shape == b.shape and np.array_equal(a, b) and np.array_equal(ra, rb)
    c, _ = _episode(env, 4, actions)
    assert not np.array_equal(a[0], c[0])    # another seed, another start


def test_registered_and_dt():
    for env_id, task in (("BioBiped/Hop-v0", "hop"), ("BioBiped/Forward-v0", "forward"),
                         ("BioBiped/Balance-v0", "balance")):
        env = gymnasium.make(env_id)
        assert env.unwrapped.task == task and env.unwrapped.dt == 0.02
        env.reset(seed=0)
        env.step(env.action_space.sample())
    env = gymnasium.make("BioBiped/Hop-v0", control="setpoint", control_period=0.01)
    assert env.unwrapped.dt == 0.01


def test_bad_arguments_and_actions():
    with pytest.raises(ValueError, match="task"):
        bg.HopEnv(task="walk")
    with pytest.raises(ValueError, match="control"):
        bg.HopEnv(control="torque")
    with pytest.raises(ValueError, match="control_period"):
        bg.HopEnv(control_period=0.0)
    with pytest.raises(TypeError, match="model"):
        bg.HopEnv(model="three")
    env = bg.HopEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: must be finite"):
        env.step([0, 0, float("nan"), 0, 0, 0])
    with pytest.raises(ValueError, match="action: expected shape"):
        env.step([0, 0])
    # out of the space: clipped to it (docs/gym.md)
    a, _ = _episode(env, 0, [np.full(6, 1e3)] * 3)
    b, _ = _episode(env, 0, [np.full(6, 24.0)] * 3)
    assert np.array_equal(a, b)


def test_fall_terminates_with_reason_and_time_limit_truncates():
    env = bg.HopEnv(task="forward", control="voltage")
    env.reset(seed=0)
    for k in range(500):                       # full voltage on every motor: it falls
        obs, r, te, tr, info = env.step(np.full(6, 24.0))
        assert env.observation_space.contains(obs)
        if te or tr:
            break
    assert te and not tr and info["reason"].startswith(("fell", "simulation stopped"))
    env = bg.HopEnv(task="balance", control="setpoint", time_limit=0.2)
    env.reset(seed=0)
    for k in range(10):
        obs, r, te, tr, info = env.step(np.zeros(6))
    assert tr and not te and info["reason"] == "time limit 0.2 s" and r > 0.9


def test_vector_recipe():
    envs = gymnasium.vector.SyncVectorEnv([lambda: bg.HopEnv(task="hop") for _ in range(2)])
    obs, _ = envs.reset(seed=[1, 2])
    obs, r, te, tr, _ = envs.step(envs.action_space.sample())
    assert obs.shape == (2, 33) and r.shape == (2,)
    envs.close()
