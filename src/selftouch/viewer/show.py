"""``selftouch show``'s picture: the body after a movement, taxels by role, a close-up, a legend."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from selftouch import palette
from selftouch.atomic import atomic_file
from selftouch.simulation.body import Body, ReachOutcome
from selftouch.simulation.overlay import Overlay
from selftouch.simulation.render import SkinView

__all__ = ["render_outcome"]


def render_outcome(
    body: Body,
    outcome: ReachOutcome,
    path: str | Path,
    *,
    part: str = "torso",
    width: int = 1200,
    height: int = 900,
) -> Path:
    """A ``width x height`` PNG of the outcome's final posture: taxels by role, caption, legend."""
    from PIL import Image

    activated = {p: sorted(int(i) for i in v) for p, v in outcome.activated.items() if len(v)}
    n_active = sum(len(v) for v in activated.values())
    if outcome.touched:
        named = "; ".join(f"{p} {', '.join(map(str, v))}" for p, v in activated.items())
        title = (
            f"{outcome.mode} reach: touched {outcome.part} taxel {outcome.taxel} with the "
            f"{outcome.contact_geom}; {n_active} taxel{'s' if n_active != 1 else ''} activated ({named})."
        )
    else:
        title = f"{outcome.mode} reach: no taxel touched."
    title += " The pens are drawn see-through, the marked taxels enlarged."
    others = n_active > (1 if outcome.touched else 0)
    roles = ("touched",) * outcome.touched + ("activated",) * others + ("idle",)
    overlay = Overlay(
        width, height, caption=title, legend=palette.legend_items(roles, _SHOW_LABELS)
    )
    high = body.config.resolution == "high"  # 2.2-mm pads: marks must show around the tip
    view_width, view_height = overlay.picture_size
    with SkinView(body, part=part, width=view_width, height=view_height, pen_alpha=0.12) as view:
        rings = view.show_outcome(outcome, scale=3.0 if high else 1.8)
        picture = view.render(rings)
        if outcome.touched and outcome.part is not None and outcome.taxel is not None:
            view.show_outcome(outcome, scale=1.0)  # true sizes in the close-up
            where = body.taxel_world_positions(outcome.part, outcome.final_q)
            near = where[list(activated.get(outcome.part, [outcome.taxel]))] - where[outcome.taxel]
            spread = float(np.max(np.linalg.norm(near, axis=1)))  # every activated taxel in view
            distance = max(0.03 if high else 0.07, (spread + 0.006) / 0.3)
            _inset(picture, view, outcome.part, outcome.taxel, distance, overlay)
        pixels = overlay.frame(picture)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path) as handle:  # unique temporary name, never through a link
        Image.fromarray(pixels).save(handle, format="PNG")
    return path


def _inset(
    picture: np.ndarray, view: SkinView, part: str, taxel: int, distance: float, overlay: Overlay
) -> None:
    """Paste a close-up of the touched taxel (arms hidden) into the picture's top-right corner."""
    from PIL import Image, ImageDraw

    height, width = picture.shape[:2]
    side = max(16, min(width, height) * 2 // 5)
    closeup = view.render_closeup(part, taxel, width=side, height=side, distance=distance)
    image = Image.fromarray(closeup)
    draw = ImageDraw.Draw(image)
    label = "close-up, arm hidden"
    draw.rectangle((0, 0, 10 + overlay.font.getlength(label), overlay.line + 4), fill=(255,) * 3)
    draw.rectangle((0, 0, side - 1, side - 1), outline=(40, 40, 40), width=2)
    draw.text((5, 3), label, fill=(0, 0, 0), font=overlay.font)
    picture[4 : 4 + side, width - side - 4 : width - 4] = np.asarray(image)


_SHOW_LABELS = {
    "touched": "reported (touched) taxel, ringed",
    "activated": "other activated taxels",
}
