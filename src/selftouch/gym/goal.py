"""The goal vectors of :class:`~selftouch.gym.SelfTouchEnv` and the rules on them, vectorised.

A goal (``achieved_goal``, ``desired_goal``) is a 5-vector ``[u, v, x, y, z]`` in m:

- ``u, v``: the 2-D projection of a taxel of the target part, the paper's observation space. In a
  desired goal, the target taxel's; in an achieved goal, the taxel the movement touched, or after a
  *miss* (no taxel of the target part touched) the sentinel :attr:`GoalRule.miss_uv`, 1 m below the
  goal box's lower corner on both axes. No taxel lies there, so a miss can never equal a real goal
  (nor count as reaching one, even against a relabelled desired goal that is itself a miss).
- ``x, y, z``: a pen-tip centre (the iCub: its hand tip, ``gym.kinematics.HandTip``) in the frame
  of the link that carries the target part's skin (the torso for the torso, the head for the head:
  taxels are fixed in that frame whatever the posture).
  In an achieved goal, where the acting hand's pen tip ended the movement; in a desired goal, where
  the tip's centre is when it rests on the target taxel (taxel centre + tip radius x outward normal).

Both rewards are functions of these two vectors only, so :meth:`GoalRule.reward` on stored
transitions equals the reward ``step`` returned, also after hindsight relabelling (HER):

- ``sparse`` (default): 0 when the achieved taxel is within ``distance_threshold`` of the desired one
  in the projection (and the movement touched), else -1. The default threshold, half the smallest
  distance between two taxels of the part, makes success exactly "touched the target taxel".
- ``dense``: minus the 3-D distance (m) between the achieved and the desired pen-tip centres, as in
  Gymnasium-Robotics' Fetch tasks. It is defined after a miss too (the tip is somewhere).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["GOAL_DIM", "UV", "XYZ", "RewardType", "GoalRule", "TIP_BOUND"]

#: Length of a goal vector: ``u, v`` then ``x, y, z``.
GOAL_DIM = 5
#: The projected-taxel coordinates of a goal vector.
UV = slice(0, 2)
#: The pen-tip coordinates of a goal vector.
XYZ = slice(2, 5)
#: Bound (m) of every pen-tip coordinate in the part's link frame (the arm reaches < 0.4 m).
TIP_BOUND = 1.0
#: Offset (m) of the miss sentinel below the goal box's lower corner.
MISS_OFFSET = 1.0

RewardType = Literal["sparse", "dense"]


@dataclass(frozen=True, eq=False)
class GoalRule:
    """Success and reward of goal vectors (see the module docstring).

    Args:
        low: ``(2,)`` lower corner of the goal box (m): every taxel projection lies inside.
        high: ``(2,)`` upper corner of the goal box (m).
        distance_threshold: success radius in the projection (m).
        reward_type: ``"sparse"`` or ``"dense"``.
    """

    low: np.ndarray
    high: np.ndarray
    distance_threshold: float
    reward_type: RewardType = "sparse"

    @property
    def miss_uv(self) -> np.ndarray:
        """``(2,)`` the ``u, v`` of an achieved goal after a miss: outside the goal box."""
        return np.asarray(self.low, dtype=np.float64) - MISS_OFFSET

    @property
    def goal_low(self) -> np.ndarray:
        """``(5,)`` lower bound of the goal Box (the sentinel included)."""
        return np.concatenate([self.miss_uv, np.full(3, -TIP_BOUND)])

    @property
    def goal_high(self) -> np.ndarray:
        """``(5,)`` upper bound of the goal Box."""
        return np.concatenate([np.asarray(self.high, dtype=np.float64), np.full(3, TIP_BOUND)])

    def touched(self, achieved: np.ndarray) -> np.ndarray:
        """``(...,)`` whether each achieved goal ``(..., 5)`` is a touch (not the miss sentinel)."""
        uv = np.asarray(achieved, dtype=np.float64)[..., UV]
        return np.all(uv >= self.low, axis=-1) & np.all(uv <= self.high, axis=-1)

    def success(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """``(...,)`` whether each achieved goal reaches its desired goal (a touch within radius)."""
        a = np.asarray(achieved, dtype=np.float64)
        d = np.asarray(desired, dtype=np.float64)
        near = np.linalg.norm(a[..., UV] - d[..., UV], axis=-1) <= self.distance_threshold
        return near & self.touched(a)

    def reward(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """``(...,)`` float64 rewards of ``(..., 5)`` achieved and desired goals."""
        a = np.asarray(achieved, dtype=np.float64)
        d = np.asarray(desired, dtype=np.float64)
        if a.shape[-1:] != (GOAL_DIM,) or d.shape[-1:] != (GOAL_DIM,):
            raise ValueError(
                f"Goals must have a last axis of length {GOAL_DIM} (u, v, x, y, z); got shapes "
                f"{a.shape} and {d.shape}."
            )
        if self.reward_type == "dense":
            return -np.linalg.norm(a[..., XYZ] - d[..., XYZ], axis=-1)
        return self.success(a, d).astype(np.float64) - 1.0
