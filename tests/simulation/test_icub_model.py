"""The iCub body and its MuJoCo model against MuJoCo's own import of the same URDF."""

import mujoco
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from selftouch.robot import icub as icub_module
from selftouch.robot.icub import (
    ARM_JOINTS,
    HOME_POSTURES,
    HOME_TARGET,
    NECK_JOINTS,
    TORSO_JOINTS,
    IcubConfig,
    IcubModelsMissing,
    load_icub,
)
from selftouch.robot.icub_skin import ICUB_PARTS, icub_skin_part
from selftouch.validation import ParameterError


def test_missing_extra_names_it_in_one_line(no_icub_models):
    with pytest.raises(IcubModelsMissing) as error:
        icub_module.urdf_path("iCubGazeboV2_5")
    assert 'pip install "selftouch[icub]"' in str(error.value)
    assert "\n" not in str(error.value)
    assert isinstance(error.value, ImportError)


@pytest.fixture(scope="module")
def icub():
    from selftouch.simulation.icub_model import build_icub_model

    body = load_icub(IcubConfig(torso=True))
    return body, build_icub_model(body)


@pytest.fixture(scope="module")
def reference(icub):
    """MuJoCo's own URDF import of the same file (meshes from the package, static bodies kept)."""
    body, _ = icub
    spec = mujoco.MjSpec.from_file(str(body.urdf_file))
    spec.meshdir = str(body.urdf_file.parents[2] / "meshes" / "simmechanics")
    spec.strippath = True
    spec.compiler.fusestatic = False
    return spec.compile()


def test_unknown_model_is_refused(icub):
    with pytest.raises(ParameterError, match=r"^The 'model' parameter must be one of \["):
        icub_module.urdf_path("iCubOnTheMoon")


def test_joints_and_limits_are_the_urdf_ones(icub, reference):
    body, model = icub
    assert body.actuated == TORSO_JOINTS + ARM_JOINTS["right"] + ARM_JOINTS["left"] + NECK_JOINTS
    assert model.nu == len(body.actuated) == 20 and model.njnt == 20
    for name in body.actuated:
        assert np.allclose(model.joint(name).range, reference.joint(name).range, atol=1e-12)
    assert "r_upper_leg" not in body.links and "l_hand" in body.links
    assert not any("_skin_" in link for link in body.links)


def test_forward_kinematics_equals_mujoco_urdf_import(icub, reference):
    body, model = icub
    data, ref = mujoco.MjData(model), mujoco.MjData(reference)
    rng = np.random.default_rng(7)
    root = model.body("root_link").id
    for _ in range(10):
        for name in body.actuated:
            low, high = model.joint(name).range
            q = rng.uniform(low, high)
            data.qpos[model.joint(name).qposadr[0]] = q
            ref.qpos[reference.joint(name).qposadr[0]] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_kinematics(reference, ref)
        r0, p0 = data.xmat[root].reshape(3, 3), data.xpos[root]
        for link in body.links:
            i, j = model.body(link).id, reference.body(link).id
            assert np.abs((data.xpos[i] - p0) @ r0 - ref.xpos[j]).max() < 1e-9
            assert (
                np.abs(r0.T @ data.xmat[i].reshape(3, 3) - ref.xmat[j].reshape(3, 3)).max() < 1e-9
            )
        for part in ICUB_PARTS:  # the taxels ride on the URDF's link frames
            skin = icub_skin_part(part).skin
            j = reference.body(skin.link).id
            expected = skin.positions @ ref.xmat[j].reshape(3, 3).T + ref.xpos[j]
            casing = model.body(f"{part}_casing").id
            got = skin.positions @ data.xmat[casing].reshape(3, 3).T + data.xpos[casing]
            assert np.abs((got - p0) @ r0 - expected).max() < 1e-9


def test_the_robot_faces_the_world_x(icub):
    _, model = icub
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    chest = icub_skin_part("torso")
    c = model.body("chest").id
    normals = chest.skin.normals @ data.xmat[c].reshape(3, 3).T
    assert normals.mean(axis=0)[0] > 0.8  # the chest skin faces +x
    assert data.xpos[model.body("l_hand").id][1] > 0.05  # the left hand is on the +y side


