"""Reachability of the taxels: static postures and movements, deterministic given the generator."""

import re

import numpy as np
import pytest

from selftouch.simulation import make_nao_task
from selftouch.simulation.reachability import static_reachability, touched_by_movements
from selftouch.validation import ParameterError


@pytest.fixture(scope="module")
def task():
    return make_nao_task(part="torso", resolution="low", motor_noise=0.0)


def test_static_reachability_is_seeded_and_contains_the_home_touch(task):
    kwargs = {"n_samples": 200, "n_refine": 1, "n_starts": 1}
    first = static_reachability(task, rng=np.random.default_rng(3), **kwargs)
    assert first.dtype == bool and first.shape == (task.observation_space.n_taxels,)
    assert np.array_equal(first, static_reachability(task, rng=np.random.default_rng(3), **kwargs))
    home = task.touch_of(task.body.contacts_at(task.body_posture(task.action_space.home)))
    assert home is not None and first[home.taxel]
    assert 0 < first.sum() < first.size  # the far side of the chest is out of the hand's reach


def test_allowing_deeper_contact_finds_a_superset_on_the_same_samples(task):
    kwargs = {"n_samples": 150, "n_refine": 0, "n_starts": 0}  # sampling only: same postures
    strict = static_reachability(task, rng=np.random.default_rng(0), max_depth=0.0005, **kwargs)
    loose = static_reachability(task, rng=np.random.default_rng(0), max_depth=0.02, **kwargs)
    assert np.all(loose[strict]) and loose.sum() > strict.sum()


def test_touched_by_movements_counts_each_observed_touch(task):
    counts = touched_by_movements(
        task, rng=np.random.default_rng(1), n_targets=30, mode="fast", targets="home"
    )
    assert counts.shape == (25,) and counts.dtype.kind == "i"
    again = touched_by_movements(
        task, rng=np.random.default_rng(1), n_targets=30, mode="fast", targets="home"
    )
    assert np.array_equal(counts, again) and 0 < counts.sum() <= 30
    rng = np.random.default_rng(1)
    qs = np.clip(
        task.action_space.home + rng.uniform(-0.5, 0.5, (30, 5)),
        task.action_space.low,
        task.action_space.high,
    )
    fast = task.with_rng(rng)
    fast.mode = "fast"
    touches = [t.taxel for t in (fast.execute(q) for q in qs) if t is not None]
    assert np.array_equal(counts, np.bincount(touches, minlength=25))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda t: static_reachability(t, rng=None), "'rng' parameter of static_reachability"),
        (
            lambda t: static_reachability(t, rng=np.random.default_rng(), n_samples=1),
            "The 'n_samples' parameter of static_reachability must be an int in the range "
            "[2, inf). Got 1 instead.",
        ),
        (
            lambda t: touched_by_movements(t, rng=np.random.default_rng(), targets="grid"),
            "The 'targets' parameter of touched_by_movements must be one of ['uniform', 'home'].",
        ),
        (lambda t: touched_by_movements("torso", rng=None), "'task' parameter of touched_by"),
    ],
)
def test_bad_arguments_name_themselves(task, call, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        call(task)


def test_the_shipped_table_is_of_the_current_task_version():
    from selftouch.simulation.reachability_table import load_table
    from selftouch.simulation.task import TASK_VERSION

    table = load_table()
    assert table["task_version"] == TASK_VERSION, (
        "the reachability table is stale: run `python benchmarks/reachability.py`"
    )


def test_the_table_covers_the_paper_settings_with_one_class_per_taxel():
    from selftouch.simulation.reachability_table import TAXEL_CLASSES, taxel_classes

    for part in ("torso", "head"):
        for resolution in ("low", "high"):
            task = make_nao_task(part=part, resolution=resolution, motor_noise=0.0)
            for collisions in ("hand", "all"):
                classes = taxel_classes("right", part, resolution, collisions)
                assert classes is not None and len(classes) == task.observation_space.n_taxels
                assert set(classes) <= set(TAXEL_CLASSES)
                assert "pen-rest" in classes  # the home posture rests the pen on the skin
    assert taxel_classes("left", "torso", "low", "hand") is None  # not computed: unknown


def test_movement_search_is_seeded_and_records_first_blocks(task):
    from selftouch.simulation.reachability import movement_search

    counts, first = movement_search(task, rng=np.random.default_rng(0), n_movements=30, block=10)
    again = movement_search(task, rng=np.random.default_rng(0), n_movements=30, block=10)
    assert np.array_equal(counts, again[0]) and np.array_equal(first, again[1])
    assert np.array_equal(first >= 0, counts > 0) and first.max() <= 2
