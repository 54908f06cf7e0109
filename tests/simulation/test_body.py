"""The MuJoCo body: model from the description, movements, contacts, bad input, determinism."""

import re

import mujoco
import numpy as np
import pytest

from selftouch.interface import Environment, Touch
from selftouch.robot.nao import DEFAULT_MOTOR_NOISE, NAO
from selftouch.simulation import Body, BodyConfig, make_nao_task
from selftouch.simulation.model import ModelOptions, build_model
from selftouch.validation import ParameterError


@pytest.fixture(scope="module", params=["low", "high"])
def body(request):
    return Body(BodyConfig(resolution=request.param, motor_noise=0.0))


def test_model_is_generated_from_the_description(body):
    m = body.model
    for name in body.joint_names:
        joint = NAO.joint(name)
        j = m.joint(name)
        assert np.allclose(m.jnt_range[j.id], [joint.low, joint.high])
        assert np.allclose(m.jnt_axis[j.id], joint.axis)
        assert np.allclose(m.body_pos[m.jnt_bodyid[j.id]], joint.origin)
    for link in NAO.links:
        assert np.isclose(m.body_mass[m.body(link.name).id], link.mass)
    assert m.nu == len(body.joint_names)
    # one collision mesh per skin module, whatever the resolution
    modules = [m.geom(g).name for g in range(m.ngeom) if m.geom(g).name.startswith("skin_")]
    assert len(modules) == 25 + 24 + 27 + 27


def test_taxel_world_positions_at_zero_are_the_casing_positions(body):
    torso = body.skin["torso"]
    assert np.allclose(body.taxel_world_positions("torso"), torso.positions_in_link())
    head = body.taxel_world_positions("head")
    assert np.allclose(head, body.skin["head"].positions_in_link() + [0, 0, 0.1265])
    # turning the head by HeadYaw rotates its taxels and normals about the vertical axis
    q = np.zeros(body.n_joints)
    q[body.joint_names.index("HeadYaw")] = np.pi / 2
    turned = body.taxel_world_positions("head", q)
    rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert np.allclose(turned - [0, 0, 0.1265], (head - [0, 0, 0.1265]) @ rz.T)
    assert np.allclose(body.taxel_world_normals("head", q), body.skin["head"].normals @ rz.T)


@pytest.mark.parametrize("mode", ["fast", "physical"])
@pytest.mark.parametrize("part", ["torso", "head"])
def test_home_postures_touch_the_target_with_the_pen_tip(body, mode, part):
    outcome = body.reach(body.home(part), mode=mode)
    assert outcome.part == part
    assert outcome.contact_geom == "tip"
    assert outcome.contact_geom_name == "R_pen_tip"
    assert outcome.taxel in outcome.activated[part]
    assert outcome.settled and outcome.steps > 0 and not outcome.clipped


@pytest.mark.parametrize("mode", ["fast", "physical"])
def test_zero_posture_touches_nothing(body, mode):
    outcome = body.reach(np.zeros(body.n_joints), mode=mode)
    assert not outcome.touched and outcome.activated == {} and outcome.contacts == 0
    assert outcome.clipped == ("RElbowRoll",)  # its range starts at 0.0349 rad
    assert np.allclose(outcome.final_q, np.clip(0.0, body.low, body.high), atol=1e-2)  # servo sag


def test_fast_sweep_stops_at_the_first_contact(body):
    home = body.home("torso")
    outcome = body.reach(home * 1.04, mode="fast")  # aims through the chest
    assert outcome.touched
    # it stopped before the target, on the straight joint-space path from 0
    ratio = outcome.final_q[np.abs(home) > 0] / (1.04 * home[np.abs(home) > 0])
    assert np.allclose(ratio, ratio[0], atol=1e-9) and ratio[0] < 1.0


def test_bad_targets_raise_clear_errors(body):
    n = body.n_joints
    with pytest.raises(ValueError, match=re.escape(f"must have shape ({n},)")):
        body.reach(np.zeros(n + 1))
    with pytest.raises(
        ValueError, match=re.escape("must be finite; got NaN/inf for ['HeadPitch']")
    ):
        body.reach([0, np.nan] + [0] * (n - 2))
    with pytest.raises(ValueError, match="must be finite"):
        body.reach([np.inf] * n)
    with pytest.raises(
        ParameterError,
        match=re.escape(
            "The 'mode' parameter of Body.reach must be one of ['fast', 'physical'] or None. "
            "Got 'slow' instead."
        ),
    ):
        body.reach(np.zeros(n), mode="slow")


