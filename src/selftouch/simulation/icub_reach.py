"""Static reachability of the iCub's taxels by a hand: can the hand rest on a taxel, touching nothing else?

For a taxel, :func:`hand_touch` searches a posture (least squares from random starts within the
joint limits) at which the hand's collision hull lies on the taxel: its point nearest the taxel's
module is within :data:`REACH_TOLERANCE` of the taxel's top and 0.5 mm into the module, and every
contact of the model is between that hand and skin modules of the part. The arm of the hand moves;
for a part on the other arm (a forearm, an upper arm) that arm moves too, so the part is brought to
the hand. The other joints stay at 0.

``python -m selftouch.simulation.icub_reach`` prints the table of the test taxels of the chest and
the left forearm for the right hand (docs/icub.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.optimize import least_squares

from selftouch.robot.icub import ARM_JOINTS, HAND_LINK, IcubBody
from selftouch.robot.icub_skin import icub_skin_part
from selftouch.simulation.model import module_mesh_name

__all__ = ["REACH_TOLERANCE", "Touch", "hand_touch"]

#: Largest distance (m) between the hand's nearest point and the taxel's top for a reach.
REACH_TOLERANCE: float = 0.002
_PENETRATION = 0.0005


@dataclass(frozen=True)
class Touch:
    """The outcome of a search: the best posture found and whether it touches as asked.

    Args:
        reached: the hand rests on the taxel and touches nothing but the part's skin.
        posture: joint name -> angle (rad) of the best posture found.
        error: distance (m) between the hand's nearest point and the taxel's top.
    """

    reached: bool
    posture: dict[str, float]
    error: float


def hand_touch(
    body: IcubBody,
    model: mujoco.MjModel,
    part: str,
    taxel: int,
    rng: np.random.Generator,
    *,
    side: str = "right",
    starts: int = 6,
    initial: tuple[dict[str, float], ...] = (),
) -> Touch:
    """Search a posture where the ``side`` hand rests on ``taxel`` of ``part`` (module docstring).

    The search starts from the ``initial`` postures (e.g. those that reached neighbouring taxels),
    then from ``starts`` uniform random postures drawn from ``rng``.
    """
    skin = icub_skin_part(part).skin
    names = ARM_JOINTS[side]
    group = body.group(skin.link)
    other = "left" if side == "right" else "right"
    if group == f"{other[0]}_arm":
        names = names + ARM_JOINTS[other]
    low, high = body.joint_limits(names)
    problem = _HandOnTaxel(model, part, taxel, names, low, high, HAND_LINK[side])
    guesses = [np.array([start.get(n, 0.0) for n in names]) for start in initial]
    guesses += [rng.uniform(low, high) for _ in range(starts)]
    best: Touch | None = None
    for guess in guesses:
        solution = least_squares(problem.residual, np.clip(guess, low, high), bounds=(low, high))
        q = np.clip(solution.x, low, high)
        problem.pose(q)
        offset, _ = problem.error_of()
        touches = any(
            problem.module in (c.geom1, c.geom2) and problem.hand in (c.geom1, c.geom2)
            for c in problem.data.contact[: problem.data.ncon]
        )
        error = float(np.linalg.norm(offset))
        reached = bool(touches and problem.stray() == 0.0 and error < REACH_TOLERANCE)
        found = Touch(reached, {n: float(v) for n, v in zip(names, q, strict=True)}, error)
        if best is None or (found.reached, -found.error) > (best.reached, -best.error):
            best = found
        if reached:
            break
    assert best is not None
    return best


class _HandOnTaxel:
    """The least-squares problem of :func:`hand_touch`: the hand's mesh onto one taxel's top,
    slightly pressed into its module, and no other contact."""

    def __init__(
        self,
        model: mujoco.MjModel,
        part: str,
        taxel: int,
        names: tuple[str, ...],
        low: np.ndarray,
        high: np.ndarray,
        hand_link: str,
    ) -> None:
        skin = icub_skin_part(part).skin
        self.model, self.low, self.high = model, low, high
        self.address = np.array([model.joint(n).qposadr[0] for n in names])
        self.data = mujoco.MjData(model)
        self.hand_geoms = [
            g for g in range(model.ngeom) if model.body(model.geom_bodyid[g]).name == hand_link
        ]
        self.hand = next(
            g for g in self.hand_geoms if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
        )
        self.module = model.geom(module_mesh_name(part, int(skin.triangle[taxel]))).id
        self.link = model.body(skin.link).id
        self.top = skin.positions[taxel] + skin.footprint.thickness * skin.normals[taxel]
        self.prefix = f"skin_{part}_"

    def pose(self, q: np.ndarray) -> None:
        """Set the joints (clipped to their limits; the others at 0) and find the contacts."""
        self.data.qpos[:] = 0.0
        self.data.qpos[self.address] = np.clip(q, self.low, self.high)
        mujoco.mj_fwdPosition(self.model, self.data)

    def stray(self) -> float:
        """Penetration of every contact other than the hand on the part's skin (m, plus 2 mm each)."""
        model, data = self.model, self.data
        total = 0.0
        for c in data.contact[: data.ncon]:
            a, b = model.geom(c.geom1).name, model.geom(c.geom2).name
            good = (c.geom1 in self.hand_geoms and b.startswith(self.prefix)) or (
                c.geom2 in self.hand_geoms and a.startswith(self.prefix)
            )
            if not good:
                total += max(0.0, -c.dist) + 0.002
        return total

    def error_of(self) -> tuple[np.ndarray, float]:
        """The hand's nearest point minus the taxel's top (m), and the hand-module distance."""
        fromto = np.zeros(6)
        dist = mujoco.mj_geomDistance(self.model, self.data, self.hand, self.module, 0.5, fromto)
        target = self.top @ self.data.xmat[self.link].reshape(3, 3).T + self.data.xpos[self.link]
        return fromto[:3] - target, dist

    def residual(self, q: np.ndarray) -> np.ndarray:
        """The weighted residuals at ``q``: offset (cm), pressing depth, stray contacts."""
        self.pose(q)
        offset, dist = self.error_of()
        return np.concatenate(
            [offset * 100.0, [(dist + _PENETRATION) * 300.0], [30.0 * self.stray()]]
        )


def main() -> None:  # pragma: no cover - prints the docs' table
    """Print the reach of the right hand over the test taxels of the chest and the left forearm."""
    from selftouch.robot.icub import HOME_POSTURES, load_icub
    from selftouch.simulation.icub_model import build_icub_model

    body = load_icub()
    model = build_icub_model(body)
    rng = np.random.default_rng(0)
    for part in ("torso", "l_forearm"):
        skin = icub_skin_part(part)
        reached: list[bool] = []
        found = [HOME_POSTURES[part]]
        for taxel in skin.test_taxels:
            # Warm starts: the home posture and the postures that reached earlier taxels.
            touch = hand_touch(body, model, part, taxel, rng, starts=12, initial=tuple(found))
            if touch.reached:
                found.append(touch.posture)
            reached.append(touch.reached)
            print(
                f"{part} {taxel:4d} {'yes' if touch.reached else 'no ':3s} {touch.error * 1000:6.1f} mm"
            )
        print(f"{part}: {sum(reached)}/{len(reached)} test taxels reached", flush=True)


if __name__ == "__main__":  # pragma: no cover
    main()
