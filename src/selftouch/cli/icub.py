"""The iCub's side of the body commands (``--robot icub``): its task spec and its skin table."""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["ICUB_PARTS", "icub_spec", "icub_skin_rows"]

#: The iCub's task parts (``simulation.icub_task.ICUB_TASK_PARTS``): the chest, the left forearm.
ICUB_PARTS = ("torso", "forearm")


def icub_spec(args: argparse.Namespace) -> Any:
    """The ``TaskSpec`` of a body command's ``--robot icub`` options (validated by the spec)."""
    from selftouch.simulation.spec import TaskSpec

    return TaskSpec.build(
        "TaskSpec",
        body="icub",
        hand=args.hand or "right",
        part=args.part,
        resolution=args.resolution,
        mode=args.mode,
        collisions=args.collisions,
        motor_noise=args.motor_noise,
        start_jitter=args.start_jitter,
    )


def icub_skin_rows(args: argparse.Namespace) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """The iCub part's taxel table (URDF link frame) and its JSON header; ``ValueError`` names a
    bad option."""
    if args.part not in ICUB_PARTS:
        raise ValueError(
            f"--part must be one of {list(ICUB_PARTS)} for --robot icub; got {args.part!r}."
        )
    if args.resolution != "low":
        raise ValueError(
            "--resolution has no meaning for --robot icub (its skin is its own: ten pads per "
            f"triangle); got {args.resolution!r}."
        )
    if args.frame == "casing" or args.projection is not None:
        option = "--frame casing" if args.frame == "casing" else "--projection"
        raise ValueError(
            f"{option} has no meaning for --robot icub: its taxels are in their URDF link frame "
            "(--frame parent) and its projection is its own."
        )
    from selftouch.robot.icub_skin import icub_skin_part, taxel_table

    skin_part = {"torso": "torso", "forearm": "l_forearm"}[args.part]
    part = icub_skin_part(skin_part)
    meta = {
        "robot": "icub",
        "part": args.part,
        "skin_part": skin_part,
        "frame": f"link {part.skin.link}",
        "projection": f"icub-{part.projection.kind}",
        "units": "m",
    }
    return taxel_table(skin_part), meta
