"""The iCub self-touch tasks: the interface contract, determinism, settling, the home touch."""

import re

import numpy as np
import pytest

from selftouch.interface import ActionSpace, Environment, ObservationSpace, Touch
from selftouch.robot.icub import ARM_JOINTS, HOME_TARGET, icub_models_version
from selftouch.simulation import make_nao_task
from selftouch.simulation.icub_model import SERVO_GAINS, servo_gains
from selftouch.simulation.icub_reachability import icub_taxel_classes, load_icub_table
from selftouch.simulation.icub_task import (
    IcubBodyConfig,
    IcubSelfTouchTask,
    icub_observation_space,
    make_icub_task,
)
from selftouch.validation import ParameterError


def check_environment_contract(env: Environment, rng: np.random.Generator) -> None:
    """What every body task promises the learner (``selftouch.interface``)."""
    assert isinstance(env, Environment)
    space, obs = env.action_space, env.observation_space
    assert isinstance(space, ActionSpace) and isinstance(obs, ObservationSpace)
    assert space.contains(space.home) and obs.obs_dim == 2
    assert len(set(obs.test_taxels)) == len(obs.test_taxels) > 0
    assert np.all(obs.low <= obs.taxel_low) and np.all(obs.taxel_high <= obs.high)
    qs = np.vstack([space.home, rng.uniform(space.low, space.high, (5, space.motor_dim))])
    one_by_one = [env.execute(q) for q in qs]
    assert isinstance(one_by_one[0], Touch)  # the home posture touches the part
    for touch in one_by_one:
        assert touch is None or (
            isinstance(touch, Touch)
            and 0 <= touch.taxel < obs.n_taxels
            and np.array_equal(touch.x, obs.taxels[touch.taxel])
        )
    batch = env.execute_batch(qs)
    assert len(batch) == len(qs)
    assert [None if t is None else t.taxel for t in batch] == [
        None if t is None else t.taxel for t in one_by_one
    ]  # a noiseless task: a pure function of the command
    with pytest.raises(ValueError, match="must have shape"):
        env.execute(np.zeros(space.motor_dim + 1))
    with pytest.raises(ValueError, match="qs must have shape"):
        env.execute_batch(np.zeros((2, space.motor_dim + 1)))


@pytest.fixture(scope="module")
def tasks():
    return {part: make_icub_task(part=part, mode="fast", motor_noise=0.0) for part in PARTS}


PARTS = ("torso", "forearm")


@pytest.mark.parametrize("part", PARTS)
@pytest.mark.parametrize("mode", ["fast", "physical"])
def test_the_icub_task_keeps_the_interface_contract(tasks, part, mode):
    task = tasks[part]
    task.mode = mode
    try:
        check_environment_contract(task, np.random.default_rng(3))
    finally:
        task.mode = "fast"


def test_the_contract_check_holds_for_the_nao_too():
    check_environment_contract(
        make_nao_task(part="torso", mode="fast", motor_noise=0.0), np.random.default_rng(3)
    )


def test_spaces_version_and_home(tasks):
    torso, forearm = tasks["torso"], tasks["forearm"]
    for task in (torso, forearm):
        assert task.action_space.names == ARM_JOINTS["right"]
        assert task.version.startswith("icub:iCubGazeboV2_5@icub-models-")
        assert icub_models_version() in task.version
    assert torso.observation_space.n_taxels == 430 and forearm.observation_space.n_taxels == 240
    assert len(torso.observation_space.test_taxels) == 25
    assert len(forearm.observation_space.test_taxels) == 24
    assert torso.observation_space.projection == "icub-planar"
    assert forearm.observation_space.projection == "icub-sleeve"
    # the forearm task holds the left arm at its home posture, the torso task at q = 0 (clipped)
    left = [forearm.body.joint_names.index(n) for n in ARM_JOINTS["left"]]
    assert np.allclose(forearm._start[left], forearm.body.home("forearm")[left])
    assert np.allclose(torso._start, np.clip(0.0, torso.body.low, torso.body.high))
    graph = icub_observation_space("torso", metric="graph")
    assert graph.taxel_error(0, 1) >= np.linalg.norm(graph.taxels[0] - graph.taxels[1]) * 0.5


@pytest.mark.parametrize("part", PARTS)
def test_the_home_posture_touches_the_part_in_both_modes(tasks, part):
    task = tasks[part]
    home = task.action_space.home
    static = task.touch_of(task.body.contacts_at(task.body_posture(home)))
    assert static is not None and static.taxel == HOME_TARGET[task.part]
    view = task.with_rng(np.random.default_rng(0))
    view.mode = "physical"
    outcome = view.reach(home)
    assert outcome.settled and view.touch_of(outcome) is not None
    assert outcome.contact_geom == "hand"


