"""Body commands of the ``selftouch`` CLI: ``skin``, ``reach``, ``show``, ``view`` (the last two draw
with :mod:`selftouch.viewer`)."""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from selftouch.cli.spec import load_table

if TYPE_CHECKING:
    import numpy as np

    from selftouch.simulation.body import ReachOutcome
    from selftouch.simulation.task import SelfTouchTask

__all__ = ["add_commands", "parse_posture"]

# The parser reads the Nao's parts, projections and noise from the CLI table (``cli.spec``), so
# that ``--help`` imports neither NumPy nor the body; the handlers import what they use.
_TABLE = load_table()
_PARTS = tuple(_TABLE["nao_parts"])
#: The iCub's task parts (``cli.icub.ICUB_PARTS``, here without importing it); ``--robot icub``.
_ICUB_PARTS = ("torso", "forearm")
_ROBOTS = ("nao", "icub")
_PROJECTIONS: dict[str, list[str]] = _TABLE["projections"]
_DEFAULT_MOTOR_NOISE: float = _TABLE["default_motor_noise"]


# A posture like "-0.5,0,0,0,0" is a value, not an option: argparse's own test for negative
# numbers accepts "-0.5" only, so the posture commands extend it to comma-separated numbers.
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NEGATIVE_VALUES = re.compile(rf"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?:,\s*{_NUMBER})*$")
_MAX_REPEAT = 100_000
# The offscreen framebuffer of the generated model (``simulation.model``): 1600 x 1200 pixels.
_WIDTH = (16, 1600)
_HEIGHT = (16, 1200)


def add_size_options(parser: argparse.ArgumentParser, width: int, height: int) -> None:
    """``--width`` and ``--height`` of a rendered picture (pixels, checked ranges)."""
    for name, default, (low, high) in (("width", width, _WIDTH), ("height", height, _HEIGHT)):
        parser.add_argument(
            f"--{name}",
            type=_int_in(low, high),
            default=default,
            help=f"{name} of the file in pixels, text and legend included, {low}-{high} "
            f"(default {default})",
        )


def _int_in(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer in ``[low, high]`` (argparse names the option)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"must be an integer in [{low}, {high}]; got {text!r}."
            )
        return value

    return parse