def test_out_of_range_targets_are_clipped_and_reported(body):
    q = np.zeros(body.n_joints)
    q[body.joint_names.index("RShoulderRoll")] = -5.0
    outcome = body.reach(q)
    assert "RShoulderRoll" in outcome.clipped and "RElbowRoll" in outcome.clipped
    assert outcome.final_q[body.joint_names.index("RShoulderRoll")] >= -1.32645 - 1e-9


def test_a_body_without_noise_is_deterministic(body):
    rng = np.random.default_rng(0)
    qs = rng.uniform(body.low, body.high, size=(12, body.n_joints))
    for mode in ("fast", "physical"):
        first = [body.reach(q, mode=mode).to_dict() for q in qs]
        assert first == [body.reach(q, mode=mode).to_dict() for q in qs]
        assert all(np.array_equal(o["target_q"], o["commanded_q"]) for o in first)


def test_physical_timeout_gives_no_observation():
    body = Body(BodyConfig(timeout=0.1, poll_interval=0.1, motor_noise=0.0))
    outcome = body.reach(body.home("torso"), mode="physical")
    assert not outcome.settled and not outcome.touched


def test_taxel_activation_rule():
    body = Body(BodyConfig(resolution="high"))
    rule = body.contacts
    info = next(i for i in rule.module_of_geom.values() if i.part == "torso" and i.module == 6)
    data = body._workspace()
    mujoco.mj_kinematics(body.model, data)
    skin = body.skin["torso"]
    rot = data.xmat[info.body].reshape(3, 3)
    frame = skin.module_rotations[6]
    centre = skin.module_centres[6]

    def world(local_xy):
        p = centre + frame @ np.array([local_xy[0], local_xy[1], 0.0])
        return rot @ p + data.xpos[info.body]

    pad3 = int(np.flatnonzero((skin.triangle == 6) & (skin.pad == 3))[0])
    hits, nearest = rule.taxels_at(data, info, world((0.0, 0.0)), 0.0)
    assert list(hits) == [pad3] and nearest == pad3
    # 3.2 mm from the centre pad: off its 2.2 mm disc for a sharp point, on it for the 10 mm tip
    hits, _ = rule.taxels_at(data, info, world((0.0, 0.0032)), 0.0)
    assert pad3 not in hits
    hits, nearest = rule.taxels_at(data, info, world((0.0, 0.0032)), 0.010)
    assert pad3 in hits and nearest == pad3
    # near a module corner, far from every pad: casing, no taxel
    hits, nearest = rule.taxels_at(data, info, world((0.0, -0.0170)), 0.010)
    assert hits.size == 0 and nearest == -1


def test_skin_parts_option_limits_sensing():
    body = Body(BodyConfig(skin_parts=("head",), motor_noise=0.0))
    outcome = body.reach(body.home("torso"))
    assert not outcome.touched and outcome.contacts > 0  # the casing is still there
    with pytest.raises(KeyError, match="Available parts: torso, head, r_wrist, l_wrist"):
        Body(BodyConfig(skin_parts=("belly",)))


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("resolution", "medium", "must be one of ['low', 'high']. Got 'medium' instead."),
        (
            "actuated",
            ("tail",),
            "must be a tuple of at least 1 items, each one of ['right', 'left', 'head']. "
            "Got ('tail',) instead.",
        ),
        ("mode", "slow", "must be one of ['fast', 'physical']. Got 'slow' instead."),
        ("collisions", "none", "must be one of ['hand', 'all']. Got 'none' instead."),
        ("motor_noise", -0.01, "must be a float in the range [0.0, 0.5]. Got -0.01 instead."),
        ("start_jitter", float("nan"), "must be a float in the range [0.0, 0.5]. Got nan instead."),
        ("timeout", 0, "must be a float in the range (0.0, inf). Got 0 instead."),
        ("bisection_steps", 1.5, "must be an int in the range [0, inf). Got 1.5 instead."),
    ],
)
def test_body_config_rejects_bad_values(field, value, message):
    with pytest.raises(
        ParameterError, match=re.escape(f"The {field!r} parameter of BodyConfig {message}")
    ):
        BodyConfig(**{field: value})


