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
    address = np.array([model.joint(n).qposadr[0] for n in names])
    data = mujoco.MjData(model)
    hand_geoms = [
        g for g in range(model.ngeom) if model.body(model.geom_bodyid[g]).name == HAND_LINK[side]
    ]
    hand = next(g for g in hand_geoms if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH)
    module = model.geom(module_mesh_name(part, int(skin.triangle[taxel]))).id
    link = model.body(skin.link).id
    top = skin.positions[taxel] + skin.footprint.thickness * skin.normals[taxel]
    prefix = f"skin_{part}_"

    def pose(q: np.ndarray) -> None:
        data.qpos[:] = 0.0
        data.qpos[address] = np.clip(q, low, high)
        mujoco.mj_fwdPosition(model, data)

    def stray() -> float:
        """Penetration of every contact other than the hand on the part's skin (m, plus 2 mm each)."""
        total = 0.0
        for c in data.contact[: data.ncon]:
            a, b = model.geom(c.geom1).name, model.geom(c.geom2).name
            good = (c.geom1 in hand_geoms and b.startswith(prefix)) or (
                c.geom2 in hand_geoms and a.startswith(prefix)
            )
            if not good:
                total += max(0.0, -c.dist) + 0.002
        return total

    def error_of() -> tuple[np.ndarray, float]:
        fromto = np.zeros(6)
        dist = mujoco.mj_geomDistance(model, data, hand, module, 0.5, fromto)
        target = top @ data.xmat[link].reshape(3, 3).T + data.xpos[link]
        return fromto[:3] - target, dist

    def residual(q: np.ndarray) -> np.ndarray:
        pose(q)
        offset, dist = error_of()
        return np.concatenate([offset * 100.0, [(dist + _PENETRATION) * 300.0], [30.0 * stray()]])

    guesses = [np.array([start.get(n, 0.0) for n in names]) for start in initial]
    guesses += [rng.uniform(low, high) for _ in range(starts)]
    best: Touch | None = None
    for guess in guesses:
        solution = least_squares(residual, np.clip(guess, low, high), bounds=(low, high))
        q = np.clip(solution.x, low, high)
        pose(q)
        offset, _ = error_of()
        touches = any(
            module in (c.geom1, c.geom2) and hand in (c.geom1, c.geom2)
            for c in data.contact[: data.ncon]
        )
        error = float(np.linalg.norm(offset))
        reached = bool(touches and stray() == 0.0 and error < REACH_TOLERANCE)
        found = Touch(reached, {n: float(v) for n, v in zip(names, q, strict=True)}, error)
        if best is None or (found.reached, -found.error) > (best.reached, -best.error):
            best = found
        if reached:
            break
    assert best is not None
    return best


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
