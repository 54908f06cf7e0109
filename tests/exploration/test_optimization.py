"""Direct optimization: exact budget, modes, no global RNG."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from selftouch.exploration import Agent, DirectOptimizationConfig, get_strategy
from selftouch.simulation.toy import ToyArm


def do_agent(mode: str, trials: int, popsize=None, seed=0, memory="all", budget="exact") -> Agent:
    cfg = dataclasses.replace(
        get_strategy("dgb-do"),
        direct_optimization=DirectOptimizationConfig(
            trials=trials, mode=mode, popsize=popsize, memory=memory, budget=budget
        ),
    )
    return Agent(ToyArm(), cfg, rng=np.random.default_rng(seed))


@pytest.mark.parametrize(("trials", "popsize"), [(10, None), (7, None), (10, 4), (3, 6), (1, None)])
def test_real_mode_spends_exactly_k_movements(trials, popsize):
    agent = do_agent("real", trials, popsize)
    while agent.bootstrapping:
        agent.step()
    for _ in range(15):
        before = agent.movements
        rec = agent.step()
        assert rec.phase == "explore"
        assert agent.movements - before == trials == rec.movements
        assert rec.total_movements == agent.movements


def test_surrogate_mode_executes_only_the_best():
    agent = do_agent("surrogate", 10)
    while agent.bootstrapping:
        agent.step()
    n_db = len(agent.database)
    for _ in range(15):
        rec = agent.step()
        assert rec.movements == 1
    assert len(agent.database) <= n_db + 15


def test_counts_real_mode_touches_and_db():
    agent = do_agent("real", 10)
    while agent.bootstrapping:
        agent.step()
    n_db = len(agent.database)
    recs = agent.run(10)
    assert len(agent.database) - n_db == sum(r.touches for r in recs)
    for r in recs:
        if r.touch is not None:  # the record keeps the touch closest to its goal
            assert r.touches >= 1


@pytest.mark.parametrize("budget", ["exact", "scripts"])
def test_memory_best_keeps_only_the_result(budget):
    agent = do_agent("real", 10, memory="best", budget=budget)
    while agent.bootstrapping:
        agent.step()
    for _ in range(10):
        n_db = len(agent.database)
        rec = agent.step()
        assert rec.movements >= 10
        if rec.touch is None:
            assert len(agent.database) == n_db
        else:  # exactly the best command, with its observation, replaces the prediction
            assert len(agent.database) == n_db + 1
            assert np.array_equal(agent.database.q[-1], rec.q)
            assert np.array_equal(agent.database.x[-1], rec.touch.x)
    # "all" keeps more than one touch per iteration on the same seed: the two readings differ
    keep_all = do_agent("real", 10, memory="all", budget=budget)
    keep_all.run(agent.iteration)
    assert len(keep_all.database) > len(agent.database)


def test_paper_presets_keep_the_best_scripts_presets_all():
    assert get_strategy("dgb-do").direct_optimization.memory == "best"
    assert get_strategy("rgb-do").direct_optimization.memory == "best"
    assert get_strategy("dgb-do-scripts").direct_optimization.memory == "all"
    assert get_strategy("rgb-do-scripts").direct_optimization.memory == "all"


def test_do_result_budget_direct():
    agent = do_agent("real", 10)
    while agent.bootstrapping:
        agent.step()
    goal = agent.interest_model.ask()
    calls = []

    def execute(qs):
        calls.append(len(qs))
        return agent._execute_batch(qs)

    result = agent.direct_optimization.optimize(goal, agent.inverse(goal), execute=execute)
    agent.interest_model.tell(goal, None)
    assert sum(calls) == 10 and len(result.candidates) == 10 and len(result.fitnesses) == 10
    assert result.fitness == result.fitnesses.min()
    assert np.all(result.candidates >= agent.action_space.low)
    assert np.all(result.candidates <= agent.action_space.high)


def test_do_uses_no_global_rng_and_is_deterministic():
    legacy = np.random  # the legacy global generator, on purpose (ruff NPY002 otherwise)
    legacy.seed(123)
    state = legacy.get_state()[1].copy()
    a = do_agent("real", 10, seed=5).run(40)
    assert np.array_equal(legacy.get_state()[1], state), "global numpy RNG untouched"
    legacy.seed(999)  # perturbing the global RNG changes nothing
    b = do_agent("real", 10, seed=5).run(40)
    assert a == b


def test_real_mode_needs_execute():
    agent = do_agent("real", 10)
    with pytest.raises(ValueError, match="needs an execute callback"):
        agent.direct_optimization.optimize(np.zeros(2), np.zeros(3))
