"""The Gymnasium environments: registered on import, Gymnasium's own checker passes, seeding
follows Gymnasium's rules, and an episode of a table policy is exactly the task's fitness."""

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import evohw
from evohw.params.sensors import one_hot_word
from evohw.params.systems import system_spec
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.lut.pendulum import PendulumTask
from evohw.sim.vfpga.fast import equivalent_tables, motors


def _episode(env, policy, **reset):
    obs, info = env.reset(**reset)
    total, terminated, truncated = 0.0, False, False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
    return total, terminated, truncated, info


def _table_policy(table):
    table = np.asarray(table).reshape(-1)
    return lambda obs: int(table[(obs[0] * 10 + obs[1]) * 3 + obs[2]])


def test_the_environments_are_registered_on_import_in_either_order():
    for code in ("import evohw, sys; assert 'gymnasium' not in sys.modules\n"
                 "import gymnasium as gym; gym.make('evohw/BallBeam-v0')\n"
                 "gym.make('evohw/MobilePendulum-v0')",
                 "import gymnasium as gym, evohw; gym.make('evohw/BallBeam-v0')"):
        subprocess.run([sys.executable, "-c", code], check=True)
    assert set(evohw.ENVIRONMENTS) <= set(gym.registry)


@pytest.mark.parametrize("env_id, kwargs", [
    ("evohw/BallBeam-v0", {}),
    ("evohw/BallBeam-v0", dict(observation="word", calibration="trace", random_start=True,
                               render_mode="rgb_array")),
    ("evohw/MobilePendulum-v0", {}),
    ("evohw/MobilePendulum-v0", dict(observation="state", angles=12, render_mode="rgb_array")),
])
def test_gymnasiums_checker_passes(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")             # the state Box is unbounded, as it is
        check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("calibration", ["evolution", "trace"])
def test_an_episode_of_a_random_table_is_the_tasks_fitness(calibration):
    task = evohw.task("ch9", calibration=calibration)
    env = gym.make("evohw/BallBeam-v0", calibration=calibration)
    tables = np.random.default_rng(9).integers(0, 2, (20, 570), dtype=np.uint8)
    for table, fitness in zip(tables, task.evaluate(tables)):
        total, terminated, truncated, info = _episode(env, _table_policy(table))
        assert total == info["ms"] == fitness
        assert terminated == (fitness < task.goal) and truncated == (fitness == task.goal)


@pytest.mark.parametrize("controller", ["ram-table", "reducing"])
def test_an_episode_of_an_evolved_controller_is_the_tasks_fitness(controller):
    """Three evolved controllers to a 20 s target; the reducing layer is also run on the
    sensor word through the vFPGA model, a function from the word to the motor bit."""
    spec = system_spec("ch9", controller=controller, calibration="trace", target_ms=20_000)
    env = gym.make("evohw/BallBeam-v0", calibration="trace", target_ms=20_000)
    words = gym.make("evohw/BallBeam-v0", calibration="trace", target_ms=20_000,
                     observation="word")
    task = evohw.task("ch9", controller=controller, calibration="trace", target_ms=20_000)
    for seed in (1, 2, 3):
        engine = CompiledEvolution(spec, seed)
        engine.run(30_000)
        assert engine.success
        chromosome = engine.parent[:, :task.length]
        table = chromosome[0] if controller == "ram-table" else \
            equivalent_tables(controller, chromosome)[0]
        total, terminated, truncated, _ = _episode(env, _table_policy(table))
        assert total == task.evaluate(chromosome)[0] == engine.best == 20_000
        assert truncated and not terminated
        if controller == "reducing":
            total, *_ = _episode(words, lambda w: int(motors("reducing", chromosome[0], [w])[0]))
            assert total == 20_000


def test_the_word_observation_is_the_one_hot_word_of_the_bins():
    bins = gym.make("evohw/BallBeam-v0")
    word = gym.make("evohw/BallBeam-v0", observation="word")
    (a, _), (w, _) = bins.reset(), word.reset()
    for action in [1] * 300 + [0] * 500:
        assert w == one_hot_word(a[0], a[1], a[2]) and word.observation_space.contains(w)
        a, *_ = bins.step(action)
        w, *_ = word.step(action)


def test_seeding_follows_gymnasiums_rules():
    env = gym.make("evohw/BallBeam-v0", random_start=True)
    first = [env.reset(seed=4)[1]["x"]] + [env.reset()[1]["x"] for _ in range(3)]
    again = [env.reset(seed=4)[1]["x"]] + [env.reset()[1]["x"] for _ in range(3)]
    assert first == again and len(set(first)) == 4
    assert env.reset(seed=5)[1]["x"] != first[0]
    fixed = gym.make("evohw/BallBeam-v0")
    assert fixed.reset(seed=1)[1]["x"] == fixed.reset(seed=2)[1]["x"] == -191_520
    assert fixed.reset(options={"start_x": 1000})[1]["x"] == 1000
    pendulum = gym.make("evohw/MobilePendulum-v0")
    starts = [pendulum.reset(seed=7)[1]["start_deg"]] + \
        [pendulum.reset()[1]["start_deg"] for _ in range(5)]
    assert starts == [pendulum.reset(seed=7)[1]["start_deg"]] + \
        [pendulum.reset()[1]["start_deg"] for _ in range(5)]
    assert set(starts) <= set(PendulumTask().starts_deg.tolist())


def test_a_pendulum_episode_is_the_tasks_score_per_start():
    task = PendulumTask(angles=12)
    env = gym.make("evohw/MobilePendulum-v0", angles=12)
    rng = np.random.default_rng(3)
    # two random tables and a hand-made one that drives under the lean (it balances long)
    lean = np.clip(5 + np.add.outer(np.arange(13) - 6, (np.arange(13) - 6) // 2), 0, 10)
    tables = [rng.integers(0, 11, (13, 13)), rng.integers(0, 11, (13, 13)), lean]
    for table in tables:
        scores = task.evaluate(np.array([table]))[0]
        for start, score in zip(task.starts_deg, scores):
            total, terminated, truncated, info = _episode(
                env, lambda obs: int(table[obs[0], obs[1]]), options={"start_deg": start})
            assert total == info["steps"] == score
            assert truncated == (score == 60_000) and terminated == (score < 60_000)


def test_rendering_draws_the_state_and_bad_input_is_named():
    env = gym.make("evohw/BallBeam-v0", render_mode="rgb_array")
    env.reset()
    before = env.render()
    assert before.shape == (240, 480, 3) and before.dtype == np.uint8
    for _ in range(150):
        env.step(1)
    assert (env.render() != before).any()
    while not env.step(1)[2]:
        pass
    with pytest.raises(RuntimeError, match="the episode has ended: call reset"):
        env.unwrapped.step(1)
    env.reset()
    assert gym.make("evohw/BallBeam-v0").unwrapped.render() is None
    with pytest.raises(ValueError, match="the motor bit is 0 or 1, got 2"):
        env.unwrapped.step(2)
    with pytest.raises(ValueError, match="observation: expected one of bins, word"):
        gym.make("evohw/BallBeam-v0", observation="table")
    with pytest.raises(ValueError, match="unknown calibration 'best'"):
        gym.make("evohw/BallBeam-v0", calibration="best")
    with pytest.raises(ValueError, match="reset option 'start_deg' is not taken"):
        env.reset(options={"start_deg": 3})
    pendulum = gym.make("evohw/MobilePendulum-v0", render_mode="rgb_array")
    pendulum.reset(seed=0)
    assert pendulum.render().shape == (240, 480, 3)
    with pytest.raises(ValueError, match=r"a level 0 \.\.\. 10, got 11"):
        pendulum.unwrapped.step(11)
