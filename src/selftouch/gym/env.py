"""The self-touch task as a goal-conditioned Gymnasium environment (Gymnasium-Robotics conventions).

An episode is one attempt to touch a target taxel of the target part with the acting hand. ``reset``
draws the target (uniformly, from the generator that ``reset(seed=...)`` owns) and puts the
commanded posture at the home posture; every ``step`` runs one movement of the protocol (from the
task's start posture to a joint target) and counts as one movement on the body.

- ``action="delta"`` (default, as Fetch and MIMo): the action is a ``Box(-1, 1)`` scaled by
  ``max_delta`` (rad) into a change of the commanded posture; an episode is ``max_steps`` movements
  (default 5) from the home posture, never terminated early, truncated after the last (as Fetch is,
  by its time limit; ``gymnasium.make`` also wraps the registered ``TimeLimit`` of 5 steps).
- ``action="absolute"``: the action is the joint target itself, a ``Box`` of the joint limits (rad,
  out-of-range values clipped and named in ``info["clipped"]``); an episode is one movement.

Observation (a ``Dict``): ``observation`` = the commanded posture (rad), optionally the tip position
(``observe_tip``, m, in the target part's link frame: the Nao's pen tip, the iCub's fingertip,
:mod:`selftouch.gym.kinematics`) and the activated-taxel vector of the
target part (``observe_taxels``, 0/1), and last a touch flag (1.0 when the movement touched the
target part with the acting hand, 0.0 after a miss and at reset); ``achieved_goal`` and
``desired_goal`` are the goal vectors of :mod:`selftouch.gym.goal` (a miss has the sentinel there).
``info`` holds ``touched``, ``is_success``, ``taxel`` (-1 after a miss), ``target_taxel``, ``error``
(m, the task's metric; after a miss and at reset :attr:`SelfTouchEnv.miss_error`, larger than any
touch's error), ``clipped`` and ``steps``, on every step and reset.

Deviation from the original system: the paper's learner never saw a reward; the rewards here exist
for reinforcement learning only (see :mod:`selftouch.gym.goal`).
"""

from __future__ import annotations

import difflib
import numbers
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import error as gym_error
from gymnasium import logger, spaces

from selftouch.gym.goal import GOAL_DIM, TIP_BOUND, GoalRule
from selftouch.gym.kinematics import task_tip
from selftouch.gym.options import (
    build_task_spec,
    check_env_options,
    display_available,
    env_robot,
)
from selftouch.gym.registration import DEFAULT_MAX_STEPS
from selftouch.simulation.body import ReachOutcome
from selftouch.simulation.factory import make_task
from selftouch.simulation.spec import TaskSpec
from selftouch.simulation.task import TASK_VERSION, SelfTouchTask
from selftouch.validation import ParameterError

__all__ = ["SelfTouchEnv", "ResetNeeded", "DEFAULT_MAX_STEPS", "DEFAULT_MAX_DELTA"]

#: Largest joint change (rad) per delta step (action 1.0).
DEFAULT_MAX_DELTA = 0.25
_RESET_OPTIONS = ("target",)
# Camera changes that keep the acting arm from hiding the touched taxel in rendered frames.
_VIEWS = {"torso": {"elevation": -37.0}, "head": {"azimuth": 190.0}}


class ResetNeeded(gym_error.ResetNeeded, RuntimeError):
    """``step()`` was called before ``reset()`` or after the episode ended."""


