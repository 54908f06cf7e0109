"""Videos of a task's movements: each command executed anew on the body and drawn frame by frame.

:func:`replay_video` runs every :class:`ReplayMovement` on the task's body with a given noise
generator (a new execution: with execution noise it may touch another taxel than when the command
was first run), records the postures it passes through (``Body.reach(trajectory=...)``), draws them
with :class:`~selftouch.simulation.render.SkinView` (the iCub's with
:class:`~selftouch.simulation.icub_render.IcubView`) under a text header (what the movement is, what
it touched) and a caption, and writes a GIF (Pillow, no extra package) or an MP4 (the
``imageio-ffmpeg`` package, ``pip install "selftouch[video]"``, which ships its own ffmpeg).

Timing: physical movements play in real time at ``speed = 1`` (one frame every ``speed / fps`` s of
simulated time); fast-mode movements have no time, their sweep is shown in ``fast_frames / speed``
frames. After each movement its final posture is held for ``hold`` s. A GIF stores identical
consecutive frames once (with a longer duration).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from selftouch import palette
from selftouch.atomic import atomic_file, reserve_temporary
from selftouch.simulation.overlay import Overlay
from selftouch.simulation.render import Ring, SkinView
from selftouch.simulation.task import SelfTouchTask
from selftouch.validation import Anything, Interval, ParameterError, param, validate_fields

__all__ = [
    "VideoConfig",
    "ReplayMovement",
    "ReplayedMovement",
    "replay_video",
    "VIDEO_SUFFIXES",
    "TARGET_RGBA",
    "TOUCHED_RGBA",
]

#: File types :func:`replay_video` writes.
VIDEO_SUFFIXES = (".gif", ".mp4")
#: Ring around the taxel a movement aims at (the goal's blue) and around the taxel it touched
#: (green when it is the target, orange when another; :mod:`selftouch.palette`).
TARGET_RGBA = palette.RGBA["goal"]
TOUCHED_RGBA = palette.RGBA["touched"]
OTHER_TOUCHED_RGBA = palette.RGBA["activated"]
_HEADER_LINES = 3
_OTHER_PARTS_RGBA = palette.RGBA["idle"]
#: Cameras of the replay where they differ from ``render``'s presets, by (hand, part): the chest
#: seen a little from the acting hand's side, so that the pen on the skin stays in sight.
_VIEWS: dict[tuple[str, str], dict[str, Any]] = {
    ("right", "torso"): {
        "lookat": (0.06, -0.01, 0.06),
        "distance": 0.40,
        "azimuth": 175.0,
        "elevation": -15.0,
    },
    ("left", "torso"): {
        "lookat": (0.06, 0.01, 0.06),
        "distance": 0.40,
        "azimuth": 185.0,
        "elevation": -15.0,
    },
}


@dataclass(frozen=True, kw_only=True)
class VideoConfig:
    """How a replay video looks (bad values raise ``ParameterError`` naming the field)."""

    width: int = param(640, constraint=Interval(int, 16, 1600), doc="Frame width (pixels).")
    """Width of every frame in pixels (the size of the video)."""
    height: int = param(480, constraint=Interval(int, 16, 1200), doc="Frame height (pixels).")
    """Height of every frame in pixels, the text and the legend included (the video's size)."""
    fps: int = param(25, constraint=Interval(int, 1, 50), doc="Frames per second.")
    """Frames per second of the video (a GIF stores durations in 1/100 s)."""
    hold: float = param(0.8, constraint=Interval(float, 0.0, 10.0), doc="Hold at the end (s).")
    """Seconds each movement's final posture is held (at least one frame)."""
    fast_frames: int = param(12, constraint=Interval(int, 2, 200), doc="Frames of a fast sweep.")
    """Frames showing a fast-mode sweep at ``speed = 1``."""
    caption: str = param("", constraint=Anything(str), doc="Text under every frame.")
    """Text under every frame (wrapped to the width)."""
    legend: tuple[tuple[tuple[int, int, int], str], ...] = param(
        (), constraint=Anything(tuple), doc="Colour legend under every frame."
    )
    """``(rgb 0-255, label)`` swatches under every frame (:func:`selftouch.palette.legend_items`)."""

    def __post_init__(self) -> None:
        validate_fields(self)
        object.__setattr__(self, "hold", float(self.hold))


@dataclass(frozen=True, kw_only=True)
class ReplayMovement:
    """One movement to replay.

    Args:
        command: ``(motor_dim,)`` task command in rad.
        title: what the movement is (the header's second line), e.g. the target and saved result.
        target: the taxel the movement aims at (ringed in the goal's blue), or None.
        speed: playback speed (1: real time in physical mode).
        hold: seconds the final posture is held; None takes ``VideoConfig.hold``.
    """

    command: np.ndarray
    title: str
    target: int | None = None
    speed: float = 1.0
    hold: float | None = None


@dataclass(frozen=True)
class ReplayedMovement:
    """What a replayed movement did.

    Args:
        movement: the movement.
        touched: the target part's taxel the hand touched (the learner's observation), or None.
        error_m: error (m, the task's metric) from ``movement.target`` to ``touched``; NaN when
            there is no target or no touch.
        frames: frames drawn for it (holds included).
    """

    movement: ReplayMovement
    touched: int | None
    error_m: float
    frames: int


class _View(Protocol):
    def paint(
        self,
        colours: dict[str, np.ndarray] | None = None,
        *,
        default: Sequence[float] = ...,
        enlarge: dict[str, list[int]] | None = None,
    ) -> None: ...

    def pose(self, q: np.ndarray) -> None: ...

    def render(self, rings: Sequence[Ring] = ()) -> np.ndarray: ...

    def __enter__(self) -> Any: ...

    def __exit__(self, kind: Any, error: Any, trace: Any) -> None: ...


class _Writer(Protocol):
    def append(self, frame: np.ndarray, repeat: int = 1) -> None: ...

    def close(self) -> None: ...

    def abort(self) -> None: ...


class _GifWriter:
    """Collects frames as palette images (one palette for the whole video) and writes a GIF.

    The palette comes from the first frame plus the fixed overlay colours, so that colours do
    not flicker between frames; a frame repeated ``repeat`` times is stored once.
    """

    def __init__(self, path: Path, fps: int, fixed: Sequence[Sequence[float]]) -> None:
        self.path, self.tick = path, max(20, round(1000 / fps / 10) * 10)
        self.fixed = [tuple(round(255 * c) for c in rgb[:3]) for rgb in fixed]
        self.frames: list[Any] = []
        self.durations: list[int] = []
        self.palette: Any = None

    def _palette(self, image: Any) -> Any:
        from PIL import Image

        base = image.quantize(colors=256 - len(self.fixed), method=Image.Quantize.MEDIANCUT)
        colours = base.getpalette()[: 3 * (256 - len(self.fixed))]
        for rgb in self.fixed:
            colours.extend(rgb)
        palette = Image.new("P", (1, 1))
        palette.putpalette(colours + [0] * (768 - len(colours)))
        return palette

    def append(self, frame: np.ndarray, repeat: int = 1) -> None:
        from PIL import Image

        image = Image.fromarray(frame)
        if self.palette is None:
            self.palette = self._palette(image)
        self.frames.append(image.quantize(palette=self.palette, dither=Image.Dither.NONE))
        self.durations.append(self.tick * repeat)

    def abort(self) -> None:
        self.frames.clear()

    def close(self) -> None:
        if not self.frames:
            return
        first, *rest = self.frames
        with atomic_file(self.path) as handle:  # unique temporary name, never through a link
            first.save(
                handle,
                format="GIF",
                save_all=True,
                append_images=rest,
                duration=self.durations,
                loop=0,
                disposal=1,
            )


class _Mp4Writer:
    """Streams frames to ffmpeg (the binary ``imageio-ffmpeg`` ships): H.264, yuv420p."""

    def __init__(self, path: Path, fps: int, size: tuple[int, int]) -> None:
        import imageio_ffmpeg

        self.path = path
        # ffmpeg needs a name: a fresh temporary file of ours, renamed onto ``path`` at the end
        self._tmp = reserve_temporary(path, suffix=path.suffix)
        self._gen = imageio_ffmpeg.write_frames(
            str(self._tmp), size, fps=fps, codec="libx264", quality=7, macro_block_size=2
        )
        self._gen.send(None)

    def append(self, frame: np.ndarray, repeat: int = 1) -> None:
        frame = np.ascontiguousarray(frame)
        for _ in range(repeat):
            self._gen.send(frame)

    def close(self) -> None:
        try:
            self._gen.close()
        except BaseException:
            self._tmp.unlink(missing_ok=True)
            raise
        os.replace(self._tmp, self.path)

    def abort(self) -> None:
        self._gen.close()
        self._tmp.unlink(missing_ok=True)


def _writer(
    path: Path, fps: int, size: tuple[int, int], fixed: Sequence[Sequence[float]]
) -> _Writer:
    suffix = path.suffix.lower()
    if suffix == ".gif":
        return _GifWriter(path, fps, fixed)
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise ImportError(
                'writing an .mp4 needs the imageio-ffmpeg package: pip install "selftouch[video]" '
                "(or write a .gif, which needs nothing more)"
            ) from None
        return _Mp4Writer(path, fps, size)
    raise ParameterError(
        f"The 'path' parameter of replay_video must end in one of {list(VIDEO_SUFFIXES)}. "
        f"Got {str(path)!r} instead."
    )


def _frame_indices(n: int, physical: bool, speed: float, config: VideoConfig, dt: float) -> list:
    """Which of ``n`` recorded postures become frames (always the first and the last)."""
    if physical:
        stride = max(1, round(speed / (config.fps * dt)))
        picked = list(range(0, n, stride))
    else:
        count = max(2, math.ceil(config.fast_frames / speed))
        picked = sorted({round(x) for x in np.linspace(0, n - 1, min(n, count))})
    if picked[-1] != n - 1:
        picked.append(n - 1)
    return picked


def replay_video(
    task: SelfTouchTask,
    movements: Sequence[ReplayMovement],
    path: str | Path,
    *,
    rng: np.random.Generator,
    config: VideoConfig | None = None,
    title: str = "",
    colours: np.ndarray | None = None,
    enlarge: Sequence[int] = (),
    progress: Callable[[int, int], None] | None = None,
) -> list[ReplayedMovement]:
    """Execute ``movements`` on ``task``'s body in order (noise from ``rng``) and write their video.

    Args:
        task: the self-touch task (its body, hand, part and motion mode).
        movements: what to replay, in order.
        path: the ``.gif`` or ``.mp4`` file to write.
        rng: the generator of the body's execution noise (each movement draws from it in turn).
        config: picture size, frame rate, holds and caption.
        title: the header's first line on every frame.
        colours: ``(n_taxels, 4)`` RGBA of the target part's taxels (default: one idle colour).
        enlarge: taxels of the target part drawn 1.6 times larger (e.g. the test taxels among
            many).
        progress: called with (movements done, movements) after each movement.

    Returns:
        one :class:`ReplayedMovement` per movement.
    """
    config = config or VideoConfig()
    path = Path(path)
    _check_request(path, rng, movements, config)
    overlay = _video_overlay(config)
    writer = _writer(
        path, config.fps, (config.width, config.height), _fixed_colours(config, colours)
    )
    part = task.part
    start = task.body_posture(np.zeros(task.action_space.motor_dim))
    results: list[ReplayedMovement] = []
    paint = {} if colours is None else {part: np.asarray(colours, dtype=float)}
    try:
        view = _view(task, *overlay.picture_size)
        with view:
            view.paint(paint, default=_OTHER_PARTS_RGBA, enlarge={part: list(enlarge)})
            frames = _Frames(view, overlay, writer, title)
            for k, movement in enumerate(movements):
                results.append(_replay_movement(task, movement, start, rng, config, frames))
                if progress is not None:
                    progress(k + 1, len(movements))
    except BaseException:  # no half-written video under the real name
        writer.abort()
        raise
    writer.close()
    return results


def _view(task: SelfTouchTask, width: int, height: int) -> _View:
    """What draws the frames: the Nao's :class:`SkinView`, or the iCub's ``IcubView``."""
    from selftouch.simulation.icub_task import IcubSimBody

    if isinstance(task.body, IcubSimBody):
        from selftouch.simulation.icub_render import IcubView

        return IcubView(task.body, part=task.part, width=width, height=height)
    return SkinView(
        task.body,
        part=task.part,
        width=width,
        height=height,
        fast=True,
        arm_alpha=0.15,
        arm_skin_alpha=0.04,
        pen_alpha=0.6,
        view=_VIEWS.get((task.hand, task.part)),
    )


def _check_request(
    path: Path, rng: Any, movements: Sequence[ReplayMovement], config: VideoConfig
) -> None:
    """``ParameterError`` (one line) for a bad generator, no movement or an odd-sized MP4."""
    if not isinstance(rng, np.random.Generator):
        raise ParameterError(
            f"The 'rng' parameter of replay_video must be a numpy.random.Generator. "
            f"Got {rng!r} instead."
        )
    if not movements:
        raise ParameterError(
            "The 'movements' parameter of replay_video must hold at least one movement. "
            "Got [] instead."
        )
    if path.suffix.lower() == ".mp4" and (config.width % 2 or config.height % 2):
        raise ParameterError(
            f"An MP4 video needs an even width and height (yuv420p). "
            f"Got {config.width} x {config.height} instead."
        )


def _video_overlay(config: VideoConfig) -> Overlay:
    """The header, legend and caption of every frame; ``ParameterError`` if they leave no room."""
    try:
        return Overlay(
            config.width,
            config.height,
            header_lines=_HEADER_LINES,
            caption=config.caption,
            legend=config.legend,
        )
    except ValueError as small:
        raise ParameterError(f"The 'height' of the video is too small: {small}") from None


def _fixed_colours(config: VideoConfig, colours: np.ndarray | None) -> list[tuple]:
    """The colours a GIF palette must hold exactly (rings, text, legend, taxels), at most 32."""
    fixed = [TARGET_RGBA, TOUCHED_RGBA, OTHER_TOUCHED_RGBA, (0, 0, 0), (60 / 255,) * 3, (1, 1, 1)]
    fixed += [tuple(c / 255 for c in rgb) for rgb, _ in config.legend]
    if colours is not None:
        fixed += [tuple(c) for c in np.unique(np.asarray(colours)[:, :3], axis=0)]
    return fixed[:32]


@dataclass(frozen=True)
class _Frames:
    """Where a movement's frames go: drawn by ``view``, framed by ``overlay``, written by
    ``writer``, under ``title``."""

    view: _View
    overlay: Overlay
    writer: _Writer
    title: str

    def add(self, rings: list[Ring], header: tuple[str, ...], repeat: int = 1) -> None:
        """Render the current pose with ``rings`` under ``header``; write it ``repeat`` times."""
        self.writer.append(self.overlay.frame(self.view.render(rings), header), repeat)


def _replay_movement(
    task: SelfTouchTask,
    movement: ReplayMovement,
    start: np.ndarray,
    rng: np.random.Generator,
    config: VideoConfig,
    frames: _Frames,
) -> ReplayedMovement:
    """Execute one movement anew and write its frames: the sweep, then the held final posture."""
    body, part, physical = task.body, task.part, task.mode == "physical"
    q = task.action_space.validate(movement.command)
    trajectory: list[np.ndarray] = []
    outcome = body.reach(
        task.body_posture(q), mode=task.mode, start=start, rng=rng, trajectory=trajectory
    )
    touch = task.touch_of(outcome)
    touched = None if touch is None else int(touch.taxel)
    error = math.nan
    if touched is not None and movement.target is not None:
        error = float(task.observation_space.taxel_error(movement.target, touched))
    aim = [] if movement.target is None else [Ring(part, movement.target, TARGET_RGBA)]
    picked = _frame_indices(len(trajectory), physical, movement.speed, config, body.config.timestep)
    for i in picked[:-1]:
        frames.view.pose(trajectory[i])
        t = f"t = {i * body.config.timestep:.2f} s" if physical else f"sweep {i}"
        frames.add(aim, (frames.title, movement.title, f"moving ({t})"))
    frames.view.pose(trajectory[picked[-1]])
    exact = touched is not None and touched == movement.target
    colour = TOUCHED_RGBA if exact or movement.target is None else OTHER_TOUCHED_RGBA
    rings = aim + ([Ring(part, touched, colour, 0.010)] if touched is not None else [])
    result = _result_text(task, movement, touched, error, outcome.settled)
    hold = config.hold if movement.hold is None else movement.hold
    n_hold = max(1, round(hold * config.fps))
    frames.add(rings, (frames.title, movement.title, result), n_hold)
    return ReplayedMovement(movement, touched, error, len(picked) - 1 + n_hold)


def _result_text(
    task: SelfTouchTask,
    movement: ReplayMovement,
    touched: int | None,
    error: float,
    settled: bool,
) -> str:
    """The header's last line once a movement has ended: what this execution touched."""
    if not settled:
        return "this replay: the hand did not come to rest before the timeout (no observation)"
    if touched is None:
        return f"this replay: no touch of the {task.part} by the {task.hand} hand"
    if movement.target is None:
        return f"this replay: touched {task.part} taxel {touched}"
    if touched == movement.target:
        return f"this replay: touched taxel {touched}, the target (exact)"
    return f"this replay: touched taxel {touched}, {100 * error:.1f} cm from the target"
