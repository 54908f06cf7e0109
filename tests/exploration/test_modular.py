"""The modular agent: module-selection rules, AMB progress, per-module isolation, shared memory."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys

import numpy as np
import pytest

from selftouch.exploration.modular import (
    CompetenceProgress,
    GoalModule,
    ModularAgent,
    ModularEnvironment,
    ModuleChoice,
    ModuleEnvironment,
    fixed_schedule,
)
from selftouch.exploration.modular_configs import (
    ModularStrategyConfig,
    get_modular_strategy,
    modular_strategy_from_dict,
    modular_strategy_names,
    modular_strategy_to_dict,
)
from selftouch.exploration.strategies import get_strategy
from selftouch.interface import ActionSpace, ObservationSpace, Touch
from selftouch.simulation.toy_modules import ToyModularBody
from selftouch.validation import ParameterError

BODY = ToyModularBody(hands=("a", "b"))


def amb(**changes) -> ModularStrategyConfig:
    return dataclasses.replace(get_modular_strategy("amb-dgb"), **changes)


# ------------------------------------------------------------------------------ module selection
def test_amb_probabilities_are_proportional_to_interest_with_eps():
    choice = ModuleChoice(4, amb(eps=0.2), n_iterations=None, rng=np.random.default_rng(0))
    interests = np.array([0.0, 1.0, 3.0, 0.0])
    expected = 0.2 / 4 + 0.8 * interests / 4.0
    np.testing.assert_allclose(choice.probabilities(interests, 0), expected)
    draws = np.bincount([choice.choose(interests, i) for i in range(20_000)], minlength=4)
    # binomial standard error at n = 20000 is below 0.0035: 5 sigma
    np.testing.assert_allclose(draws / 20_000, expected, atol=0.018)


def test_amb_without_eps_never_picks_a_module_without_interest():
    choice = ModuleChoice(3, amb(eps=0.0), n_iterations=None, rng=np.random.default_rng(1))
    interests = np.array([0.0, 0.25, 0.75])
    picks = np.bincount([choice.choose(interests, i) for i in range(4000)], minlength=3)
    assert picks[0] == 0
    assert 0.70 < picks[2] / 4000 < 0.80


def test_amb_eps_one_and_zero_interests_are_uniform():
    for eps, interests in ((1.0, np.array([0.0, 0.0, 5.0])), (0.2, np.zeros(3))):
        choice = ModuleChoice(3, amb(eps=eps), n_iterations=None, rng=np.random.default_rng(2))
        np.testing.assert_allclose(choice.probabilities(interests, 0), np.full(3, 1 / 3))
        picks = np.bincount([choice.choose(interests, i) for i in range(6000)], minlength=3)
        assert np.all(np.abs(picks / 6000 - 1 / 3) < 0.03), picks


def test_random_selection_ignores_interest():
    config = get_modular_strategy("random-dgb")
    choice = ModuleChoice(2, config, n_iterations=None, rng=np.random.default_rng(3))
    interests = np.array([0.0, 100.0])
    np.testing.assert_allclose(choice.probabilities(interests, 5), [0.5, 0.5])
    picks = np.bincount([choice.choose(interests, i) for i in range(4000)], minlength=2)
    assert abs(picks[0] / 4000 - 0.5) < 0.04


def test_fixed_schedule_splits_the_budget_evenly_in_order():
    np.testing.assert_array_equal(fixed_schedule(3, 10), [0, 3, 6, 10])
    config = get_modular_strategy("fixed-dgb")
    choice = ModuleChoice(3, config, n_iterations=10, rng=np.random.default_rng(4))
    sequence = [choice.choose(np.array([9.0, 0.0, 0.0]), i) for i in range(10)]
    assert sequence == [0, 0, 0, 1, 1, 1, 2, 2, 2, 2]
    np.testing.assert_array_equal(choice.probabilities(np.zeros(3), 4), [0.0, 1.0, 0.0])
    assert choice.choose(np.zeros(3), 10) == 0  # past the budget the schedule restarts
    agent = ModularAgent(BODY, config, rng=np.random.default_rng(0), n_iterations=403)
    counts = np.bincount([r.module for r in agent.run(403)], minlength=4)
    np.testing.assert_array_equal(counts, [100, 101, 101, 101])


def test_fixed_selection_needs_the_budget():
    message = (
        "The 'n_iterations' parameter of ModularAgent must be an int in the range [1, inf) with "
        "selection 'fixed' (the budget to split). Got None instead."
    )
    with pytest.raises(ParameterError, match=re.escape(message)):
        ModularAgent(BODY, get_modular_strategy("fixed-rgb"), rng=np.random.default_rng(0))


# ------------------------------------------------------------------------------ AMB progress
def test_competence_progress_on_a_hand_made_sequence():
    tracker = CompetenceProgress(np.zeros(2), np.array([3.0, 4.0]), window=2)
    assert tracker.dist_max == 5.0  # competences are distances / d_max, clipped at -1
    # first goal: no earlier goal, progress 0
    assert tracker.update(np.array([1.0, 1.0]), np.array([1.0, 2.0])) == 0.0
    assert tracker.progress == 0.0
    # second goal (2, 1): nearest earlier goal (1, 1) reached (1, 2); c_old = -|(2,1)-(1,2)| / 5
    p = tracker.update(np.array([2.0, 1.0]), np.array([2.0, 1.5]))
    assert p == pytest.approx((-0.5 + np.sqrt(2.0)) / 5)
    assert tracker.progress == pytest.approx(p / 2)
    # third goal far away: competence clipped at -1; nearest earlier goal is (2, 1)
    p3 = tracker.update(np.array([3.0, 4.0]), np.array([-10.0, -10.0]))
    assert p3 == pytest.approx(-1.0 + np.hypot(1.0, 2.5) / 5)
    assert tracker.progress == pytest.approx(p / 2 + (p3 - p / 2) / 2)
    assert tracker.interest == pytest.approx(abs(tracker.progress))
    assert tracker.n_goals == 3


def test_misses_are_ignored_or_scored_worst():
    ignore = CompetenceProgress(np.zeros(2), np.ones(2), window=1)
    assert ignore.update(np.zeros(2), None) is None and ignore.n_goals == 0
    worst = CompetenceProgress(np.zeros(2), np.ones(2), window=1, misses="worst")
    assert worst.update(np.zeros(2), None) == 0.0
    # a touch at the goal after a miss near it: progress = 0 - (-1)
    assert worst.update(np.array([0.1, 0.0]), np.array([0.1, 0.0])) == pytest.approx(1.0)
    # and a miss after a touch: c = -1, c_old = -|g - x'| / d_max
    p = worst.update(np.array([0.1, 0.1]), None)
    assert p == pytest.approx(-1.0 + 0.1 / np.sqrt(2))


# ------------------------------------------------------------------------------ a hand-made body
class TwoParts:
    """One hand, parts A and B; every movement touches both (taxel 0 of A, taxel 1 of B)."""

    def __init__(self) -> None:
        self.modules = (GoalModule("h", "A"), GoalModule("h", "B"))
        space = {
            "A": ObservationSpace(
                part="A",
                taxels=[[0.0, 0.0], [1.0, 1.0]],
                low=[-1, -1],
                high=[2, 2],
                test_taxels=(0, 1),
            ),
            "B": ObservationSpace(
                part="B",
                taxels=[[5.0, 5.0], [6.0, 6.0]],
                low=[4, 4],
                high=[7, 7],
                test_taxels=(0, 1),
            ),
        }
        self.spaces = space
        self.calls: list[tuple[str, np.ndarray]] = []

    def action_space(self, module: GoalModule) -> ActionSpace:
        home = [0.0, 0.0] if module.part == "A" else [0.5, 0.5]
        return ActionSpace(names=("j0", "j1"), low=[-1, -1], high=[1, 1], home=home)

    def observation_space(self, module: GoalModule) -> ObservationSpace:
        return self.spaces[module.part]

    def execute(self, hand: str, q: np.ndarray) -> dict[str, Touch]:
        self.calls.append((hand, np.array(q)))
        return {
            "A": Touch(x=self.spaces["A"].taxels[0], taxel=0),
            "B": Touch(x=self.spaces["B"].taxels[1], taxel=1),
            "elsewhere": Touch(x=np.zeros(2), taxel=0),  # a part without a module: dropped
        }

    def execute_batch(self, hand: str, qs: np.ndarray) -> list[dict[str, Touch]]:
        return [self.execute(hand, q) for q in qs]


def test_shared_memory_a_touch_by_module_a_serves_module_b():
    env = TwoParts()
    assert isinstance(env, ModularEnvironment)
    agent = ModularAgent(
        env, get_modular_strategy("fixed-rgb"), rng=np.random.default_rng(0), n_iterations=100
    )
    record = agent.step()  # module A (fixed schedule), a bootstrap move around A's home
    assert record.module == 0 and record.phase == "bootstrap"
    assert set(record.touches) == {"A", "B"}
    q = env.calls[0][1]
    assert len(agent.database(1)) == 1
    np.testing.assert_array_equal(agent.database(1).q[0], q)
    np.testing.assert_array_equal(agent.learner(1).inverse(np.array([6.0, 6.0])), q)
    assert agent.touches == {"h-A": 1, "h-B": 1}
    # module B's inverse over the shared memory, as the evaluation uses it
    view = ModuleEnvironment(env, agent.modules[1])
    assert view.execute(q).taxel == 1
    assert [t.taxel for t in view.execute_batch(np.stack([q, q]))] == [1, 1]


def test_bootstrap_counts_touches_of_the_part_from_any_module():
    env = TwoParts()
    agent = ModularAgent(
        env, get_modular_strategy("fixed-rgb"), rng=np.random.default_rng(0), n_iterations=40
    )
    records = agent.run(40)
    # A bootstraps 10 moves (10 touches of A); B's memory then holds 10 touches too: B explores
    assert [r.phase for r in records[:10]] == ["bootstrap"] * 10
    assert all(r.phase == "explore" for r in records[10:])
    assert records[20].module == 1 and records[20].goal is not None
    # the bootstrap babbles around the module's own home (+-0.5 rad)
    qs = np.array([q for _, q in env.calls[:10]])
    assert np.all(np.abs(qs) <= 0.5 + 1e-12)


def test_interest_models_see_only_their_own_goals():
    agent = ModularAgent(BODY, get_modular_strategy("amb-sagg"), rng=np.random.default_rng(5))
    told: dict[int, list[np.ndarray]] = {k: [] for k in range(len(agent.modules))}
    for k in told:
        model = agent.interest_model(k)
        original = model.tell

        def spy(goal, outcome, _k=k, _original=original):
            told[_k].append(np.array(goal))
            return _original(goal, outcome)

        model.tell = spy  # type: ignore[method-assign]
    records = agent.run(600)
    for k, module in enumerate(agent.modules):
        own = [r for r in records if r.module == k and r.phase == "explore"]
        assert len(own) > 20
        np.testing.assert_array_equal(np.array(told[k]), np.array([r.goal for r in own]))
        hits = sum(module.part in r.touches for r in own)
        assert agent.interest_model(k).n_goals == hits  # SAGG-RIAC stores touching goals
        assert agent.progress_tracker(k).n_goals == hits


def test_memory_is_per_hand_and_part_and_holds_every_touch():
    agent = ModularAgent(BODY, get_modular_strategy("random-rgb"), rng=np.random.default_rng(6))
    records = agent.run(800)
    multi = 0
    for hand in ("a", "b"):
        for part in ("outer", "inner"):
            moves = [r for r in records if agent.modules[r.module].hand == hand]
            touching = [r for r in moves if part in r.touches]
            db = agent.memory[hand][part]
            assert len(db) == len(touching) > 0
            np.testing.assert_array_equal(db.q, np.array([r.q for r in touching]))
            np.testing.assert_array_equal(db.taxel, [r.touches[part].taxel for r in touching])
            # touches of this part made while another part's module was exploring
            multi += sum(agent.modules[r.module].part != part for r in touching)
    assert multi > 0


def test_selection_probabilities_follow_interests():
    agent = ModularAgent(BODY, get_modular_strategy("amb-dgb"), rng=np.random.default_rng(7))
    agent.run(400)
    interests = agent.interests()
    assert interests.shape == (4,) and np.all(interests >= 0) and interests.sum() > 0
    expected = 0.2 / 4 + 0.8 * interests / interests.sum()
    np.testing.assert_allclose(agent.selection_probabilities(), expected)


# ------------------------------------------------------------------------------ determinism
def _trace(seed: int, name: str = "amb-dgb", n: int = 150) -> list[tuple]:
    agent = ModularAgent(
        BODY, get_modular_strategy(name), rng=np.random.default_rng(seed), n_iterations=n
    )
    return [
        (
            r.module,
            r.phase,
            None if r.goal is None else tuple(r.goal),
            tuple(r.q),
            tuple(sorted((p, t.taxel) for p, t in r.touches.items())),
            r.progress,
        )
        for r in agent.run(n)
    ]


@pytest.mark.parametrize("name", modular_strategy_names())
def test_same_seed_identical_other_seed_differs(name):
    first = _trace(11, name)
    assert first == _trace(11, name)
    assert first != _trace(12, name)


def test_noisy_body_is_deterministic_given_its_generator():
    def run(seed: int) -> list[tuple]:
        body = ToyModularBody(motor_noise=0.01, rng=np.random.default_rng(seed))
        agent = ModularAgent(body, get_modular_strategy("amb-rgb"), rng=np.random.default_rng(0))
        return [tuple(sorted((p, t.taxel) for p, t in r.touches.items())) for r in agent.run(200)]

    assert run(1) == run(1)
    assert run(1) != run(2)


# ------------------------------------------------------------------------------ configs
def test_presets_round_trip_and_are_named():
    assert {"amb-dgb", "amb-rgb", "random-dgb", "fixed-dgb"} <= set(modular_strategy_names())
    for name in modular_strategy_names():
        config = get_modular_strategy(name)
        assert config.name == name
        assert modular_strategy_from_dict(modular_strategy_to_dict(config)) == config
    assert get_modular_strategy("amb-dgb").module_strategy == get_strategy("dgb-32x32")
    assert get_modular_strategy("amb-dgb").selection == "amb"


def test_config_errors_name_the_parameter():
    with pytest.raises(
        ParameterError,
        match=re.escape(
            "The 'eps' parameter of ModularStrategyConfig must be a float in the range [0.0, 1.0]. "
            "Got 1.5 instead."
        ),
    ):
        amb(eps=1.5)
    with pytest.raises(
        ParameterError,
        match=re.escape(
            "The 'selection' parameter of ModularStrategyConfig must be one of ['amb', 'random', "
            "'fixed']. Got 'greedy' instead."
        ),
    ):
        amb(selection="greedy")
    with pytest.raises(
        ParameterError,
        match=re.escape(
            "must be a goal-babbling StrategyConfig (every module chooses goals in its own space). "
            "Got 'rmb' instead."
        ),
    ):
        amb(module_strategy=get_strategy("rmb"))
    with pytest.raises(ParameterError, match=re.escape("must have direct_optimization None")):
        amb(module_strategy=get_strategy("dgb-do"))
    with pytest.raises(
        ParameterError,
        match=re.escape("Unknown modular strategy 'amb-dbg'. Did you mean 'amb-dgb'?"),
    ):
        get_modular_strategy("amb-dbg")
    with pytest.raises(ParameterError, match=re.escape("Unknown parameter 'epsilon'")):
        modular_strategy_from_dict({**modular_strategy_to_dict(amb()), "epsilon": 0.1})


def test_agent_refuses_wrong_arguments():
    with pytest.raises(TypeError, match=re.escape("ModularAgent needs a ModularStrategyConfig")):
        ModularAgent(BODY, get_strategy("rgb"), rng=np.random.default_rng(0))  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=re.escape("ModularAgent needs rng=np.random.Generator")):
        ModularAgent(BODY, amb(), rng=0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=re.escape("ModularAgent needs a selftouch.exploration")):
        ModularAgent(object(), amb(), rng=np.random.default_rng(0))  # type: ignore[arg-type]


@pytest.mark.slow
def test_modular_agent_and_toy_body_do_not_import_mujoco():
    code = (
        "import sys, numpy as np\n"
        "from selftouch.exploration.modular import ModularAgent\n"
        "from selftouch.exploration.modular_configs import get_modular_strategy\n"
        "from selftouch.simulation.toy_modules import ToyModularBody\n"
        "ModularAgent(ToyModularBody(), get_modular_strategy('amb-dgb'),\n"
        "             rng=np.random.default_rng(0)).run(50)\n"
        "assert 'mujoco' not in sys.modules, sorted(m for m in sys.modules if 'mujoco' in m)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
