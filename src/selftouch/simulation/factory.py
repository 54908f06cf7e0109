"""``make_task(spec, rng)``: the one factory from a :class:`~selftouch.simulation.spec.TaskSpec`
to the environment a learner explores.

- the Nao, one part: a :class:`~selftouch.simulation.task.SelfTouchTask` on a fresh MuJoCo body
  (only the limbs the task needs actuated, ``BodyConfig.for_task``);
- the Nao, ``"whole-body"``: a :class:`~selftouch.simulation.whole_body.WholeBodyTask` (both arms
  and the head; the default metric and goal padding, as whole-body experiments always had);
- the toy body: a :class:`~selftouch.simulation.toy.ToyArm` (one band; ``goal_padding`` applies),
  or for ``"whole-body"`` a :class:`~selftouch.simulation.toy_modules.ToyModularBody` (two arms).

``rng`` is the generator of the body's execution noise (unused when ``motor_noise`` is 0). MuJoCo
is imported only to build the Nao, so the toy bodies run without it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from selftouch.simulation.spec import TaskSpec
from selftouch.simulation.toy import ToyArm, ToyArmConfig
from selftouch.simulation.toy_modules import ToyModularBody
from selftouch.validation import ParameterError

__all__ = ["make_task"]


def make_task(spec: TaskSpec, rng: np.random.Generator | None = None) -> Any:
    """The environment of ``spec``, its body's noise drawn from ``rng``."""
    if not isinstance(spec, TaskSpec):
        raise ParameterError(
            f"The 'spec' parameter of make_task must be a TaskSpec. Got {spec!r} instead."
        )
    if spec.body == "toy" and spec.whole_body:
        return ToyModularBody(
            hands=("right", "left"),
            resolution=spec.resolution,
            motor_noise=spec.motor_noise,
            rng=rng,
        )
    if spec.body == "toy":
        geometry = ToyArmConfig.for_resolution(spec.resolution, padding=spec.goal_padding)
        return ToyArm(geometry, motor_noise=spec.motor_noise, rng=rng)
    if spec.whole_body:
        from selftouch.simulation.whole_body import WholeBodyTask  # MuJoCo

        return WholeBodyTask.from_spec(spec, rng=rng)
    from selftouch.simulation.task import SelfTouchTask  # MuJoCo

    return SelfTouchTask.from_spec(spec, rng=rng)
