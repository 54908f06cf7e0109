"""The ``sensitivity`` study's figures and findings: the paper's findings 3 and 4 at tuned noise.

``study.json`` of the study (:mod:`selftouch.experiments.sensitivity`) records the tuning and the
fresh root seeds, the grid, the scripts' values and, per ``<task>__<strategy>``, the noise chosen
on the tuning trials. From it:

- :func:`plot_sensitivity` draws, per task, exact reaches and MRE at the final checkpoint of the
  tuning trials against the inverse-model noise (log x axis), one line per strategy with its 95 %
  t-interval, the chosen noise and the scripts' values marked, and the fresh trials at the chosen
  noise (and DO, which has no inverse noise) beside them.
- :func:`sensitivity_findings` checks the paper's "DGB reaches the most taxels" and "DO brings no
  clear gain" on the FRESH trials, once with every strategy at its tuned noise and once at the
  scripts' values; the tuning trials play no part in these tests.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pandas as pd

from .analysis import mean_ci
from .compare import BASES, Draft, Rule
from .findings import dgb_most_taxels, do_no_clear_gain
from .load import Experiment, Results

__all__ = [
    "RULES",
    "sensitivity_record",
    "is_sensitivity_experiment",
    "tuning_table",
    "sensitivity_findings",
    "sensitivity_sections",
]

_TUNED_TEXT = (
    "Each strategy at its tuned inverse-model noise: per setting and strategy the noise of the "
    "grid with the highest mean test taxels reached exactly at the final checkpoint of the "
    "tuning trials (their own root seed); the test is on fresh trials (the study's seed) that "
    "played no part in the choice. DO strategies have no inverse noise (CMA-ES starts at the "
    "noise-free nearest neighbour) and run at their one configuration. "
)
_SCRIPTS_TEXT = (
    "Each strategy at the 2019 scripts' inverse-model noise (RGB 0.1 x joint range, DGB 0.05 "
    "rad), on the same fresh trials as the tuned comparison (the study's seed; they played no "
    "part in the choice). "
)

#: The sensitivity study's findings as data: the paper's findings 3 and 4, tuned and at the
#: scripts' values.
RULES: dict[str, Rule] = {
    r.id: r
    for r in (
        Rule(
            "dgb-most-taxels-tuned",
            "DGB reaches the most taxels (tuned noise)",
            "sensitivity",
            "effect",
            "best DGB minus best other strategy, test taxels reached exactly",
            _TUNED_TEXT + "Among the strategies without DO, the best DGB variant reaches more "
            "test taxels exactly than the best other strategy; one-sided Welch t-test.",
        ),
        Rule(
            "dgb-most-taxels-scripts",
            "DGB reaches the most taxels (scripts' noise)",
            "sensitivity",
            "effect",
            "best DGB minus best other strategy, test taxels reached exactly",
            _SCRIPTS_TEXT + "Among the strategies without DO, the best DGB variant reaches more "
            "test taxels exactly than the best other strategy; one-sided Welch t-test.",
        ),
        Rule(
            "do-no-clear-gain-tuned",
            "DO brings no clear gain (over X at its tuned noise)",
            "sensitivity",
            "absence",
            "X + DO minus X, test taxels reached exactly",
            _TUNED_TEXT + "X + DO against X at X's tuned noise: a clear gain is significantly "
            "more test taxels reached exactly or a significantly lower MRE (one-sided Welch "
            "t-tests; p = twice the smaller); the finding holds unless the gain is significant.",
        ),
        Rule(
            "do-no-clear-gain-scripts",
            "DO brings no clear gain (over X at the scripts' noise)",
            "sensitivity",
            "absence",
            "X + DO minus X, test taxels reached exactly",
            _SCRIPTS_TEXT + "X + DO against X: a clear gain is significantly more test taxels "
            "reached exactly or a significantly lower MRE (one-sided Welch t-tests; p = twice "
            "the smaller); the finding holds unless the gain is significant.",
        ),
    )
}

_KINDS = {"tuned": "tuned noise", "scripts": "scripts' noise"}


def sensitivity_record(results: Results) -> dict[str, Any] | None:
    """The ``sensitivity`` table of ``study.json`` once the fresh stage exists, else None."""
    record = results.study.get("sensitivity") if results.study else None
    if not isinstance(record, dict) or record.get("stage") != "fresh":
        return None
    return record


def is_sensitivity_experiment(results: Results, e: Experiment) -> bool:
    """Whether ``e`` belongs to the sensitivity study of ``results`` (tuning or fresh)."""
    record = results.study.get("sensitivity") if results.study else None
    if not isinstance(record, dict):
        return False
    return e.name in record.get("tuning", []) or e.name in record.get("fresh", [])


def _phase(record: dict[str, Any], e: Experiment) -> str:
    return "tuning" if e.name in record.get("tuning", []) else "fresh"


def _noise(e: Experiment) -> tuple[float, str] | None:
    sigma, unit = e.config.get("inverse_sigma"), e.config.get("inverse_sigma_unit")
    return None if sigma is None else (float(sigma), str(unit))


def _key(e: Experiment) -> str:
    return f"{e.task}__{e.strategy}"


def _matches(noise: tuple[float, str] | None, table: dict[str, Any] | None) -> bool:
    if noise is None or table is None:
        return False
    return bool(np.isclose(noise[0], float(table["sigma"])) and noise[1] == table["unit"])


def _noise_text(noise: tuple[float, str] | dict[str, Any]) -> str:
    if isinstance(noise, dict):
        noise = (float(noise["sigma"]), str(noise["unit"]))
    return f"{noise[0]:g} rad" if noise[1] == "rad" else f"{noise[0]:g} x joint range"


def _view(results: Results, record: dict[str, Any], kind: str) -> tuple[Results, dict[str, str]]:
    """The fresh experiments at each strategy's tuned (or scripts') noise, plus DO, with each
    task's setting renamed ``<task>@<kind>``; and per task the noises used, in words."""
    chosen = record.get("choice", {})
    scripts = record.get("scripts", {})
    kept: list[Experiment] = []
    noises: dict[str, list[str]] = {}
    for e in results.experiments:
        if not is_sensitivity_experiment(results, e) or _phase(record, e) != "fresh":
            continue
        noise = _noise(e)
        if e.is_direct_optimization:
            pick = noise is None
        else:
            table = chosen.get(_key(e), {}) if kind == "tuned" else scripts.get(e.strategy)
            pick = _matches(noise, table)
            if pick and noise is not None:
                noises.setdefault(e.task, []).append(f"{e.strategy_label} {_noise_text(noise)}")
        if pick:
            kept.append(
                dataclasses.replace(
                    e,
                    setting=f"{e.task}@{kind}",
                    setting_label=f"{e.task_label}; {_KINDS[kind]}",
                    variant={},
                )
            )
    kept = [_as_paired(e, kept) for e in kept]
    names = {e.name: e.setting for e in kept}

    def rename(frame: pd.DataFrame) -> pd.DataFrame:
        if frame.empty:
            return frame
        frame = frame[frame["experiment"].isin(list(names))]
        return frame.assign(setting=frame["experiment"].map(names))

    view = dataclasses.replace(
        results,
        experiments=kept,
        metrics=rename(results.metrics),
        tests=rename(results.tests),
    )
    return view, {task: ", ".join(v) for task, v in noises.items()}