def test_noisy_movements_are_a_pure_function_of_the_seed():
    task = make_icub_task(part="torso")  # physical, motor noise 0.01 rad
    space = task.action_space
    qs = np.clip(
        space.home + np.random.default_rng(5).uniform(-0.3, 0.3, (6, space.motor_dim)),
        space.low,
        space.high,
    )

    def outcomes(seed: int) -> list:
        view = task.with_rng(np.random.default_rng(seed))
        return [None if t is None else t.taxel for t in view.execute_batch(qs)]

    first = outcomes(1)
    assert outcomes(1) == first
    targets = [task.with_rng(np.random.default_rng(s)).reach(qs[0]).target_q for s in (1, 2)]
    assert not np.allclose(targets[0], targets[1])  # the noise comes from the generator
    assert np.all(np.abs(targets[0] - task.body_posture(qs[0])) < 0.06)
    with pytest.raises(ParameterError, match="'rng' parameter of IcubSelfTouchTask"):
        task.execute(space.home)


def test_physical_movements_settle_and_hold_their_targets(tasks):
    task = tasks["torso"]
    index = task._joints.body_index
    rng = np.random.default_rng(11)
    free = 0
    for _ in range(8):
        q = rng.uniform(task.action_space.low, task.action_space.high)
        outcome = task.body.reach(task.body_posture(q), mode="physical", start=task._start)
        assert outcome.settled and outcome.steps * task.body.config.timestep < 1.5
        if outcome.contacts == 0:
            free += 1
            assert np.max(np.abs(outcome.final_q[index] - outcome.target_q[index])) < 0.01
    assert free >= 3


def test_servo_gains_cover_every_actuated_joint(tasks):
    body = tasks["torso"].body
    m = body.model
    for a, name in enumerate(body.joint_names):
        kp, kv = servo_gains(name)
        assert m.actuator_gainprm[a, 0] == kp and -m.actuator_biasprm[a, 2] == kv
    assert all(kv > 0 for _, kv in SERVO_GAINS.values())


def test_the_shipped_reachability_table_matches_the_tasks(tasks):
    table = load_icub_table()
    for part, task in tasks.items():
        classes = icub_taxel_classes(part, task.version)
        assert classes is not None and len(classes) == task.observation_space.n_taxels
        assert classes[HOME_TARGET[task.part]] == "other-link-rest"  # the home touch is at rest
        assert set(classes) <= {"other-link-rest", "movement", "never"}
    assert icub_taxel_classes("torso", "another-version") is None
    assert "movement_search" in table["method"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"part": "head"}, "The 'part' parameter of make_icub_task must be one of ['torso', 'fo"),
        ({"mode": "slow"}, "'mode' parameter of make_icub_task must be one of ['fast', 'phys"),
        ({"motor_noise": -1.0}, "'motor_noise' parameter of make_icub_task must be a float"),
        ({"rng": 7}, "'rng' parameter of make_icub_task must be a numpy.random.Generator or"),
        ({"model": "iCubNowhere"}, "The 'model' parameter must be one of ['"),
    ],
)
def test_bad_arguments_are_named(kwargs, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        make_icub_task(**kwargs)


def test_the_body_and_task_refuse_bad_values(tasks):
    with pytest.raises(ParameterError, match="'resolution' parameter"):
        IcubBodyConfig(resolution="low")
    with pytest.raises(ParameterError, match="'body' parameter of IcubSelfTouchTask"):
        IcubSelfTouchTask(object())  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="'part' parameter of IcubSelfTouchTask"):
        IcubSelfTouchTask(tasks["torso"].body, part="l_forearm")  # type: ignore[arg-type]


def test_the_picture_shows_the_touched_taxel(tasks, tmp_path):
    from PIL import Image

    from selftouch.palette import RGBA
    from selftouch.simulation.icub_render import render_icub_outcome

    task = tasks["torso"]
    outcome = task.body.contacts_at(task.body_posture(task.action_space.home))
    path = render_icub_outcome(task.body, outcome, tmp_path / "x.png", width=400, height=320)
    image = np.asarray(Image.open(path).convert("RGB"), dtype=float)
    assert image.shape == (320, 400, 3)
    green = np.asarray(RGBA["touched"][:3]) * 255
    picture = image[: int(0.6 * 320)]  # above the legend's swatches and the caption
    assert np.sum(np.linalg.norm(picture - green, axis=-1) < 60) > 3  # the touched taxel
