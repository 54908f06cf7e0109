"""The one colour language of every selftouch picture: ``show``, ``replay``, the gym render, the figures.

Each colour names a role a taxel (or a test target) plays; the same role has the same colour in the
MuJoCo pictures and in the matplotlib figures (Okabe-Ito colours, told apart with colour-blindness;
the figures add marker shapes). Stated in docs/experiments.md ("Colours").

==================  =========  ===================================================================
role                colour     meaning
==================  =========  ===================================================================
``touched``         green      the target touched (reached exactly); in ``show``, the taxel reported
``activated``       orange     another taxel touched or activated (a target reached with an error)
``unreached``       red        a target that no movement touched
``goal``            blue       the target taxel aimed at
``unreachable``     grey       never touched by the reachability table's thorough search
``idle``            pale sand  skin that plays no role in the picture
==================  =========  ===================================================================

Nothing here imports more than the standard library, so the simulation, the gym env and the plots
all use it.
"""

from __future__ import annotations

__all__ = ["ROLES", "RGBA", "HEX", "LABELS", "rgba", "hex_colour", "legend_items"]

#: The roles, in the order the legends list them.
ROLES = ("touched", "activated", "unreached", "goal", "unreachable", "idle")

#: RGBA in [0, 1] of each role.
RGBA: dict[str, tuple[float, float, float, float]] = {
    "touched": (0.0, 0.62, 0.45, 1.0),  # #009E73, Okabe-Ito bluish green
    "activated": (0.90, 0.62, 0.0, 1.0),  # #E69F00, orange
    "unreached": (0.84, 0.15, 0.16, 1.0),  # #D62728, red
    "goal": (0.0, 0.45, 0.70, 1.0),  # #0072B2, blue
    "unreachable": (0.50, 0.50, 0.50, 1.0),  # #7F7F7F, grey
    "idle": (0.93, 0.89, 0.74, 1.0),  # #EDE3BD, pale sand
}

#: The same colours as ``#rrggbb`` (matplotlib, HTML).
HEX: dict[str, str] = {
    role: "#" + "".join(f"{round(255 * c):02X}" for c in value[:3]) for role, value in RGBA.items()
}

#: Legend labels of the roles in the pictures of single movements (``show``, gym, replay).
LABELS: dict[str, str] = {
    "touched": "touched target / reported taxel",
    "activated": "other activated taxel",
    "unreached": "unreached target",
    "goal": "goal (target taxel)",
    "unreachable": "never touched (reachability table)",
    "idle": "idle skin",
}


def rgba(role: str, alpha: float | None = None) -> tuple[float, float, float, float]:
    """The RGBA of a role (``alpha`` replacing its opacity)."""
    value = RGBA[role]
    return value if alpha is None else (value[0], value[1], value[2], float(alpha))


def hex_colour(role: str) -> str:
    """The ``#rrggbb`` of a role."""
    return HEX[role]


def legend_items(
    roles: tuple[str, ...], labels: dict[str, str] | None = None
) -> list[tuple[tuple[int, int, int], str]]:
    """``(rgb 0-255, label)`` of the roles, in order, for a legend drawn on a picture."""
    names = {**LABELS, **(labels or {})}
    return [(tuple(round(255 * c) for c in RGBA[r][:3]), names[r]) for r in roles]  # type: ignore[misc]