def _as_paired(e: Experiment, kept: list[Experiment]) -> Experiment:
    """A DO experiment with the inverse noise of its X in ``kept`` (DO does not use it), so that
    finding 4 pairs X + DO with X at X's tuned noise."""
    if not e.is_direct_optimization:
        return e

    def rest(x: Experiment) -> dict[str, Any]:
        return {k: v for k, v in x.without_do.items() if k != "inverse"}

    for x in kept:
        if not x.is_direct_optimization and rest(x) == rest(e):
            config = {**e.strategy_config, "inverse": x.strategy_config.get("inverse")}
            return dataclasses.replace(e, strategy_config=config)
    return e


def _relabel(draft: Draft, kind: str, noises: str) -> Draft:
    rule = RULES[f"{draft.rule.id}-{kind}"]
    group = draft.group.split(": ")[0] if rule.id.startswith("do-") else draft.group
    pair = draft.group[len(group) :]
    label = f"{group}; {_KINDS[kind]}{pair}"
    if " vs " in pair:  # finding 4: only X's noise
        base = pair.rsplit(" vs ", 1)[1]
        noises = ", ".join(n for n in noises.split(", ") if n.rsplit(" ", 2)[0].startswith(base))
    where = "chosen on tuning seeds" if kind == "tuned" else "the scripts' values"
    evidence = draft.evidence + (f"; noise ({where}): {noises}" if noises else "")
    return dataclasses.replace(
        draft, rule=rule, setting=label, group=label, variant=_KINDS[kind], evidence=evidence
    )


def sensitivity_findings(results: Results) -> list[Draft]:
    """Findings 3 and 4 on the fresh trials, at tuned noise and at the scripts' values."""
    record = sensitivity_record(results)
    if record is None:
        return []
    drafts: list[Draft] = []
    for kind in ("tuned", "scripts"):
        view, noises = _view(results, record, kind)
        for setting in view.settings:
            task = setting.rsplit("@", 1)[0]
            for basis in BASES:
                for func in (dgb_most_taxels, do_no_clear_gain):
                    drafts.extend(
                        _relabel(d, kind, noises.get(task, "")) for d in func(view, setting, basis)
                    )
    return drafts


# --------------------------------------------------------------------------------------------------
# figures