def _hull(model, data, geom):
    mesh = model.geom_dataid[geom]
    start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    v = model.mesh_vert[start : start + count]
    return ConvexHull(v @ data.geom_xmat[geom].reshape(3, 3).T + data.geom_xpos[geom])


def test_skin_is_the_outer_surface(icub):
    """Every taxel lies outside the backing of its link and outside every colliding hull nearby."""
    body, model = icub
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    colliding = [
        g
        for g in range(model.ngeom)
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
        and (model.geom_contype[g] or model.geom_conaffinity[g])
        and not model.geom(g).name.startswith("skin_")
    ]
    for part in ICUB_PARTS:
        skin = icub_skin_part(part).skin
        link = model.body(skin.link).id
        world = skin.positions @ data.xmat[link].reshape(3, 3).T + data.xpos[link]
        group = body.group(skin.link)
        for g in colliding:
            owner = model.body(model.geom_bodyid[g]).name
            # At q = 0 the arms hang beside the pelvis (root_link), which they never touch.
            if owner == "root_link" and group != "body":
                continue
            if body.group(owner) not in (group, "body"):
                continue
            hull = _hull(model, data, g)
            signed = (world @ hull.equations[:, :3].T + hull.equations[:, 3]).max(axis=1)
            limit = 0.001 if model.geom(g).name == f"{part}_backing" else 0.0
            assert signed.min() > limit, (part, model.geom(g).name)


@pytest.mark.parametrize("part", sorted(HOME_POSTURES))
def test_home_posture_touches_the_part_with_the_hand_only(icub, part):
    _, model = icub
    data = mujoco.MjData(model)
    for name, q in HOME_POSTURES[part].items():
        data.qpos[model.joint(name).qposadr[0]] = q
    mujoco.mj_fwdPosition(model, data)
    skin = icub_skin_part(part).skin
    target_module = f"skin_{part}_{skin.triangle[HOME_TARGET[part]]:02d}"
    pairs = {
        tuple(sorted((model.geom(c.geom1).name, model.geom(c.geom2).name)))
        for c in data.contact[: data.ncon]
    }
    assert pairs, "no contact at the home posture"
    for a, b in pairs:
        assert "r_hand_mesh_0" in (a, b)
        assert (a if b == "r_hand_mesh_0" else b).startswith(f"skin_{part}_")
    assert any(target_module in p for p in pairs)
    assert all(c.dist > -0.002 for c in data.contact[: data.ncon])  # touching, not pushed in


def test_model_options(icub):
    from selftouch.simulation.icub_model import IcubModelOptions, build_icub_model

    body, _ = icub
    model = build_icub_model(
        load_icub(), IcubModelOptions(skin_parts=("torso",), taxel_visuals=True)
    )
    assert model.nu == 17
    names = {model.geom(g).name for g in range(model.ngeom)}
    assert "taxel_torso_429" in names and "skin_torso_42" in names
    assert not any(n.startswith("skin_r_forearm") for n in names)
    assert model.site("r_tip").id >= 0
    with pytest.raises(ValueError, match="skin_parts"):
        build_icub_model(body, IcubModelOptions(skin_parts=("head",)))


def test_hand_touch_finds_the_home_reach(icub):
    from selftouch.simulation.icub_reach import REACH_TOLERANCE, hand_touch

    body, model = icub
    rng = np.random.default_rng(0)
    touch = hand_touch(
        body, model, "torso", HOME_TARGET["torso"], rng, starts=0, initial=(HOME_POSTURES["torso"],)
    )
    assert touch.reached and touch.error < REACH_TOLERANCE
    assert set(touch.posture) == set(ARM_JOINTS["right"])  # the chest does not move: one arm
    low, high = body.joint_limits(tuple(touch.posture))
    assert np.all(low <= list(touch.posture.values())) and np.all(
        list(touch.posture.values()) <= high
    )
    # A taxel on the other arm moves both arms.
    touch = hand_touch(
        body,
        model,
        "l_forearm",
        HOME_TARGET["l_forearm"],
        rng,
        starts=0,
        initial=(HOME_POSTURES["l_forearm"],),
    )
    assert touch.reached and set(touch.posture) == set(ARM_JOINTS["right"] + ARM_JOINTS["left"])
