"""``selftouch replay``'s options (the video itself: :mod:`selftouch.viewer.replay`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from selftouch.cli.body import _int_in, add_size_options

__all__ = ["add_commands"]

_MAX_EXPLORATION = 10_000


def _cmd_replay(args: argparse.Namespace) -> int:
    """``selftouch replay`` (imports the viewer, NumPy and MuJoCo only when run)."""
    from selftouch.viewer.replay import replay_command

    return replay_command(args)


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``replay`` subcommand."""
    replay = subparsers.add_parser(
        "replay",
        help="a video (GIF or MP4) of a trial's learned reaches to the test taxels",
        description="Replay what a trial learned, from its saved results only: for each test "
        "taxel the stored command whose observation is nearest (the learner's exploit rule, on "
        "the database at the final checkpoint), executed anew on the body with seeded motor "
        "noise, rendered headless (MUJOCO_GL=egl). Test taxels are coloured by the saved final "
        "test: green exact, orange another taxel, red unreached (a legend under every frame). The replay is a new execution: "
        "with motor noise it may touch other taxels than the saved test. Nao and iCub experiments "
        "are replayed (the iCub needs pip install 'selftouch[icub]'), whole-body and toy-body "
        "ones are not. An .mp4 needs pip install 'selftouch[video]'.",
    )
    replay.add_argument("results", type=Path, metavar="RESULTS", help="results directory")
    replay.add_argument(
        "--experiment",
        default=None,
        metavar="NAME",
        help="experiment name (a directory in RESULTS; default: the only one)",
    )
    replay.add_argument(
        "--trial", type=_int_in(0, 999_999), default=0, help="trial index (default 0)"
    )
    replay.add_argument(
        "--out",
        type=Path,
        default=Path("selftouch-replay.gif"),
        help=".gif or .mp4 file (default selftouch-replay.gif)",
    )
    replay.add_argument(
        "--exploration",
        type=_int_in(0, _MAX_EXPLORATION),
        default=0,
        metavar="N",
        help="first replay N of the touches stored while exploring, spread over the learning "
        "order, at 4x speed (default 0; misses are not saved, so only touches can be replayed)",
    )
    replay.add_argument(
        "--seed",
        type=_int_in(0, 2**63 - 1),
        default=0,
        help="seed of the replay's motor-noise generator (default 0)",
    )
    add_size_options(replay, 640, 480)
    replay.add_argument(
        "--fps",
        type=_int_in(1, 50),
        default=25,
        help="frames per second (default 25: physical movements in real time)",
    )
    replay.set_defaults(func=_cmd_replay)