def _non_negative(text: str) -> float:
    """An argparse type: a finite float >= 0 (argparse names the option)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0 (rad); got {text!r}.")
    return value


def _add_robot_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--robot",
        choices=_ROBOTS,
        default="nao",
        help='the robot: nao, or icub (the optional extra: pip install "selftouch[icub]"; '
        "its parts are torso and forearm, its skin its own: no --resolution, the right hand)",
    )


def _add_task_options(parser: argparse.ArgumentParser) -> None:
    parser._negative_number_matcher = _NEGATIVE_VALUES
    _add_robot_option(parser)
    parser.add_argument(
        "--part",
        choices=(*_PARTS, *_ICUB_PARTS[1:]),
        default="torso",
        help="target skin part (the iCub: torso or forearm)",
    )
    parser.add_argument(
        "--resolution", choices=("low", "high"), default="low", help="skin resolution (the Nao)"
    )
    parser.add_argument(
        "--hand",
        choices=("right", "left"),
        default=None,
        help="acting hand (default: right; left for the right wrist; the iCub: right)",
    )
    parser.add_argument(
        "--posture",
        default="home",
        metavar="home|zero|Q1,Q2,...",
        help="target posture: the part's home posture, all zeros, or comma-separated joint angles "
        "(rad) in the task's joint order (5 arm joints [ShoulderPitch, ShoulderRoll, ElbowYaw, "
        "ElbowRoll, WristYaw], then HeadYaw, HeadPitch for the head); negative values work "
        "as --posture -0.5,0,0,0,0 or --posture=-0.5,0,0,0,0",
    )
    parser.add_argument(
        "--mode",
        choices=("fast", "physical"),
        default="physical",
        help="motion mode (default: physical, the original protocol)",
    )
    parser.add_argument(
        "--collisions",
        choices=("hand", "all"),
        default="hand",
        help="collision rule: hand (the original's: only the hands collide with the body) or all",
    )
    parser.add_argument(
        "--motor-noise",
        type=_non_negative,
        default=_DEFAULT_MOTOR_NOISE,
        metavar="RAD",
        help=f"std of the execution noise per joint (rad, default {_DEFAULT_MOTOR_NOISE}; "
        "0: a deterministic body)",
    )
    parser.add_argument(
        "--start-jitter",
        type=_non_negative,
        default=0.0,
        metavar="RAD",
        help="std of the start-posture noise per joint (rad, default 0)",
    )
    parser.add_argument(
        "--seed",
        type=_int_in(0, 2**63 - 1),
        default=0,
        help="seed of the noise generator (default 0)",
    )


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``skin``, ``reach``, ``show`` and ``view`` subcommands."""
    skin = subparsers.add_parser(
        "skin",
        help="print the taxel table of a skin part",
        description="Print every taxel of a skin part: id, triangle, position (m) and normal in "
        "the casing (or parent link) frame, and its 2-D projection (u, v) in m.",
    )
    _add_robot_option(skin)
    skin.add_argument(
        "--part",
        choices=(*_PARTS, *_ICUB_PARTS[1:]),
        default="torso",
        help="skin part (the iCub: torso, the chest, or forearm, the left forearm)",
    )
    skin.add_argument("--resolution", choices=("low", "high"), default="low")
    skin.add_argument(
        "--frame",
        choices=("casing", "parent"),
        default=None,
        help="frame of x, y, z (default: casing; the iCub's figures are in their URDF link "
        "frame: parent)",
    )
    skin.add_argument(
        "--projection",
        default=None,
        help="projection for u, v (default: the original's for the part and resolution); "
        + "; ".join(f"{p}: {', '.join(v)}" for p, v in _PROJECTIONS.items()),
    )
    skin.add_argument("--format", choices=("csv", "json"), default="csv")
    skin.set_defaults(func=_cmd_skin)

    reach = subparsers.add_parser(
        "reach",
        help="run movements to a posture and print their outcomes",
        description="Run movements of the simulated Nao to a posture and print each outcome: "
        "touched part and taxel, all activated taxels, the robot geometry that touched, the "
        "commanded, executed (noisy) and final postures, simulation steps, clipping. The noise "
        "generator is seeded by --seed; --repeat movements draw from it in turn.",
    )
    _add_task_options(reach)
    reach.add_argument(
        "--repeat",
        type=_int_in(1, _MAX_REPEAT),
        default=1,
        help="number of movements (default 1)",
    )
    reach.add_argument(
        "--json", action="store_true", help="print one JSON document (default: text)"
    )
    reach.set_defaults(func=_cmd_reach)

    show = subparsers.add_parser(
        "show",
        help="render the robot with its skin after a movement (PNG)",
        description="Run one movement and render the robot with skin headless (MUJOCO_GL=egl), "
        "the touched taxel in green (ringed, and in a close-up with the arm hidden) and the other "
        "activated taxels in orange, with a legend (docs/experiments.md, 'Colours').",
    )
    _add_task_options(show)
    show.add_argument("--out", type=Path, default=Path("selftouch-show.png"), help="PNG file")
    add_size_options(show, 1200, 900)
    show.set_defaults(func=_cmd_show)

    view = subparsers.add_parser(
        "view",
        help="open the interactive MuJoCo viewer on the robot after a movement (needs a screen)",
        description="Run one movement, then open MuJoCo's interactive viewer (mujoco.viewer) on "
        "the robot with its taxels, the servos holding the movement's target so the simulation "
        "can go on. Needs a display (DISPLAY or WAYLAND_DISPLAY); without one use 'selftouch "
        "show' or 'selftouch replay', which render headless.",
    )
    _add_task_options(view)
    view.set_defaults(func=_cmd_view)


def _error(command: str, message: str) -> int:
    print(f"selftouch {command}: error: {message}", file=sys.stderr)
    return 2


