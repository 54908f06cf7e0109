"""The pruned task model: which geoms each task keeps, and that no contact that can occur changes."""

import re

import mujoco
import numpy as np
import pytest

from selftouch.robot.nao import NAO
from selftouch.simulation import make_nao_task
from selftouch.simulation.model import ModelOptions, build_model, kept_geoms
from selftouch.simulation.render import SkinView, visual_model
from selftouch.skin.layout import build_skin_part

TASKS = [
    (hand, part)
    for hand in ("right", "left")
    for part in ("torso", "head", "l_wrist", "r_wrist")
    if part != f"{hand[0]}_wrist"
]


def geom_names(model: mujoco.MjModel) -> set[str]:
    return {model.geom(g).name for g in range(model.ngeom)}


def families(names: set[str]) -> set[str]:
    """Geom names with skin-module numbers folded: ``skin_head_03`` -> ``skin_head_*``."""
    return {re.sub(r"_\d+$", "_*", n) for n in names}


def task_pair(hand, part, collisions, motor_noise=0.0):
    return [
        make_nao_task(
            hand=hand, part=part, collisions=collisions, motor_noise=motor_noise, prune=prune
        )
        for prune in (True, False)
    ]


@pytest.mark.parametrize("collisions", ["hand", "all"])
@pytest.mark.parametrize("hand,part", TASKS)
def test_each_task_drops_what_it_cannot_touch(hand, part, collisions):
    pruned, full = task_pair(hand, part, collisions)
    dropped = families(geom_names(full.body.model) - geom_names(pruned.body.model))
    me, other = ("R", "L") if hand == "right" else ("L", "R")
    if part.endswith("_wrist"):  # both arms move: everything can touch
        assert dropped == set()
        return
    rest = {f"{other}_forearm", f"{other}_hand", f"{other}_pen", f"{other}_pen_tip"}
    rest |= {f"{other.lower()}_wrist_casing", f"skin_{other.lower()}_wrist_*"}
    if collisions == "hand":  # the own upper arm and forearm collide only with the other hand
        rest |= {f"{me}_upper_arm", f"{me}_forearm"}
    assert dropped == rest
    kept = geom_names(pruned.body.model)
    assert {"head_body", "torso_body", f"{other}_upper_arm", f"{me}_pen_tip"} <= kept
    assert {f"skin_{part}_00", f"skin_{me.lower()}_wrist_00"} <= kept


def test_kept_geoms_keeps_everything_when_both_arms_move_and_never_drops_visuals():
    skin = tuple(build_skin_part(s, "low") for s in NAO.skin)
    every = ModelOptions(actuated=tuple(j.name for j in NAO.joints), skin_parts=skin)
    assert kept_geoms(NAO, every) == geom_names(build_model(NAO, every))
    joints = tuple(j.name for j in NAO.joints if j.name in NAO.limbs["right"])
    options = ModelOptions(actuated=joints, skin_parts=skin, taxel_visuals=True, prune=True)
    pruned = build_model(NAO, options)
    taxels = {g for g in geom_names(pruned) if g.startswith("taxel_")}
    assert len(taxels) == sum(p.n_taxels for p in skin)  # every part's taxel visuals stay
    assert geom_names(pruned) - taxels == kept_geoms(NAO, options)


@pytest.mark.parametrize("collisions", ["hand", "all"])
@pytest.mark.parametrize("hand,part", [("right", "torso"), ("left", "torso"), ("right", "head")])
def test_no_possible_contact_involves_a_dropped_geom(hand, part, collisions):
    """Over the task's joint box (with its inward limits), nothing dropped comes within 1 cm."""
    pruned, full = task_pair(hand, part, collisions)
    dropped = geom_names(full.body.model) - geom_names(pruned.body.model)
    model = full.body.model
    model.geom_margin[:] = 0.01  # report every allowed pair closer than 1 cm
    data = mujoco.MjData(model)
    space = full.action_space
    rng = np.random.default_rng(0)
    qs = rng.uniform(space.low, space.high, size=(1500, space.motor_dim))
    roll = space.names.index(f"{hand[0].upper()}ShoulderRoll")
    inward = space.high[roll] if hand == "right" else space.low[roll]
    qs[::3, roll] = inward  # the arm nearest the body, where the gap is smallest
    is_dropped = np.array([model.geom(g).name in dropped for g in range(model.ngeom)])
    qadr = [model.jnt_qposadr[model.joint(n).id] for n in full.body.joint_names]
    for q in qs:
        data.qpos[qadr] = full.body_posture(q)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)
        pairs = data.contact.geom[: data.ncon]
        assert not is_dropped[pairs].any(), [model.geom(g).name for g in pairs[is_dropped[pairs]]]


@pytest.mark.parametrize("collisions", ["hand", "all"])
@pytest.mark.parametrize("hand,part", TASKS)
def test_pruned_task_touches_like_the_full_one_in_fast_mode(hand, part, collisions):
    pruned, full = task_pair(hand, part, collisions)
    pruned.mode = full.mode = "fast"
    space = full.action_space
    rng = np.random.default_rng(1)
    qs = np.clip(space.home + rng.uniform(-0.6, 0.6, (40, space.motor_dim)), space.low, space.high)
    touched = 0
    for q in np.vstack([space.home, qs]):
        a, b = pruned.reach(q), full.reach(q)
        assert (a.part, a.taxel, a.activated, a.steps) == (b.part, b.taxel, b.activated, b.steps)
        assert np.array_equal(a.final_q, b.final_q)
        seen, expected = pruned.touch_of(a), full.touch_of(b)
        assert (seen is None) == (expected is None)
        assert seen is None or (seen.taxel == expected.taxel and np.array_equal(seen.x, expected.x))
        touched += seen is not None
    assert touched > 0  # the postures do test touches


def test_pruned_task_moves_bit_for_bit_like_the_full_one_in_physical_mode():
    pruned, full = task_pair("right", "torso", "hand", motor_noise=0.01)
    space = full.action_space
    qs = space.home + np.random.default_rng(2).uniform(-0.4, 0.4, (6, space.motor_dim))
    for task in (pruned, full):
        task.rng = np.random.default_rng(3)
    for q in np.clip(qs, space.low, space.high):
        a, b = pruned.reach(q), full.reach(q)
        assert (a.part, a.taxel, a.contacts, a.steps) == (b.part, b.taxel, b.contacts, b.steps)
        assert np.array_equal(a.final_q, b.final_q) and np.array_equal(a.target_q, b.target_q)


def test_rendering_draws_the_full_body_of_a_pruned_task():
    pruned, full = task_pair("right", "torso", "hand")
    assert pruned.body.model.ngeom < full.body.model.ngeom
    drawn = geom_names(visual_model(pruned.body))
    assert drawn == geom_names(visual_model(full.body))
    assert {"head_body", "L_forearm", "L_pen", "R_upper_arm", "skin_l_wrist_00"} <= drawn
    views = [SkinView(task.body, part="torso") for task in (pruned, full)]  # no GL until render
    assert np.array_equal(views[0].model.geom_rgba, views[1].model.geom_rgba)  # see-through arms
    assert np.array_equal(views[0]._arm_geoms(), views[1]._arm_geoms())


def test_make_nao_task_checks_prune():
    from selftouch.validation import ParameterError

    with pytest.raises(ParameterError, match="'prune' parameter of make_nao_task"):
        make_nao_task(prune="yes")  # type: ignore[arg-type]