def _range_equivalent(e: Experiment, ratio: float) -> float:
    """``ratio`` x joint range in rad, averaged over the arm's joints (for the x axis)."""
    low, high = e.space.get("joint_low"), e.space.get("joint_high")
    if not low or not high:
        return float("nan")
    return float(ratio * np.mean(np.asarray(high, float) - np.asarray(low, float)))


def _finals(results: Results, e: Experiment) -> pd.DataFrame:
    m = results.metrics[results.metrics["experiment"] == e.name]
    return m[m["iteration"] == m.groupby("trial")["iteration"].transform("max")]


def tuning_table(results: Results) -> pd.DataFrame:
    """Per sensitivity experiment: task, strategy, phase, noise (sigma, unit, x in rad), and mean
    and 95 % t-interval of exact reaches and MRE at the final checkpoint."""
    record = results.study.get("sensitivity") if results.study else None
    rows = []
    if not isinstance(record, dict):
        return pd.DataFrame()
    for e in results.experiments:
        if not is_sensitivity_experiment(results, e):
            continue
        noise = _noise(e)
        final = _finals(results, e)
        exact = mean_ci(final["reached_exact"].to_numpy(float))
        mre = mean_ci(final["mre_cm"].to_numpy(float))
        if noise is None:
            x = float("nan")
        elif noise[1] == "rad":
            x = noise[0]
        else:
            x = _range_equivalent(e, noise[0])
        rows.append(
            {
                "experiment": e.name,
                "task": e.task,
                "task_label": e.task_label,
                "strategy": e.strategy,
                "strategy_label": e.strategy_label,
                "phase": _phase(record, e),
                "sigma": np.nan if noise is None else noise[0],
                "unit": None if noise is None else noise[1],
                "x": x,
                "exact": exact.mean,
                "exact_lo": exact.low,
                "exact_hi": exact.high,
                "mre": mre.mean,
                "mre_lo": mre.low,
                "mre_hi": mre.high,
                "n": exact.n,
            }
        )
    return pd.DataFrame(rows)


def _ci_text(mid: float, lo: float, hi: float, nd: int) -> str:
    if not np.isfinite(mid):
        return "n/a"
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return f"{mid:.{nd}f}"
    return f"{mid:.{nd}f} [{lo:.{nd}f}, {hi:.{nd}f}]"


def _notes(results: Results, task: str) -> list[str]:
    notes: dict[str, None] = {}
    for e in results.experiments:
        if e.task == task:
            notes.update(dict.fromkeys(e.notes))
    return list(notes)


def sensitivity_sections(results: Results) -> list[dict[str, Any]]:
    """The report's sections of a sensitivity study, one per task: the tuning and fresh means per
    noise, the choice, Welch tests at the tuned noise (fresh trials) and the figure's stem."""
    from .tables import strategy_tests

    record = sensitivity_record(results)
    if record is None:
        return []
    table = tuning_table(results)
    choice = record.get("choice", {})
    tuned, _ = _view(results, record, "tuned")
    out = []
    for task, rows in table.groupby("task", sort=False):
        body = []
        for r in rows.sort_values(
            ["phase", "strategy", "unit", "sigma"], ascending=[False, True, True, True]
        ).itertuples():
            swept = isinstance(r.unit, str)  # DO has no inverse noise
            noise = _noise_text((float(r.sigma), str(r.unit))) if swept else "none (DO)"
            picked = choice.get(f"{task}__{r.strategy}")
            chosen = swept and _matches((float(r.sigma), str(r.unit)), picked)
            body.append(
                [
                    str(r.strategy_label),
                    "tuning" if r.phase == "tuning" else "fresh",
                    noise + (" (chosen)" if chosen else ""),
                    str(r.n),
                    _ci_text(r.exact, r.exact_lo, r.exact_hi, 1),
                    _ci_text(r.mre, r.mre_lo, r.mre_hi, 2),
                ]
            )
        head = [
            "strategy",
            "seeds",
            "inverse noise",
            "trials",
            "exact [95 % CI]",
            "MRE cm [95 % CI]",
        ]
        label = str(rows["task_label"].iloc[0])
        out.append(
            {
                "anchor": "sensitivity-" + "".join(ch if ch.isalnum() else "-" for ch in str(task)),
                "title": f"Sensitivity: {label}",
                "notes": _notes(results, str(task)),
                "intro": (
                    f"Final checkpoint per strategy and inverse-model noise: tuning trials (root "
                    f"seed {record.get('tuning_seed')}) choose each strategy's noise (the highest "
                    f"mean exact reaches; marked chosen); the fresh trials (root seed "
                    f"{record.get('fresh_seed')}) played no part in the choice and are the ones the "
                    f"findings test. Mean and 95 % t-interval over trials. The Welch tests below are "
                    f"on the fresh trials at the tuned noise."
                ),
                "summary": {"head": head, "rows": body, "n_text": 3},
                "tests": strategy_tests(tuned, f"{task}@tuned"),
                "figure": f"sensitivity_{task}",
            }
        )
    return out
