"""Text above, a colour legend and a caption below a picture, inside one frame size (Pillow)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["Overlay"]


class Overlay:
    """Text above, a colour legend and a caption below a picture, all inside ``width x height``.

    The picture area is what is left (:attr:`picture_size`): render at that size, then
    :meth:`frame` returns the ``(height, width, 3)`` uint8 image of exactly the requested size.
    Text is DejaVu Sans (the font matplotlib ships), wrapped to the width.

    Args:
        width: the frame's width in pixels.
        height: the frame's height in pixels.
        header_lines: lines of text above the picture (each cut to the width).
        caption: text under the legend (wrapped).
        legend: ``(rgb 0-255, label)`` swatches in a band under the picture
            (:func:`selftouch.palette.legend_items`).
    """

    def __init__(
        self,
        width: int,
        height: int,
        *,
        header_lines: int = 0,
        caption: str = "",
        legend: Sequence[tuple[tuple[int, int, int], str]] = (),
    ) -> None:
        from PIL import ImageFont

        size = max(9, round(min(width, 1.4 * height) / 52))
        try:
            from matplotlib import font_manager

            path = font_manager.findfont(font_manager.FontProperties(family="DejaVu Sans"))
            self.font: Any = ImageFont.truetype(path, size)
        except (ImportError, OSError, ValueError):
            self.font = ImageFont.load_default(size)
        self.width, self.height, self.line = width, height, round(size * 1.35)
        self.header_lines = header_lines
        self.caption = self._wrap(caption)
        self.legend = self._legend_rows(legend)
        self.top = header_lines * self.line + (self.line // 2 if header_lines else 0)
        below = len(self.legend) + len(self.caption)
        self.bottom = below * self.line + (self.line // 2 if below else 0)
        if height - self.top - self.bottom < height // 3:
            raise ValueError(
                f"A {width} x {height} picture leaves too little room under its text; "
                f"ask for a larger height (or width)."
            )

    @property
    def picture_size(self) -> tuple[int, int]:
        """``(width, height)`` in pixels of the picture between the header and the legend."""
        return self.width, self.height - self.top - self.bottom

    def _wrap(self, text: str) -> list[str]:
        lines: list[str] = []
        for paragraph in text.splitlines():
            line = ""
            for word in paragraph.split():
                trial = f"{line} {word}".strip()
                if line and self.font.getlength(trial) > self.width - 12:
                    lines.append(line)
                    line = word
                else:
                    line = trial
            lines.append(line)
        return [line for line in lines if line]

    def _legend_rows(
        self, items: Sequence[tuple[tuple[int, int, int], str]]
    ) -> list[list[tuple[tuple[int, int, int], str, int]]]:
        """The swatches laid out in rows: ``(rgb, label, x)`` each."""
        rows: list[list[tuple[tuple[int, int, int], str, int]]] = []
        x = 6
        swatch = self.line
        for rgb, label in items:
            advance = swatch + int(self.font.getlength(label)) + swatch
            if not rows or (x + advance > self.width - 6 and rows[-1]):
                rows.append([])
                x = 6
            rows[-1].append((rgb, label, x))
            x += advance
        return rows

    def frame(self, picture: np.ndarray, header: Sequence[str] = ()) -> np.ndarray:
        """The full frame: ``picture`` (of :attr:`picture_size`) with the text and the legend."""
        from PIL import Image, ImageDraw

        canvas = Image.new("RGB", (self.width, self.height), (255, 255, 255))
        canvas.paste(Image.fromarray(picture), (0, self.top))
        draw = ImageDraw.Draw(canvas)
        y = self.line // 4
        for text in list(header)[: self.header_lines]:
            while text and self.font.getlength(text) > self.width - 12:
                text = text[:-2] + "\N{HORIZONTAL ELLIPSIS}"
            draw.text((6, y), text, fill=(0, 0, 0), font=self.font)
            y += self.line
        y = self.top + picture.shape[0] + self.line // 4
        box = round(0.62 * self.line)
        for row in self.legend:
            for rgb, label, x in row:
                y0 = y + (self.line - box) // 2 - self.line // 8
                draw.rectangle((x, y0, x + box, y0 + box), fill=rgb, outline=(60, 60, 60))
                draw.text((x + box + self.line // 3, y), label, fill=(0, 0, 0), font=self.font)
            y += self.line
        for text in self.caption:
            draw.text((6, y), text, fill=(60, 60, 60), font=self.font)
            y += self.line
        return np.asarray(canvas)
