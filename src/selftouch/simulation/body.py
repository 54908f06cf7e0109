"""The simulated body: one movement (``reach``) in MuJoCo, in two motion modes, with motor noise.

- ``physical`` (the original protocol, the default): reset to the start posture (q = 0), position
  servos drive the joints to the target, the hand link is polled every 0.1 s until it moves less
  than 5 mm per poll (timeout 5 s: no observation), then the contacts are read at rest, after a
  further 0.3 s. Physics step 5 ms (implicit integration).
- ``fast``: a kinematic sweep along the straight joint-space path from the start posture to the
  target with collision checks (coarse samples, then bisection to the first contact); the movement
  stops at the first contact and the contacts there are read. A stand-in, not a replica: it agrees
  with ``physical`` on the touched taxel for a minority of movements.

Where the physical mode differs from the original (Gazebo 9 + ROS):

- Timeouts and rest wait: 5 s and 0.3 s at both resolutions. The original waited up to 10 s and
  rested 5 s on high-res skin, to cover Gazebo's contact-report latency; MuJoCo reports contacts
  at once. The settle poll, the 5-mm criterion and the 0.3-s rest are the original's, unchanged;
  the hand is still moving during the rest (the criterion watches the hand link's origin, on the
  wrist axis, while the slow wrist servo still turns the pen), so the reading time matters.
- Gains: the original PID's proportional and derivative gains as position servos; no integral
  terms; every joint gets a rotor inertia of 0.01 kg m^2 and at least critical damping
  (``kv >= 2 sqrt(kp * armature)``), for a stiff servo that is stable at a 5-ms step.
- Collisions (``BodyConfig.collisions``): ``"hand"`` is the original's rule (only the hand's links
  collide with other body parts, ``simulation.model``); ``"all"`` also lets the upper arm and
  forearm collide.
- Motor noise: Gazebo's servo and contact simulation did not repeat exactly; MuJoCo does, so the
  body adds its own seeded execution noise (``BodyConfig.motor_noise``, rad, default
  ``robot.nao.DEFAULT_MOTOR_NOISE``): per movement, one Gaussian draw for every actuated joint is
  added to the commanded target (then clipped to the limits), and optionally one for the start
  posture (``start_jitter``). The draws come from the generator passed to :meth:`Body.reach`, in a
  fixed order (target, then start), so a movement is a pure function of (command, generator
  state). With both at 0 the body is deterministic and the generator is not used.

The physical outcome is sensitive to the last bit: a 1e-12 rad change of the target changes the
touched taxel in about 1 % of movements (contact with friction amplifies it), so two builds of the
same protocol agree to within about 1 %, not exactly, unless they run the same floating-point
operations.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, fields
from typing import Literal

import mujoco
import numpy as np

from selftouch.interface import ActionSpace
from selftouch.robot.description import RobotDescription
from selftouch.robot.nao import DEFAULT_MOTOR_NOISE, NAO
from selftouch.simulation.contacts import ContactReader, Mode, ReachOutcome, SkinContact
from selftouch.simulation.model import Collisions, ModelOptions, build_model
from selftouch.simulation.spec import COLLISIONS, MODES, NOISE, RESOLUTIONS, TaskSpec
from selftouch.skin.layout import Resolution, SkinPart, build_skin_part
from selftouch.validation import (
    Anything,
    Interval,
    Options,
    ParameterError,
    Sequence_,
    param,
    validate_fields,
)

__all__ = [
    "Mode",
    "Collisions",
    "BodyConfig",
    "ReachOutcome",
    "SkinContact",
    "Body",
    "BODY_VERSION",
]

#: Version of the body's behaviour (geometry, contact rule, collision rule, motion modes, noise);
#: saved with results and bumped whenever any of them changes.
BODY_VERSION = "nao-skin-3"

_POSITIVE = Interval(float, 0.0, None, closed="right")
_NON_NEGATIVE = Interval(float, 0.0, None)


@dataclass(frozen=True, kw_only=True)
class BodyConfig:
    """Options of the simulated body (bad values raise ``ParameterError`` naming the field)."""

    resolution: Resolution = param("low", constraint=Options(RESOLUTIONS), doc="Skin resolution.")
    """Skin resolution: ``"low"`` (one sensor per module) or ``"high"`` (10 per module)."""
    skin_parts: tuple[str, ...] = param(
        NAO.part_names, constraint=Sequence_(Anything(str)), doc="Parts whose skin senses."
    )
    """Which parts' skin senses; every casing is collision geometry regardless."""
    actuated: tuple[str, ...] = param(
        ("right", "head"),
        constraint=Sequence_(Options(tuple(NAO.limbs)), min_len=1),
        doc="Limbs that move.",
    )
    """Which limbs move (the robot's limb names); the rest is rigid at 0."""
    mode: Mode = param("physical", constraint=Options(MODES), doc="Motion mode.")
    """Default motion mode: ``"physical"`` (the original protocol) or ``"fast"`` (kinematic)."""
    collisions: Collisions = param(
        "hand", constraint=Options(COLLISIONS), doc="Which geoms collide."
    )
    """``"hand"`` (the original's rule: only the hands collide with other body parts) or ``"all"``
    (the upper arms and forearms too)."""
    motor_noise: float = param(
        DEFAULT_MOTOR_NOISE, constraint=NOISE, doc="Std (rad) of the execution noise."
    )
    """Std (rad) of the Gaussian noise added to every actuated joint's target, per movement."""
    start_jitter: float = param(0.0, constraint=NOISE, doc="Std (rad) of the start-posture noise.")
    """Std (rad) of the Gaussian noise added to every actuated joint's start posture."""
    timestep: float = param(0.005, constraint=_POSITIVE, doc="Physics step (s).")
    """Physics step in s (physical mode)."""
    settle_speed: float = param(0.005, constraint=_POSITIVE, doc="Rest threshold (m per poll).")
    """The hand counts as at rest below this displacement (m) per poll."""
    poll_interval: float = param(0.1, constraint=_POSITIVE, doc="Time between polls (s).")
    """Time between polls of the hand (s)."""
    timeout: float = param(5.0, constraint=_POSITIVE, doc="Movement timeout (s).")
    """A movement not at rest after this long (s) gives no observation."""
    rest_wait: float = param(0.3, constraint=_NON_NEGATIVE, doc="Wait at rest (s).")
    """Time waited at rest before reading the contacts (s)."""
    servo_timeconst: float = param(
        0.0, constraint=_NON_NEGATIVE, doc="Servo command filter time constant (s)."
    )
    """Time constant (s) of a first-order filter on the servo commands (0: the target is
    commanded at once, as the original did)."""
    sweep_step: float = param(0.04, constraint=_POSITIVE, doc="Fast sweep sample step (rad).")
    """Largest joint change (rad) between two collision checks of the fast sweep."""
    bisection_steps: int = param(
        7, constraint=Interval(int, 0, None), doc="Fast sweep bisection iterations."
    )
    """Bisection iterations locating the first contact on the fast sweep."""

    def __post_init__(self) -> None:
        validate_fields(self)
        for f in fields(self):
            constraint = f.metadata["constraint"]
            if isinstance(constraint, Interval) and constraint.kind is float:
                object.__setattr__(self, f.name, float(getattr(self, f.name)))

    @classmethod
    def for_task(cls, spec: TaskSpec) -> BodyConfig:
        """The Nao body of a task: its skin, movement and noise, only the limbs it needs actuated."""
        if spec.whole_body:
            limbs: tuple[str, ...] = ("right", "left", "head")
        elif spec.part == "head":
            limbs = (spec.hand, "head")
        elif spec.part.endswith("_wrist"):  # the other arm holds its wrist out
            limbs = ("right", "left")
        else:
            limbs = (spec.hand,)
        return cls(
            resolution=spec.resolution,
            actuated=limbs,
            mode=spec.mode,
            collisions=spec.collisions,
            motor_noise=spec.motor_noise,
            start_jitter=spec.start_jitter,
        )


