"""How the iCub's position servos settle, beside the Nao's, under the same physical-mode protocol.

Usage: nice -n 19 python benchmarks/icub_gains.py [--moves 150] [--seed 0] [--gains tuned placeholder]

For each body (the Nao's right arm on its torso task; the iCub's right arm on its torso task, with
the tuned gains of ``simulation.icub_model.SERVO_GAINS`` and, for comparison, the old placeholder
``kp = 20`` N m/rad on every joint), ``--moves`` physical movements without motor noise from the
task's start posture:

- *free* movements: targets uniform over the joint limits, kept when the movement ends without any
  contact; figures: settle time (s, when the hands move < 5 mm per 0.1-s poll, without the 0.3-s
  rest), overshoot (% of the step, the largest excursion of a joint past its target, over joints
  whose step exceeds 0.1 rad), steady-state error (rad, the largest |final - target| over the
  arm's joints, read at the end of the rest), and the settled fraction within the 5-s timeout;
- *touching* movements: targets uniform within 0.5 rad of the home posture (the hand on the
  part), kept when the hand touches the part; figures: penetration (mm, the deepest contact of any
  geom at the reading), and the settled fraction.

Figures are medians and 95th percentiles (max for penetration). The iCub's gains should settle
about as fast as the Nao's, hold the arm against gravity within the motor noise (0.01 rad), and
touch without sinking more than a few mm.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from selftouch.simulation import make_nao_task
from selftouch.simulation.icub_task import make_icub_task


def placeholder(task: object) -> None:
    """The iCub's old untuned servos: kp = 20 N m/rad, critically damped with the armature only."""
    model = task.body.model  # type: ignore[attr-defined]
    kp, kv = 20.0, 2.0 * np.sqrt(20.0 * 0.01)
    model.actuator_gainprm[:, 0] = kp
    model.actuator_biasprm[:, 1] = -kp
    model.actuator_biasprm[:, 2] = -kv


def measure(task: object, rng: np.random.Generator, moves: int) -> dict[str, float]:
    """Free and touching movement figures of one task (module docstring)."""
    body = task.body  # type: ignore[attr-defined]
    space = task.action_space  # type: ignore[attr-defined]
    index = task._joints.body_index  # type: ignore[attr-defined]
    dt = body.config.timestep
    rest = body.config.rest_wait
    settle, overshoot, error, settled_free = [], [], [], []
    for _ in range(moves):
        q = rng.uniform(space.low, space.high)
        trajectory: list[np.ndarray] = []
        out = body.reach(
            task.body_posture(q),  # type: ignore[attr-defined]
            mode="physical",
            start=task._start,  # type: ignore[attr-defined]
            trajectory=trajectory,
        )
        if out.contacts:
            continue
        settled_free.append(out.settled)
        if not out.settled:
            continue
        path = np.array(trajectory)[:, index]
        start, target = path[0], out.target_q[index]
        step = target - start
        big = np.abs(step) > 0.1
        past = (path - target) * np.sign(step)
        if big.any():
            overshoot.append(float(np.max(past[:, big].max(axis=0) / np.abs(step[big]))) * 100)
        error.append(float(np.max(np.abs(out.final_q[index] - target))))
        settle.append(out.steps * dt - rest)
    depth, settled_touch = [], []
    tries = 0
    while len(depth) < moves and tries < 10 * moves:
        tries += 1
        q = np.clip(space.home + rng.uniform(-0.5, 0.5, space.motor_dim), space.low, space.high)
        out = task.reach(q)  # type: ignore[attr-defined]
        if task.touch_of(out) is None:  # type: ignore[attr-defined]
            if not out.settled:
                settled_touch.append(False)
            continue
        settled_touch.append(True)
        data = body._workspace()
        depth.append(max(0.0, -min(float(c.dist) for c in data.contact[: data.ncon])) * 1000)

    def q(values: list[float], p: float) -> float:
        return float(np.percentile(values, p)) if values else float("nan")

    return {
        "free": len(settled_free),
        "free settled %": 100 * float(np.mean(settled_free)) if settled_free else float("nan"),
        "settle s (median)": q(settle, 50),
        "settle s (p95)": q(settle, 95),
        "overshoot % (median)": q(overshoot, 50),
        "overshoot % (p95)": q(overshoot, 95),
        "ss error rad (median)": q(error, 50),
        "ss error rad (p95)": q(error, 95),
        "touching": len(depth),
        "touch settled %": 100 * float(np.mean(settled_touch)) if settled_touch else float("nan"),
        "depth mm (median)": q(depth, 50),
        "depth mm (p95)": q(depth, 95),
        "depth mm (max)": max(depth) if depth else float("nan"),
    }


def main() -> None:
    """Print the figures of the Nao and the iCub's gains side by side."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=150)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--gains", nargs="+", default=["tuned", "placeholder"], choices=["tuned", "placeholder"]
    )
    args = parser.parse_args()
    columns: dict[str, dict[str, float]] = {}
    start = time.perf_counter()
    nao = make_nao_task(part="torso", motor_noise=0.0)
    columns["nao"] = measure(nao, np.random.default_rng(args.seed), args.moves)
    for gains in args.gains:
        task = make_icub_task(part="torso", motor_noise=0.0)
        if gains == "placeholder":
            placeholder(task)
        columns[f"icub {gains}"] = measure(task, np.random.default_rng(args.seed), args.moves)
    names = list(columns)
    print(f"{'figure':24s}" + "".join(f"{n:>18s}" for n in names))
    for key in columns["nao"]:
        print(f"{key:24s}" + "".join(f"{columns[n][key]:18.4g}" for n in names))
    print(
        f"({args.moves} movements per kind and body, seed {args.seed}, "
        f"{time.perf_counter() - start:.0f} s)"
    )


if __name__ == "__main__":
    main()