def parse_posture(text: str, home: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    """A posture from ``home``, ``zero`` or comma-separated angles; ``ValueError`` names the problem."""
    import numpy as np

    if text == "home":
        return home.copy()
    if text == "zero":
        return np.zeros(len(names))
    try:
        values = np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise ValueError(
            f"--posture must be 'home', 'zero' or {len(names)} comma-separated numbers "
            f"(rad) for {list(names)}; got {text!r}."
        ) from None
    if values.shape != (len(names),):
        raise ValueError(
            f"--posture needs {len(names)} values for joints {list(names)}; got {len(values)}."
        )
    if not np.all(np.isfinite(values)):
        raise ValueError(f"--posture values must be finite; got {text!r}.")
    return values


def _task(args: argparse.Namespace):  # noqa: ANN202 - SelfTouchTask, imported lazily
    import numpy as np

    from selftouch.simulation.factory import make_task
    from selftouch.simulation.spec import single_part_spec

    if args.robot == "icub":
        from selftouch.cli.icub import icub_spec

        return make_task(icub_spec(args), np.random.default_rng(args.seed))
    spec = single_part_spec(
        "TaskSpec",
        hand=args.hand or ("left" if args.part == "r_wrist" else "right"),
        part=args.part,
        resolution=args.resolution,
        mode=args.mode,
        collisions=args.collisions,
        motor_noise=args.motor_noise,
        start_jitter=args.start_jitter,
    )
    return make_task(spec, np.random.default_rng(args.seed))


def _write_rows(rows: list[dict[str, Any]], meta: dict[str, Any], fmt: str) -> int:
    if fmt == "json":
        json.dump({**meta, "taxels": rows}, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    writer = csv.DictWriter(sys.stdout, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (f"{v:.8f}" if isinstance(v, float) else v) for k, v in row.items()})
    return 0


def _cmd_skin(args: argparse.Namespace) -> int:
    if args.robot == "icub":
        from selftouch.cli.icub import icub_skin_rows

        try:
            return _write_rows(*icub_skin_rows(args), args.format)
        except ValueError as error:
            return _error("skin", str(error))
    if args.part not in _PARTS:
        return _error(
            "skin", f"--part must be one of {list(_PARTS)} for --robot nao; got {args.part!r}."
        )
    args.frame = args.frame or "casing"
    from selftouch.robot.nao import NAO
    from selftouch.simulation.task import observation_space
    from selftouch.skin.layout import build_skin_part

    skin = build_skin_part(NAO.skin_part(args.part), args.resolution)
    try:
        space = observation_space(args.part, skin, projection=args.projection)
    except ValueError as error:
        return _error("skin", str(error))
    xyz = skin.positions if args.frame == "casing" else skin.positions_in_link()
    rows = [
        {
            "id": int(i),
            "triangle": int(skin.triangle[i]),
            "x": float(xyz[i, 0]),
            "y": float(xyz[i, 1]),
            "z": float(xyz[i, 2]),
            "nx": float(skin.normals[i, 0]),
            "ny": float(skin.normals[i, 1]),
            "nz": float(skin.normals[i, 2]),
            "u": float(space.taxels[i, 0]),
            "v": float(space.taxels[i, 1]),
        }
        for i in range(skin.n_taxels)
    ]
    meta = {
        "part": args.part,
        "resolution": args.resolution,
        "frame": args.frame,
        "projection": space.projection,
        "units": "m",
    }
    return _write_rows(rows, meta, args.format)


def _outcome_records(
    args: argparse.Namespace, command: str, repeat: int
) -> tuple[SelfTouchTask, list[ReachOutcome], dict[str, Any]] | int:
    """Run ``repeat`` movements; the task, the outcomes and the JSON document."""
    try:
        task = _task(args)
        q = parse_posture(args.posture, task.action_space.home, task.action_space.names)
        outcomes = [task.reach(q) for _ in range(repeat)]  # clips to the limits, reports it
    except ValueError as error:
        return _error(command, str(error))
    records = []
    summary: dict[str, int] = {}
    for outcome in outcomes:
        touch = task.touch_of(outcome)
        records.append(
            {
                **outcome.to_dict(),
                "observation": None if touch is None else [float(x) for x in touch.x],
                "target_touched": touch is not None,
            }
        )
        key = "none" if outcome.part is None else f"{outcome.part}:{outcome.taxel}"
        summary[key] = summary.get(key, 0) + 1
    document = {
        "robot": args.robot,
        "hand": task.hand,
        "target_part": task.part,
        "resolution": args.resolution,
        "mode": args.mode,
        "collisions": args.collisions,
        "motor_noise": args.motor_noise,
        "start_jitter": args.start_jitter,
        "seed": args.seed,
        "repeat": repeat,
        "joints": list(task.action_space.names),
        "target": [float(x) for x in q],
        "body_joints": list(task.body.joint_names),
        "summary": dict(sorted(summary.items(), key=lambda item: -item[1])),
        "outcomes": records,
    }
    return task, outcomes, document


def _cmd_reach(args: argparse.Namespace) -> int:
    result = _outcome_records(args, "reach", args.repeat)
    if isinstance(result, int):
        return result
    _, _, document = result
    if args.json:
        print(json.dumps(document, indent=1))
        return 0
    for i, record in enumerate(document["outcomes"]):
        prefix = f"[{i + 1}/{args.repeat}] " if args.repeat > 1 else ""
        if record["taxel"] is None:
            print(
                f"{prefix}no taxel touched ({record['contacts']} contacts, {record['steps']} steps)"
            )
        else:
            print(
                f"{prefix}touched {record['part']} taxel {record['taxel']} with the "
                f"{record['contact_geom']} ({record['contact_geom_name']}); "
                f"activated: {record['activated']}"
            )
        if args.repeat == 1:
            print(
                f"target part {document['target_part']} touched by the hand: "
                f"{record['target_touched']}"
            )
            if record["clipped"]:
                print(f"clipped to the joint limits: {record['clipped']}")
            print(
                "final posture:",
                ", ".join(
                    f"{n}={v:.4f}"
                    for n, v in zip(document["body_joints"], record["final_q"], strict=True)
                ),
            )
    if args.repeat > 1:
        print("outcomes:", ", ".join(f"{k} x{v}" for k, v in document["summary"].items()))
    return 0


def _check_out(path: Path) -> str | None:
    """Why ``path`` cannot be the PNG file to write, or ``None``."""
    if str(path) == "":
        return "--out must name a .png file; got ''."
    if path.is_dir():
        return f"--out must be a .png file, not a directory; got {str(path)!r}."
    if path.suffix.lower() != ".png":
        return f"--out must be a .png file; got {str(path)!r}."
    parent = path.parent
    if parent.exists() and not parent.is_dir():
        return f"--out: {str(parent)!r} is not a directory."
    return None


def _cmd_show(args: argparse.Namespace) -> int:
    problem = _check_out(args.out)
    if problem is not None:
        return _error("show", problem)
    from selftouch.viewer.show import render_outcome

    result = _outcome_records(args, "show", 1)
    if isinstance(result, int):
        return result
    task, outcomes, _ = result
    render: Any = render_outcome
    if args.robot == "icub":
        from selftouch.simulation.icub_render import render_icub_outcome as render
    try:
        path = render(
            task.body, outcomes[0], args.out, part=task.part, width=args.width, height=args.height
        )
    except OSError as error:
        return _error("show", f"cannot write --out {str(args.out)!r}: {error}")
    except ValueError as error:  # a size too small for the caption and legend
        return _error("show", f"--height {args.height}: {error}")
    except Exception as error:  # noqa: BLE001 - a renderer failure is reported, not traced
        return _error(
            "show", f"rendering failed ({error}); on a machine without a screen set MUJOCO_GL=egl"
        )
    print(path)
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    if args.robot == "icub":
        return _error(
            "view",
            "--robot icub: the interactive viewer draws the Nao only; 'selftouch show --robot "
            "icub' renders the iCub headless.",
        )
    from selftouch.viewer.interactive import run_viewer, viewer_problem

    problem = viewer_problem()
    if problem is not None:
        return _error("view", problem)
    result = _outcome_records(args, "view", 1)
    if isinstance(result, int):
        return result
    task, outcomes, _ = result
    failed = run_viewer(task.body, outcomes[0], args.part)
    return 0 if failed is None else _error("view", failed)