def check_rng(rng: object, owner: str) -> np.random.Generator | None:
    """``rng`` if it is a ``numpy.random.Generator`` or ``None``; else a ``ParameterError``."""
    if rng is not None and not isinstance(rng, np.random.Generator):
        raise ParameterError(
            f"The 'rng' parameter of {owner} must be a numpy.random.Generator or None. "
            f"Got {rng!r} instead."
        )
    return rng


class Body:
    """The Nao upper body with skin in MuJoCo: ``reach(q, rng=...)`` runs one movement.

    Args:
        config: the body options.
        robot: the robot description (the Nao H25 V4 by default).
    """

    def __init__(self, config: BodyConfig | None = None, *, robot: RobotDescription = NAO) -> None:
        self.config = config or BodyConfig()
        if not isinstance(self.config, BodyConfig):
            raise ParameterError(
                f"The 'config' parameter of Body must be a BodyConfig or None. "
                f"Got {self.config!r} instead."
            )
        self.robot = robot
        joints: list[str] = []
        for limb in self.config.actuated:
            if limb not in robot.limbs:
                raise ParameterError(
                    f"The 'actuated' parameter of BodyConfig must name limbs of robot "
                    f"{robot.name!r}: {list(robot.limbs)}. Got {limb!r} instead."
                )
            joints.extend(robot.limbs[limb])
        self.joint_names: tuple[str, ...] = tuple(j.name for j in robot.joints if j.name in joints)
        for part in self.config.skin_parts:
            robot.skin_part(part)  # raises with the list of available parts
        self.skin: dict[str, SkinPart] = {
            spec.name: build_skin_part(spec, self.config.resolution) for spec in robot.skin
        }
        #: what the MuJoCo model is built from (rendering adds taxel visuals to the same options)
        self.model_options = ModelOptions(
            actuated=self.joint_names,
            skin_parts=tuple(self.skin.values()),
            timestep=self.config.timestep,
            servo_timeconst=self.config.servo_timeconst,
            collisions=self.config.collisions,
        )
        self.model = build_model(robot, self.model_options)
        self.low, self.high = robot.joint_limits(self.joint_names)
        #: every actuated joint of the body (the task's action space is a subset of it)
        self.joint_space = ActionSpace(
            names=self.joint_names, low=self.low, high=self.high, home=np.zeros(len(self.low))
        )
        self._qadr = np.array(
            [self.model.jnt_qposadr[self.model.joint(n).id] for n in self.joint_names], dtype=int
        )
        self.contacts = ContactReader(self.model, robot, self.skin, self.config.skin_parts)
        self._role, self._limb = self.contacts.role, self.contacts.limb
        #: the end-effector bodies whose motion decides when a physical movement has settled
        self._hand_bodies = [self.model.body(link).id for link in robot.arm_groups.values()]
        self._local = threading.local()
        self._n_substeps = max(1, round(self.config.poll_interval / self.config.timestep))

    def _workspace(self) -> mujoco.MjData:
        data = getattr(self._local, "data", None)
        if data is None:
            data = mujoco.MjData(self.model)
            self._local.data = data
        return data

    # ------------------------------------------------------------------ public
    @property
    def n_joints(self) -> int:
        """Number of actuated joints."""
        return len(self.joint_names)

    @property
    def noisy(self) -> bool:
        """Whether movements draw execution noise (and so need a generator)."""
        return self.config.motor_noise > 0 or self.config.start_jitter > 0

    def home(self, part: str) -> np.ndarray:
        """``(n_joints,)`` the home posture for a target part (joints not in it at 0)."""
        from selftouch.robot.nao import HOME_POSTURES

        if part not in HOME_POSTURES:
            raise KeyError(
                f"No home posture for part {part!r}. Available: {', '.join(HOME_POSTURES)}"
            )
        posture = HOME_POSTURES[part]
        return np.array([posture.get(n, 0.0) for n in self.joint_names])

    def validate_target(self, q: object) -> tuple[np.ndarray, tuple[str, ...]]:
        """Check a target posture; return it clipped to the joint limits and the clipped names."""
        return self.joint_space.clip(self.joint_space.validate(q))

    def reach(
        self,
        q: object,
        *,
        mode: Mode | None = None,
        start: np.ndarray | None = None,
        rng: np.random.Generator | None = None,
        trajectory: list[np.ndarray] | None = None,
    ) -> ReachOutcome:
        """Run one movement to the joint target ``q`` (rad, ``(n_joints,)``) and return its outcome.

        ``rng`` supplies the motor noise; it is required when ``motor_noise`` or ``start_jitter``
        is > 0 and unused otherwise. ``trajectory``, if given, receives the ``(n_joints,)``
        postures (rad) the movement passed through, for pictures: in physical mode the start and one
        per physics step (every ``timestep`` s); in fast mode the start, the sweep's free samples
        and the final posture. Recording changes nothing in the movement.
        """
        command, clipped = self.validate_target(q)
        mode = self.config.mode if mode is None else mode
        if mode not in ("fast", "physical"):
            raise ParameterError(
                f"The 'mode' parameter of Body.reach must be one of ['fast', 'physical'] or "
                f"None. Got {mode!r} instead."
            )
        begin = np.zeros(self.n_joints) if start is None else self.validate_target(start)[0]
        target, begin = self._executed(command, begin, check_rng(rng, "Body.reach"))
        data = self._workspace()
        if mode == "fast":
            steps = self._sweep(data, begin, target, trajectory)
            settled = True
        else:
            steps, settled = self._servo(data, begin, target, trajectory)
        return self._outcome(data, mode, steps, clipped, settled, command, target)

    def contacts_at(self, q: object) -> ReachOutcome:
        """The touches of posture ``q`` held still (no movement, no noise): ``mode="static"``."""
        command, clipped = self.validate_target(q)
        data = self._workspace()
        self._set(data, command)
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_collision(self.model, data)
        return self._outcome(data, "static", 0, clipped, True, command, command)

    def taxel_world_positions(self, part: str, q: object | None = None) -> np.ndarray:
        """``(n_taxels, 3)`` world positions (m) of a part's taxels at posture ``q`` (default 0)."""
        pos, rot = self._link_pose(part, q)
        return self.skin[part].positions_in_world(pos, rot)

    def taxel_world_normals(self, part: str, q: object | None = None) -> np.ndarray:
        """``(n_taxels, 3)`` world unit normals of a part's taxels at posture ``q`` (default 0)."""
        _, rot = self._link_pose(part, q)
        return self.skin[part].normals_in_world(rot)

    def link_pose(self, part: str, q: object | None = None) -> tuple[np.ndarray, np.ndarray]:
        """World position ``(3,)`` (m) and rotation ``(3, 3)`` of the link carrying a skin part."""
        pos, rot = self._link_pose(part, q)
        return np.array(pos, dtype=float), np.array(rot, dtype=float)

    def _link_pose(self, part: str, q: object | None) -> tuple[np.ndarray, np.ndarray]:
        """World position ``(3,)`` and rotation ``(3, 3)`` of the link carrying a skin part."""
        data = self._workspace()
        self._set(data, np.zeros(self.n_joints) if q is None else self.validate_target(q)[0])
        mujoco.mj_kinematics(self.model, data)
        body = self.model.body(self.skin[part].link).id
        return data.xpos[body].copy(), data.xmat[body].reshape(3, 3).copy()

    # ------------------------------------------------------------------ motion
    def _executed(
        self, command: np.ndarray, start: np.ndarray, rng: np.random.Generator | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The target and start posture actually executed: with motor noise, clipped."""
        if not self.noisy:
            return command, start
        if rng is None:
            raise ParameterError(
                f"The 'rng' parameter of Body.reach must be a numpy.random.Generator: the body "
                f"has execution noise (motor_noise={self.config.motor_noise} rad, "
                f"start_jitter={self.config.start_jitter} rad). Pass rng=numpy.random."
                f"default_rng(seed), or build the body with motor_noise=0 and start_jitter=0. "
                f"Got None instead."
            )
        n = self.n_joints
        target, begin = command, start
        if self.config.motor_noise > 0:
            target = np.clip(
                command + self.config.motor_noise * rng.standard_normal(n), self.low, self.high
            )
        if self.config.start_jitter > 0:
            begin = np.clip(
                start + self.config.start_jitter * rng.standard_normal(n), self.low, self.high
            )
        return target, begin

    def _set(self, data: mujoco.MjData, q: np.ndarray) -> None:
        data.qpos[:] = 0.0
        data.qpos[self._qadr] = q

    def _colliding(self, data: mujoco.MjData, q: np.ndarray) -> bool:
        data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_collision(self.model, data)
        return data.ncon > 0

    def _sweep(
        self,
        data: mujoco.MjData,
        start: np.ndarray,
        target: np.ndarray,
        trajectory: list[np.ndarray] | None = None,
    ) -> int:
        """Kinematic sweep start -> target; leaves ``data`` at the first contact (or the target)."""
        self._set(data, start)
        delta = target - start
        n = max(1, math.ceil(float(np.max(np.abs(delta))) / self.config.sweep_step))
        checks = 1
        if trajectory is not None:
            trajectory.append(start.copy())
        if self._colliding(data, start):
            return checks
        free = 0.0
        hit = None
        for i in range(1, n + 1):
            s = i / n
            checks += 1
            if self._colliding(data, start + s * delta):
                hit = s
                break
            free = s
            if trajectory is not None:
                trajectory.append(data.qpos[self._qadr].copy())
        if hit is None:
            return checks
        for _ in range(self.config.bisection_steps):
            mid = 0.5 * (free + hit)
            checks += 1
            if self._colliding(data, start + mid * delta):
                hit = mid
            else:
                free = mid
        checks += 1
        self._colliding(data, start + hit * delta)
        if trajectory is not None:
            trajectory.append(data.qpos[self._qadr].copy())
        return checks

    def _servo(
        self,
        data: mujoco.MjData,
        start: np.ndarray,
        target: np.ndarray,
        trajectory: list[np.ndarray] | None = None,
    ) -> tuple[int, bool]:
        """Physical movement with position servos; leaves ``data`` at rest (or at the timeout)."""
        m = self.model
        mujoco.mj_resetData(m, data)
        data.qpos[self._qadr] = start
        if m.na:  # filtered commands start from the start posture
            data.act[:] = start
        data.ctrl[:] = target
        mujoco.mj_forward(m, data)
        if trajectory is not None:
            trajectory.append(data.qpos[self._qadr].copy())
        hands = self._hand_bodies
        last = data.xpos[hands].copy()
        n_polls = max(1, round(self.config.timeout / self.config.poll_interval))
        steps = 0
        settled = False
        for _ in range(n_polls):
            self._advance(data, self._n_substeps, trajectory)
            steps += self._n_substeps
            now = data.xpos[hands]
            if float(np.max(np.linalg.norm(now - last, axis=1))) < self.config.settle_speed:
                settled = True
                break
            last = now.copy()
        if settled and self.config.rest_wait > 0:
            n = max(1, round(self.config.rest_wait / self.config.timestep))
            self._advance(data, n, trajectory)
            steps += n
        mujoco.mj_forward(m, data)
        return steps, settled

    def _advance(self, data: mujoco.MjData, n: int, trajectory: list[np.ndarray] | None) -> None:
        """``n`` physics steps; with a ``trajectory``, one at a time, recording each posture."""
        if trajectory is None:
            mujoco.mj_step(self.model, data, nstep=n)
            return
        for _ in range(n):
            mujoco.mj_step(self.model, data)
            trajectory.append(data.qpos[self._qadr].copy())

    def _outcome(
        self,
        data: mujoco.MjData,
        mode: Literal["fast", "physical", "static"],
        steps: int,
        clipped: tuple[str, ...],
        settled: bool,
        command: np.ndarray,
        target: np.ndarray,
    ) -> ReachOutcome:
        final_q = data.qpos[self._qadr].copy()
        if settled:
            read = self.contacts.read(data)
            activated, touches, deepest = read.activated, read.touches, read.deepest
        else:  # an unsettled movement observes nothing
            activated, touches, deepest = {}, {}, None
        return ReachOutcome(
            part=None if deepest is None else deepest[0],
            taxel=None if deepest is None else deepest[1].taxel,
            activated=activated,
            contact_geom=None if deepest is None else deepest[1].geom,
            contact_geom_name=None if deepest is None else deepest[1].geom_name,
            contacts=int(data.ncon),
            final_q=final_q,
            commanded_q=command.copy(),
            target_q=target.copy(),
            steps=steps,
            clipped=clipped,
            settled=settled,
            mode=mode,
            touches=touches,
        )