def _float32_inside(low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """float32 bounds within ``[low, high]`` (float64): samples of the Box are never clipped."""
    low32, high32 = low.astype(np.float32), high.astype(np.float32)
    low32 = np.where(low32 < low, np.nextafter(low32, np.float32(np.inf)), low32)
    high32 = np.where(high32 > high, np.nextafter(high32, np.float32(-np.inf)), high32)
    return low32, high32


class SelfTouchEnv(gym.Env[dict[str, np.ndarray], np.ndarray]):
    """Touch a target taxel of the Nao's skin with the pen, or the iCub's with its right hand.

    Args:
        hand: acting hand, ``"right"`` or ``"left"`` (the iCub: ``"right"``).
        part: target skin part (``torso``, ``head``, ``r_wrist``, ``l_wrist``; not the hand's own
            wrist; the iCub: ``torso`` or ``forearm``).
        resolution: skin resolution, ``"low"`` or ``"high"`` (the iCub: its own skin, ``"low"``).
        mode: motion mode, ``"fast"`` or ``"physical"``; ``None``: the task's default.
        targets: ``"all"`` draws target taxels among all taxels, ``"test"`` among the test taxels.
        action: ``"delta"`` (normalised posture changes, default) or ``"absolute"`` (joint targets,
            rad).
        reward_type: ``"sparse"`` (-1/0) or ``"dense"`` (minus the tip's distance, m).
        distance_threshold: sparse success radius in the projection (m); ``None``: half the smallest
            distance between two taxels, i.e. success = the target taxel itself was touched.
        max_steps: movements per episode in delta mode (absolute mode: always 1). Through
            ``gymnasium.make`` pass ``max_episode_steps`` too when it exceeds 5 (the TimeLimit).
        max_delta: joint change (rad) of a delta action of 1.0.
        observe_tip: add the tip position to ``observation``.
        observe_taxels: add the target part's activated-taxel vector to ``observation``.
        render_mode: ``None``, ``"rgb_array"`` (offscreen) or ``"human"`` (a viewer window).
        width: width of ``rgb_array`` pictures (pixels).
        height: height of ``rgb_array`` pictures (pixels).
        legend: draw a colour legend band at the bottom of ``rgb_array`` pictures.
        task: a ready task to wrap (shared, e.g. by a vector env) instead of building one; its
            hand, part, resolution and mode then replace those arguments.
        task_options: further fields of the env's
            :class:`~selftouch.simulation.spec.TaskSpec` (e.g. ``motor_noise``).
        task_spec: the whole task instead of ``hand``, ``part``, ``resolution``, ``mode`` and
            ``task_options`` (one Nao hand and part, or an iCub task). The env's task is
            :attr:`task_spec`.
        robot: ``"nao"`` or ``"icub"`` (the ``icub`` extra: its right hand on ``part``
            ``"torso"``, the chest, or ``"forearm"``, the left forearm; the tip is its fingertip;
            no ``"human"`` rendering); ``None``: the body of ``task_spec`` or ``task``, else the
            Nao.
    """

    metadata = {  # "human" only where a window can open (so check_env passes on a server)
        "render_modes": ["rgb_array", "human"] if display_available() else ["rgb_array"],
        "render_fps": 4,
        "task_version": TASK_VERSION,
    }

    def __init__(
        self,
        *,
        hand: str = "right",
        part: str = "torso",
        resolution: str = "low",
        mode: str | None = None,
        targets: str = "all",
        action: str = "delta",
        reward_type: str = "sparse",
        distance_threshold: float | None = None,
        max_steps: int | None = None,
        max_delta: float = DEFAULT_MAX_DELTA,
        observe_tip: bool = False,
        observe_taxels: bool = False,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        legend: bool = False,
        task: SelfTouchTask | None = None,
        task_options: dict[str, Any] | None = None,
        task_spec: TaskSpec | None = None,
        robot: str | None = None,
    ) -> None:
        init = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        check_env_options(init, self.metadata["render_modes"])
        if task is None:
            task = make_task(build_task_spec(init))  # the iCub: IcubModelsMissing without the extra
        #: the options this env was built from (pickling rebuilds the MuJoCo task from them)
        self._init = {**init, "task": None, "task_options": dict(task_options or {})}
        self._shared_task = init["task"] is not None
        self.task = task
        #: the task of this env (hand, part, resolution, mode, noise, goal space)
        self.task_spec: TaskSpec = task.spec
        #: the body: ``"nao"`` or ``"icub"``
        self.robot = env_robot(init)
        if self.robot != "nao":  # its own task version; no viewer window
            self.metadata = {
                **type(self).metadata,
                "render_modes": ["rgb_array"],
                "task_version": task.version,
            }
        self.render_mode = render_mode
        self.action_mode = action
        self.max_steps = 1 if action == "absolute" else (max_steps or DEFAULT_MAX_STEPS)
        self.max_delta = float(max_delta)
        self.observe_tip = observe_tip
        self.observe_taxels = observe_taxels
        self.width, self.height, self.legend = width, height, legend
        self._build_goals(targets, distance_threshold, reward_type)
        self._build_spaces()
        self._target: int | None = None
        self._ended = False
        self._steps = 0
        self._q = task.action_space.home.copy()
        self._outcome: ReachOutcome | None = None
        self._achieved = np.zeros(GOAL_DIM)
        self._runner: SelfTouchTask = task
        self._scene: Any = None
        self._viewer: Any = None

    def _build_goals(
        self, targets: str, distance_threshold: float | None, reward_type: str
    ) -> None:
        """The target candidates, the goal rule, every taxel's goal and the miss error."""
        task = self.task
        space = task.observation_space
        self._candidates = np.array(
            space.test_taxels if targets == "test" else range(space.n_taxels), dtype=np.int64
        )
        gaps = np.linalg.norm(space.taxels[:, None] - space.taxels[None], axis=-1)
        if distance_threshold is None:
            distance_threshold = 0.5 * float(np.min(gaps[~np.eye(len(gaps), dtype=bool)]))
        self.goal_rule = GoalRule(
            low=space.low,
            high=space.high,
            distance_threshold=float(distance_threshold),
            reward_type=reward_type,  # type: ignore[arg-type]
        )
        self._tip = task_tip(task)
        #: ``(n_taxels, 5)`` the desired goal of every taxel
        self.goals = np.column_stack([space.taxels, self._tip.rest_points])
        graph = space.taxel_distances if space.metric == "graph" else None
        largest = float(np.max(gaps if graph is None else graph))
        #: ``info["error"]`` (m) after a miss and at reset: the goal-space diagonal, or the part's
        #: largest taxel-to-taxel error in the task's metric if larger (never below a touch's error).
        self.miss_error = max(float(np.linalg.norm(space.high - space.low)), largest)

    def _build_spaces(self) -> None:
        """The action space (absolute joint targets or normalised deltas) and the observation space."""
        space = self.task.observation_space
        joints = self.task.action_space
        if self.action_mode == "absolute":
            self.action_space = spaces.Box(
                *_float32_inside(joints.low, joints.high), dtype=np.float32
            )
        else:
            self.action_space = spaces.Box(-1.0, 1.0, (joints.motor_dim,), dtype=np.float32)
        low = [joints.low]
        high = [joints.high]
        if self.observe_tip:
            low.append(np.full(3, -TIP_BOUND))
            high.append(np.full(3, TIP_BOUND))
        if self.observe_taxels:
            low.append(np.zeros(space.n_taxels))
            high.append(np.ones(space.n_taxels))
        low.append(np.zeros(1))
        high.append(np.ones(1))
        goal_box = spaces.Box(self.goal_rule.goal_low, self.goal_rule.goal_high, dtype=np.float64)
        self.observation_space = spaces.Dict(  # type: ignore[assignment]
            {
                "observation": spaces.Box(
                    np.concatenate(low), np.concatenate(high), dtype=np.float64
                ),
                "achieved_goal": goal_box,
                "desired_goal": goal_box,
            }
        )

    # ------------------------------------------------------------------ pickling
    _EPISODE = ("_target", "_ended", "_steps", "_q", "_outcome", "_achieved")

    def __getstate__(self) -> dict[str, Any]:
        """The options and the episode state (the MuJoCo task is rebuilt, not pickled)."""
        if self._shared_task:
            raise TypeError(
                "A SelfTouchEnv built around a shared 'task' cannot be pickled or copied; build "
                "it from its options (hand, part, resolution, mode, task_options) instead."
            )
        return {
            "init": self._init,
            "episode": {name: getattr(self, name) for name in self._EPISODE},
            "np_random": self._np_random,
            "np_random_seed": getattr(self, "_np_random_seed", None),
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Rebuild the env from its options, then restore the episode and the generator."""
        self.__init__(**state["init"])  # type: ignore[misc]
        self._np_random = state["np_random"]
        self._np_random_seed = state["np_random_seed"]
        for name, value in state["episode"].items():
            setattr(self, name, value)
        if self._np_random is not None:  # a noisy task draws from the env's generator
            with_rng = getattr(self.task, "with_rng", None)
            self._runner = with_rng(self._np_random) if with_rng is not None else self.task

    @property
    def posture(self) -> np.ndarray:
        """The commanded posture of the last movement (the home posture after ``reset``)."""
        return self._q.copy()

    # ------------------------------------------------------------------ goal-env API
    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """Rewards of ``(..., 5)`` achieved and desired goals (``info`` unused): as ``step`` returns."""
        reward = self.goal_rule.reward(achieved_goal, desired_goal)
        return float(reward) if reward.ndim == 0 else reward

    def compute_terminated(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """Whether the episode ends: always after the movement (absolute), never (delta)."""
        shape = np.shape(achieved_goal)[:-1]
        done = self.action_mode == "absolute"
        return done if shape == () else np.full(shape, done)

    def compute_truncated(self, achieved_goal: Any, desired_goal: Any, info: Any) -> Any:
        """Whether the episode is cut: after ``max_steps`` movements in delta mode."""
        if self.action_mode == "absolute":
            shape = np.shape(achieved_goal)[:-1]
            return False if shape == () else np.zeros(shape, dtype=bool)
        if isinstance(info, dict):
            return bool(info["steps"] >= self.max_steps)
        return np.array([i["steps"] >= self.max_steps for i in np.ravel(info)], dtype=bool)

    # ------------------------------------------------------------------ episode
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Draw a target taxel (``options={"target": i}`` picks one) and return to the home posture."""
        super().reset(seed=seed)
        target = self._target_from(options)
        self._target = int(self.np_random.choice(self._candidates)) if target is None else target
        with_rng = getattr(self.task, "with_rng", None)  # a noisy task draws from np_random
        self._runner = with_rng(self.np_random) if with_rng is not None else self.task
        self._q = self.task.action_space.home.copy()
        self._steps = 0
        self._ended = False
        self._outcome = None
        tip = self._tip.position(self.task.body_posture(self._q))
        self._achieved = np.concatenate([self.goal_rule.miss_uv, tip])
        info = self._info(touched=False, taxel=-1, clipped=())
        if self.render_mode == "human":
            self._render_human()
        return self._observation(), info

    def _target_from(self, options: dict[str, Any] | None) -> int | None:
        if options is None:
            return None
        if not isinstance(options, dict):
            raise TypeError(
                f"The 'options' of SelfTouchEnv.reset must be a dict or None. "
                f"Got {type(options).__name__} instead."
            )
        for key in options:
            if key not in _RESET_OPTIONS:
                close = difflib.get_close_matches(str(key), _RESET_OPTIONS, n=1)
                hint = f" Did you mean {close[0]!r}?" if close else ""
                raise ParameterError(
                    f"Unknown option {key!r} of SelfTouchEnv.reset.{hint} "
                    f"Allowed: {list(_RESET_OPTIONS)}."
                )
        if "target" not in options:
            return None
        target = options["target"]
        n = self.task.observation_space.n_taxels
        if (
            isinstance(target, bool | np.bool_)
            or not isinstance(target, numbers.Integral)
            or not 0 <= int(target) < n
        ):
            raise ParameterError(
                f"The 'target' option of SelfTouchEnv.reset must be an int in the range "
                f"[0, {n - 1}] (a taxel of {self.task.part!r}). Got {target!r} instead."
            )
        return int(target)

    def _check_action(self, action: Any) -> np.ndarray:
        array = np.asarray(action)
        if array.dtype.kind not in "iuf":
            raise TypeError(
                f"An action of SelfTouchEnv must be an array of real numbers (int or float); "
                f"got dtype {array.dtype} ({type(action).__name__})."
            )
        shape = self.action_space.shape
        if array.shape != shape:
            raise ValueError(
                f"An action of SelfTouchEnv must have shape {shape} for joints "
                f"{list(self.task.action_space.names)}; got shape {array.shape}."
            )
        array = array.astype(np.float64)
        if not np.all(np.isfinite(array)):
            bad = [self.task.action_space.names[i] for i in np.flatnonzero(~np.isfinite(array))]
            raise ValueError(f"An action of SelfTouchEnv must be finite; got NaN/inf for {bad}.")
        return array

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Run one movement (to ``action``, or to the posture moved by it) and observe it."""
        if self._target is None:
            raise ResetNeeded("step() called before reset().")
        if self._ended:
            raise ResetNeeded(
                "step() called after the episode ended (terminated or truncated); "
                "call reset() first."
            )
        array = self._check_action(action)
        joints = self.task.action_space
        if self.action_mode == "absolute":
            q, clipped = joints.clip(array)
        else:
            bounded = np.clip(array, -1.0, 1.0)
            clipped = tuple(joints.names[i] for i in np.flatnonzero(bounded != array))
            q = np.clip(self._q + self.max_delta * bounded, joints.low, joints.high)
        outcome = self._runner.reach(q)
        touch = self.task.touch_of(outcome)
        self._q = q
        self._steps += 1
        self._outcome = outcome
        uv = self.goal_rule.miss_uv if touch is None else touch.x
        self._achieved = np.concatenate([uv, self._tip.position(outcome.final_q)])
        info = self._info(
            touched=touch is not None, taxel=-1 if touch is None else touch.taxel, clipped=clipped
        )
        achieved, desired = self._achieved, self.goals[self._target]
        reward = float(self.compute_reward(achieved, desired, info))
        terminated = bool(self.compute_terminated(achieved, desired, info))
        truncated = bool(self.compute_truncated(achieved, desired, info))
        self._ended = terminated or truncated
        if self.render_mode == "human":
            self._render_human()
        return self._observation(), reward, terminated, truncated, info

    def _info(self, *, touched: bool, taxel: int, clipped: tuple[str, ...]) -> dict[str, Any]:
        assert self._target is not None
        space = self.task.observation_space
        error = space.taxel_error(self._target, taxel) if touched else self.miss_error
        success = bool(self.goal_rule.success(self._achieved, self.goals[self._target]))
        return {
            "target_taxel": self._target,
            "taxel": taxel,
            "touched": touched,
            "is_success": success,
            "error": error,
            "clipped": clipped,
            "steps": self._steps,
        }

    def _observation(self) -> dict[str, np.ndarray]:
        assert self._target is not None
        parts = [self._q]
        if self.observe_tip:
            parts.append(self._achieved[2:])
        if self.observe_taxels:
            active = np.zeros(self.task.observation_space.n_taxels)
            if self._outcome is not None:
                active[list(self._outcome.activated.get(self.task.part, ()))] = 1.0
            parts.append(active)
        touched = float(self.goal_rule.touched(self._achieved))
        parts.append(np.array([touched]))
        return {
            "observation": np.concatenate(parts),
            "achieved_goal": self._achieved.copy(),
            "desired_goal": self.goals[self._target].copy(),
        }

    @property
    def last_outcome(self) -> ReachOutcome | None:
        """The full outcome of the last movement (``None`` before the first step of an episode)."""
        return self._outcome

    # ------------------------------------------------------------------ rendering
    def _posed_scene(self) -> Any:
        if self._scene is None and self.robot == "icub":
            from selftouch.gym.icub_scene import IcubScene

            self._scene = IcubScene(self.task.body, part=self.task.part)  # type: ignore[arg-type]
        if self._scene is None:
            from selftouch.gym.scene import SkinScene

            high = self.task.body.config.resolution == "high"  # 2.2-mm pads: marks must show
            self._scene = SkinScene(  # around the 10-mm pen tip resting on them
                self.task.body,
                part=self.task.part,
                highlight_scale=4.0 if high else 1.8,
                pen_alpha=0.15,
                zoom=0.7,
                view=_VIEWS.get(self.task.part),
            )
        goal = None if self._target is None else (self.task.part, self._target)
        if self._outcome is None:
            self._scene.pose(self.task.body_posture(self._q), goal=goal)
        else:
            self._scene.pose_outcome(self._outcome, goal=goal)
        return self._scene

    def render(self) -> np.ndarray | None:
        """``rgb_array``: a ``(height, width, 3)`` uint8 picture of the last movement's end."""
        if self.render_mode is None:
            logger.warn(
                "render() called on SelfTouchEnv without a render_mode; pass "
                "render_mode='rgb_array' (or 'human') to the constructor or gymnasium.make."
            )
            return None
        if self.render_mode == "human":
            self._render_human()
            return None
        return self._posed_scene().render(width=self.width, height=self.height, legend=self.legend)

    def _render_human(self) -> None:
        scene = self._posed_scene()
        if self._viewer is None:
            self._viewer = scene.launch_viewer()
        self._viewer.sync()

    def close(self) -> None:
        """Close the viewer and the renderer."""
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        if self._scene is not None:
            self._scene.close()
            self._scene = None