def test_body_config_defaults_are_the_papers_protocol():
    config = BodyConfig()
    assert config.mode == "physical" and config.collisions == "hand"
    assert config.motor_noise == DEFAULT_MOTOR_NOISE > 0 and config.start_jitter == 0.0
    assert isinstance(BodyConfig(timeout=5).timeout, float)  # ints are stored as floats


def test_render_model_adds_only_non_colliding_taxel_geoms():
    body = Body(BodyConfig(resolution="low", motor_noise=0.0))
    options = ModelOptions(
        actuated=body.joint_names, skin_parts=tuple(body.skin.values()), taxel_visuals=True
    )
    m = build_model(NAO, options)
    visuals = [g for g in range(m.ngeom) if m.geom(g).name.startswith("taxel_")]
    assert len(visuals) == 103
    assert all(m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0 for g in visuals)


@pytest.mark.parametrize("resolution", ["low", "high"])
def test_task_is_an_environment_and_left_hand_mirrors_right(resolution):
    kwargs = {"part": "torso", "resolution": resolution, "mode": "fast", "motor_noise": 0}
    right = make_nao_task(hand="right", **kwargs)  # the mirror is kinematic: fast mode
    left = make_nao_task(hand="left", **kwargs)
    assert isinstance(right, Environment)
    assert (
        right.action_space.names[0] == "RShoulderPitch"
        and left.action_space.names[0] == "LShoulderPitch"
    )
    tr, tl = right.execute(right.action_space.home), left.execute(left.action_space.home)
    assert isinstance(tr, Touch) and isinstance(tl, Touch)
    assert np.allclose(tr.x, right.observation_space.taxels[tr.taxel])
    pr = right.body.skin["torso"].positions[tr.taxel]
    pl = left.body.skin["torso"].positions[tl.taxel]
    assert np.linalg.norm(pr * [1, -1, 1] - pl) < 0.004  # the mirrored touch, up to the pad layout
    assert right.execute(np.zeros(5)) is None
    results = right.execute_batch(np.stack([right.action_space.home, np.zeros(5)]))
    assert results[0].taxel == tr.taxel and results[1] is None


def test_task_observation_spaces_and_test_grids():
    torso = make_nao_task(part="torso", resolution="high")
    assert torso.observation_space.projection == "cylindrical"
    assert (
        len(torso.observation_space.test_taxels) == 25
        and torso.observation_space.test_taxels[0] == 5
    )
    head = make_nao_task(part="head", resolution="high")
    assert (
        head.action_space.motor_dim == 7 and head.observation_space.projection == "cylindrical-arc"
    )
    assert len(set(head.observation_space.test_taxels)) == 25
    low = make_nao_task(part="head", resolution="low")
    assert low.observation_space.test_taxels == tuple(range(24))
    # the original's goal space: the taxel box padded by its extent on each side
    space = make_nao_task(part="torso").observation_space
    extent = space.taxel_high - space.taxel_low
    assert np.allclose(space.high - space.low, 3 * extent)
    graph = make_nao_task(part="torso", metric="graph").observation_space
    assert (
        graph.taxel_error(0, 1)
        >= np.linalg.norm(
            torso.body.skin["torso"].module_centres[0] - torso.body.skin["torso"].module_centres[1]
        )
        - 1e-12
    )


def test_wrist_targets_are_touched_by_the_other_hand():
    task = make_nao_task(hand="right", part="l_wrist", motor_noise=0)
    touch = task.execute(task.action_space.home)
    assert touch is not None and 0 <= touch.taxel < 27
    with pytest.raises(
        ParameterError,
        match=re.escape(
            "The 'part' parameter of make_nao_task cannot be 'r_wrist' with hand 'right' (a hand "
            "cannot touch its own wrist); use part 'l_wrist' or the other hand."
        ),
    ):
        make_nao_task(hand="right", part="r_wrist")
    with pytest.raises(
        ValueError,
        match=re.escape(
            "The 'projection' parameter of make_nao_task must be one of ['planar', 'cylindrical', "
            "'cylindrical-arc'] (or None) for part 'torso'. Got 'sleeve' instead."
        ),
    ):
        make_nao_task(part="torso", projection="sleeve")
