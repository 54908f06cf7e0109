"""Names shown to readers: strategy and setting labels, the paper's order, and stand-in notes;
and whether a strategy's own noise is part of its name (:func:`noise_of_strategy`).

Labels are made for people; no code decides anything by parsing them. What an experiment *is*
(its task, strategy family, variant) is read from the config fields of ``experiment.json``
(:mod:`selftouch.plots.load`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = [
    "strategy_label",
    "strategy_sort_key",
    "modular_strategy_label",
    "modular_sort_key",
    "setting_label",
    "variant_label",
    "variant_key",
    "noise_of_strategy",
    "noise_text",
    "NOISE_FIELDS",
    "stand_in_notes",
    "FAST_MODE_NOTE",
    "STAND_IN_TEST_SETS",
]

#: Shown on every finding, figure and table made from fast-mode (kinematic) trials.
FAST_MODE_NOTE = "fast mode: a kinematic stand-in, not the paper's protocol"

#: (part, resolution) of the Nao whose test set is not the paper's, and what it is instead.
STAND_IN_TEST_SETS: dict[tuple[str, str], str] = {
    (
        "head",
        "high",
    ): "stand-in test set (farthest-point sampling; the paper's grid is unpublished)",
}

_FAMILY_ORDER = {"rmb": 0, "rgb": 1, "dgb": 2, "sagg-riac": 3, "sac": 5, "ppo": 6}
_KNOWN = {"rmb": "RMB", "rgb": "RGB", "dgb": "DGB", "sagg": "SAGG", "riac": "RIAC"}


def strategy_label(slug: str) -> str:
    """Human label of a strategy name: ``"dgb-32x32"`` -> ``"DGB 32x32"``, ``"rgb-do"`` -> ``"RGB + DO"``."""
    tokens = [t for t in re.split(r"[-_ ]+", slug) if t]
    out: list[str] = []
    extra: list[str] = []
    do = False
    i = 0
    while i < len(tokens):
        tok = tokens[i].lower()
        if tok == "sagg" and i + 1 < len(tokens) and tokens[i + 1].lower() == "riac":
            out.append("SAGG-RIAC")
            i += 2
            continue
        if tok == "sac" and i + 1 < len(tokens) and tokens[i + 1].lower() == "her":
            out.append("SAC + HER")  # the deep-RL presets: "sac-her-dense" -> "SAC + HER dense"
            i += 2
            continue
        if tok == "do":
            do = True
        elif do:
            extra.append(tok)  # "rgb-do-scripts" -> "RGB + DO (scripts)"
        elif re.fullmatch(r"\d+x\d+", tok) or (out and tok not in _KNOWN):
            out.append(tok)  # a grid size, or a variant word: "rmb-home" -> "RMB home"
        else:
            out.append(_KNOWN.get(tok, tokens[i].upper()))
        i += 1
    label = " ".join(out) if out else slug
    if not do:
        return label
    return f"{label} + DO" + (f" ({' '.join(extra)})" if extra else "")


def strategy_sort_key(slug: str) -> tuple[Any, ...]:
    """Paper order: RMB, RGB, DGB (by grid size), SAGG-RIAC, others; then the DO variants."""
    low = slug.lower()
    tokens = re.split(r"[-_ ]+", low)
    head = "sagg-riac" if low.startswith("sagg") else tokens[0]
    dims = [int(d) for d in re.findall(r"(\d+)x\d+", low)]
    return ("do" in tokens, _FAMILY_ORDER.get(head, 9), dims, low)


#: Words of the module-selection policies of whole-body strategies, in display order.
SELECTION_WORDS = {"amb": "AMB", "random": "random module", "fixed": "fixed schedule"}


def modular_strategy_label(selection: str, module_strategy: str) -> str:
    """Human label of a whole-body strategy: ``("amb", "dgb-32x32")`` -> ``"AMB (DGB 32x32)"``."""
    word = SELECTION_WORDS.get(selection, selection or "?")
    return f"{word} ({strategy_label(module_strategy)})" if module_strategy else word


def modular_sort_key(selection: str, module_strategy: str) -> tuple[Any, ...]:
    """Display order of whole-body strategies: AMB, random, fixed; then the inner strategy."""
    order = list(SELECTION_WORDS)
    rank = order.index(selection) if selection in order else len(order)
    return (rank, selection, strategy_sort_key(module_strategy))


def setting_label(task: Mapping[str, Any], variant: Mapping[str, Any] | None = None) -> str:
    """``"right hand -> torso, low-res"`` (+ ``"; motor noise 0.005 rad"``) from config fields.

    Args:
        task: ``body``, ``hand``, ``part``, ``resolution`` of the experiment's config.
        variant: the condition fields in which this setting differs from others (field -> value).
    """
    res = str(task.get("resolution", ""))
    res = res if res.endswith("res") else f"{res}-res"
    if task.get("part") == "whole-body":
        who = "two toy arms" if task.get("body") == "toy" else "Nao, both hands"
        text = f"whole body ({who}), {res}"
    elif task.get("body") == "toy":
        text = f"toy arm, {res}"
    elif task.get("body") == "icub":
        part = {"torso": "chest", "forearm": "left forearm"}.get(str(task.get("part")))
        text = f"iCub, right hand \u2192 {part or task.get('part')}"
    else:
        part = str(task.get("part", "")).replace("_", " ")
        text = f"{task.get('hand')} hand \u2192 {part}, {res}"
    extra = variant_label(variant or {})
    return f"{text}; {extra}" if extra else text


def _number(value: Any) -> str:
    return (
        f"{value:g}"
        if isinstance(value, int | float) and not isinstance(value, bool)
        else str(value)
    )


def _sigma_text(variant: Mapping[str, Any]) -> str | None:
    if "inverse_sigma" not in variant and "inverse_sigma_unit" not in variant:
        return None
    text = noise_text(variant)
    return "inverse noise: the strategy's" if text is None else f"inverse noise {text}"


_FIELD_TEXT = {
    "motor_noise": lambda v: f"motor noise {_number(v)} rad",
    "start_jitter": lambda v: f"start jitter {_number(v)} rad",
    "collisions": lambda v: f"collisions: {v}",
    "mode": lambda v: f"{v} mode",
    "eval_repeats": lambda v: f"{v} tries per test taxel",
}


def variant_label(variant: Mapping[str, Any]) -> str:
    """Human text of a variant: ``{"motor_noise": 0.005}`` -> ``"motor noise 0.005 rad"``."""
    parts = []
    sigma = _sigma_text(variant)
    if sigma:
        parts.append(sigma)
    for field, value in variant.items():
        if field in ("inverse_sigma", "inverse_sigma_unit"):
            continue
        text = _FIELD_TEXT.get(field)
        if text is not None:
            parts.append(text(value))
        elif value is None:
            parts.append(f"{field} = the strategy's")
        elif isinstance(value, list | tuple):
            parts.append(f"{field} = {'x'.join(_number(v) for v in value)}")
        else:
            parts.append(f"{field} = {_number(value)}")
    return "; ".join(parts)


#: Short tags of variant fields in setting keys (and figure file names), like the experiment names.
_KEY_TAGS = {
    "motor_noise": "motor",
    "start_jitter": "jitter",
    "collisions": "collisions-",
    "eval_repeats": "repeats",
    "mode": "mode-",
}


def variant_key(variant: Mapping[str, Any]) -> str:
    """A file-name-safe key of a variant: ``{"motor_noise": 0.005}`` -> ``"@motor0.005"``,
    ``{"inverse_sigma": 0.1, "inverse_sigma_unit": "range_ratio"}`` -> ``"@sigma0.1range"``."""
    out = []
    fields = dict(variant)
    if "inverse_sigma" in fields and "inverse_sigma_unit" in fields:
        sigma, unit = fields.pop("inverse_sigma"), fields.pop("inverse_sigma_unit")
        unit = {"range_ratio": "range", None: "default"}.get(unit, unit)
        out.append(f"@sigma{'default' if sigma is None else _number(sigma)}{unit}")
    for field, value in fields.items():
        if isinstance(value, list | tuple):
            text = "x".join(_number(v) for v in value)
        elif value is None:
            text = "default"
        else:
            text = _number(value)
        tag = _KEY_TAGS.get(field, field)
        out.append(f"@{tag}{re.sub(r'[^A-Za-z0-9_.-]+', '-', text)}")
    return "".join(out)


def stand_in_notes(
    *, body: str | None, part: str | None, resolution: str | None, mode: str | None
) -> list[str]:
    """What makes results of this task a stand-in for the paper's (empty when none)."""
    notes = []
    if body in ("nao", "icub") and mode == "fast":
        notes.append(FAST_MODE_NOTE)
    if body == "nao" and (part, resolution) in STAND_IN_TEST_SETS:
        notes.append(STAND_IN_TEST_SETS[(str(part), str(resolution))])
    if body == "nao" and part == "whole-body":  # every module of a part has the part's test set
        for (p, res), text in STAND_IN_TEST_SETS.items():
            if res == resolution:
                notes.append(f"{p.replace('_', ' ')} modules: {text}")
    return notes


#: The config fields of the inverse-model noise.
NOISE_FIELDS = ("inverse_sigma", "inverse_sigma_unit")


def noise_of_strategy(configs: Sequence[Mapping[str, Any]], task_of: Any) -> bool:
    """Whether every strategy of every task (``task_of(config)``) runs at one inverse noise while
    the noises differ between strategies: each strategy at its own noise (as the paper's
    strategies at theirs), so the noise belongs to the strategy and makes no separate setting."""
    noises: dict[tuple[str, str], set[tuple[Any, ...]]] = {}
    for c in configs:
        key = (str(task_of(c)), str(c.get("strategy")))
        noises.setdefault(key, set()).add(tuple(c.get(f) for f in NOISE_FIELDS))
    distinct = {n for found in noises.values() for n in found}
    return len(distinct) > 1 and all(len(found) == 1 for found in noises.values())


def noise_text(config: Mapping[str, Any]) -> str | None:
    """``"0.4 rad"`` / ``"0.1 x joint range"`` of a config's inverse noise; None: the strategy's."""
    sigma, unit = (config.get(f) for f in NOISE_FIELDS)
    if sigma is None or unit is None:
        return None
    return f"{_number(sigma)} " + ("x joint range" if unit == "range_ratio" else str(unit))
