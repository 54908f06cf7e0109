"""The learning loop on the toy body: counting, determinism, coverage of goal vs motor babbling."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from selftouch.exploration import (
    Agent,
    BootstrapConfig,
    StepRecord,
    get_strategy,
    strategy_names,
)
from selftouch.interface import Environment
from selftouch.simulation.toy import ToyArm

ENV = ToyArm()


def run(name: str, seed: int, n: int = 500, env=ENV) -> Agent:
    agent = Agent(env, get_strategy(name), rng=np.random.default_rng(seed))
    agent.run(n)
    return agent


def test_toy_is_an_environment():
    assert isinstance(ENV, Environment)
    touch = ENV.execute(ENV.action_space.home)
    assert touch is not None and touch.taxel == 115
    assert ENV.execute(np.array([1.5, 0.0, 0.0])) is None  # stretched arm: beyond the band
    qs = np.array([ENV.action_space.home, [1.5, 0.0, 0.0]])
    out = ENV.execute_batch(qs)
    assert out[0].taxel == 115 and out[1] is None
    with pytest.raises(ValueError, match="outside the joint limits"):
        ENV.execute(np.array([5.0, 0.0, 0.0]))


@pytest.mark.parametrize("name", strategy_names())
def test_same_seed_identical_records(name):
    n = 40 if get_strategy(name).direct_optimization else 300
    a = Agent(ENV, get_strategy(name), rng=np.random.default_rng(11))
    b = Agent(ENV, get_strategy(name), rng=np.random.default_rng(11))
    ra, rb = a.run(n), b.run(n)
    assert ra == rb
    for key, value in a.database.to_arrays().items():
        np.testing.assert_array_equal(value, b.database.to_arrays()[key])
    c = Agent(ENV, get_strategy(name), rng=np.random.default_rng(12))
    assert c.run(n) != ra


@pytest.mark.parametrize("name", strategy_names())
def test_counts_and_records(name):
    n = 120 if get_strategy(name).direct_optimization else 200
    agent = Agent(ENV, get_strategy(name), rng=np.random.default_rng(0))
    seen: list[StepRecord] = []
    records = agent.run(n, callback=seen.append)
    assert seen == records and len(records) == n == agent.iteration
    assert [r.iteration for r in records] == list(range(1, n + 1))
    assert sum(r.movements for r in records) == agent.movements == records[-1].total_movements
    assert sum(r.touches for r in records) == agent.touches
    do = get_strategy(name).direct_optimization
    if do is not None and do.memory == "best":  # the paper's DO keeps one touch per iteration
        explore = [r for r in records if r.phase == "explore"]
        kept = sum(r.touches for r in records if r.phase == "bootstrap")
        assert len(agent.database) == kept + sum(r.touch is not None for r in explore)
        assert len(agent.database) < agent.touches
    else:
        assert agent.touches == len(agent.database)
    low, high = agent.action_space.low, agent.action_space.high
    phases = [r.phase for r in records]
    if get_strategy(name).goal_babbling:
        boot = phases.index("explore")
        assert set(phases[:boot]) == {"bootstrap"} and set(phases[boot:]) == {"explore"}
        assert sum(r.touches for r in records[:boot]) == 10, "bootstrap until 10 touches"
    for r in records:
        assert np.all(r.q >= low) and np.all(r.q <= high)
        assert (r.goal is None) == (r.phase == "bootstrap" or not get_strategy(name).goal_babbling)
        if r.touch is not None:
            assert r.touches >= 1
        if r.movements == 1:
            assert r.touches == int(r.touch is not None)


def test_misses_count_toward_budget_and_add_nothing():
    agent = run("rmb", 0, 300)
    assert agent.iteration == agent.movements == 300
    assert len(agent.database) == agent.touches < 300


def test_bootstrap_fixed_moves_and_continue_until_first_touch():
    cfg = dataclasses.replace(
        get_strategy("rgb"), bootstrap=BootstrapConfig(until="moves", moves=25)
    )
    records = Agent(ENV, cfg, rng=np.random.default_rng(0)).run(60)
    assert [r.phase for r in records[:25]] == ["bootstrap"] * 25
    assert records[25].phase == "explore"


def test_inverse_and_interest_map():
    agent = Agent(ENV, get_strategy("dgb-15x15"), rng=np.random.default_rng(0))
    with pytest.raises(RuntimeError, match="database is empty"):
        agent.inverse(np.zeros(2))
    agent.run(300)
    taxels = ENV.observation_space.taxels
    for i in np.unique(agent.database.taxel):  # exploit mode: reached taxels are reached again
        q = agent.inverse(taxels[i])
        assert ENV.execute(q).taxel == i
    batch = agent.inverse_batch(taxels[:5])
    assert batch.shape == (5, 3)
    np.testing.assert_array_equal(batch[0], agent.inverse(taxels[0]))
    with pytest.raises(ValueError, match=re.escape("Goals must have shape (2,)")):
        agent.inverse(np.zeros(3))
    m = agent.interest_map()
    assert m.shape == (15, 15) and m.max() > 0
    assert Agent(ENV, get_strategy("rgb"), rng=np.random.default_rng(0)).interest_map() is None


def test_agent_argument_errors():
    with pytest.raises(TypeError, match="rng=np.random.Generator"):
        Agent(ENV, get_strategy("rgb"), rng=0)
    with pytest.raises(TypeError, match="StrategyConfig"):
        Agent(ENV, "rgb", rng=np.random.default_rng(0))


SEEDS = range(5)


def coverage(name: str) -> list[int]:
    return [len(np.unique(run(name, s).database.taxel)) for s in SEEDS]


@pytest.mark.slow
def test_goal_babbling_covers_more_skin_than_motor_babbling():
    """Distinct taxels touched in 500 iterations, 5 seeds (the paper: RMB << RGB < DGB)."""
    rmb = coverage("rmb-home")  # the scripts' babbling around home, the harder baseline
    rgb = coverage("rgb")
    dgb = coverage("dgb-15x15")
    dgb32 = coverage("dgb-32x32")
    assert min(dgb) > max(rmb), (dgb, rmb)
    assert np.mean(dgb) >= 1.5 * np.mean(rmb), (dgb, rmb)
    assert min(dgb32) > max(rmb), (dgb32, rmb)
    assert np.mean(rgb) >= 1.1 * np.mean(rmb), (rgb, rmb)
    assert np.mean(dgb) > np.mean(rgb)
    # motor babbling over the whole action space touches least of all
    assert np.mean(coverage("rmb")) < np.mean(rmb)
