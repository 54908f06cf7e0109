"""The ablation studies' findings: equal inverse noise, execution (motor) noise, collision rule.

Experiments are grouped by their config fields (``experiment.json``), never by their names:

- ``study noise`` sets ``inverse_sigma`` / ``inverse_sigma_unit`` for every strategy; at each
  noise level DGB is compared with RGB (:func:`noise_dgb_vs_rgb`).
- ``study motor-noise`` varies ``motor_noise``; per task and strategy the exact rate is tested for
  a fall with the noise (:func:`motor_noise_lowers_exact_rate`). The paper's findings are also
  checked at every level (:func:`selftouch.plots.verdicts.paper_findings`), which shows whether
  each verdict still holds there.
- ``study collisions`` varies ``collisions``; per task and strategy the original's hand-only rule
  is compared with every link colliding (:func:`collisions_hand_vs_all`).
- ``study do-noise`` adds DGB 32x32 exploring with CMA-ES's initial step (0.2 rad) beside DGB and
  DGB + DO: whether DO's gain at equal movements is its optimisation or its wider search
  (:func:`do_gain_vs_wide_dgb`).
- ``study rl`` trains deep-RL strategies (SAC + HER, PPO) beside goal babbling on the same
  movement budget; per setting each goal-babbling strategy is compared with each RL one at equal
  movements (:func:`goal_babbling_vs_rl`): the paper's conjecture that RL "would be insufficient".
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence

import numpy as np

from .analysis import spearman_test, welch_test
from .compare import BASES, Draft, Rule, Samples, fmt_p, make_draft, samples
from .labels import setting_label
from .load import STRATEGY_OVERRIDES, Experiment, Results

__all__ = [
    "RULES",
    "noise_dgb_vs_rgb",
    "motor_noise_lowers_exact_rate",
    "collisions_hand_vs_all",
    "goal_babbling_vs_rl",
    "do_gain_vs_wide_dgb",
    "ablation_findings",
    "is_strategy_variant",
]

RULES: dict[str, Rule] = {
    r.id: r
    for r in (
        Rule(
            "noise-dgb-vs-rgb",
            "At equal inverse noise, DGB reaches more taxels than RGB",
            "noise",
            "effect",
            "DGB minus RGB, test taxels reached exactly",
            "In a setting where every strategy explores with the same inverse-model noise "
            "(inverse_sigma and inverse_sigma_unit set in the config), each DGB variant reaches "
            "more test taxels exactly than RGB; one-sided Welch t-test.",
        ),
        Rule(
            "motor-noise-lowers-exact-rate",
            "Execution noise lowers the exact rate",
            "motor-noise",
            "effect",
            "Spearman rho of a trial's exact rate against motor_noise",
            "Per task and strategy, over the experiments that differ only in motor_noise, a "
            "trial's exact rate (fraction of evaluation tries touching the target taxel itself) "
            "falls with the execution noise (Spearman rho < 0 over all trials, one-sided).",
        ),
        Rule(
            "collisions-hand-vs-all",
            "The original's hand-only collision rule reaches more taxels than 'all'",
            "collisions",
            "effect",
            "hand minus all, test taxels reached exactly",
            "Per task and strategy, the experiment with collisions = 'hand' (only the hand, pen "
            "and wrist casing collide, as in the original) reaches more test taxels exactly than "
            "the one with collisions = 'all'; one-sided Welch t-test.",
        ),
        Rule(
            "do-gain-vs-wide-dgb",
            "DGB + DO gains nothing over DGB that explores as widely",
            "do-noise",
            "absence",
            "DGB + DO minus the wide DGB, test taxels reached exactly",
            "Per task, DGB + DO against DGB without DO whose inverse-model noise is set "
            "(inverse_sigma: the do-noise study sets it to CMA-ES's initial step, 0.2 rad), at "
            "equal movements on the body: a clear gain is significantly more test taxels reached "
            "exactly (one-sided Welch t-test); the finding holds unless the gain is significant. "
            "Checked on the movements basis only (DO makes about 10 movements an iteration).",
        ),
        Rule(
            "goal-babbling-vs-rl",
            "At equal movements, goal babbling reaches more taxels than deep RL",
            "rl",
            "effect",
            "goal babbling minus RL, test taxels reached exactly",
            "Per setting, each goal-babbling strategy (RGB, DGB) reaches more test taxels exactly "
            "than each deep-RL strategy (SAC + HER, PPO) trained on the same body for the same "
            "number of movements (an RL env step is one movement), both evaluated the same way; "
            "one-sided Welch t-test. Checked on the movements basis only: an RL step is one "
            "movement, so both bases coincide.",
        ),
    )
}


def _draft(
    rule_id: str,
    setting: str,
    key: str,
    basis: str,
    s: Samples,
    stat: float,
    p: float,
    support: bool,
    n: int,
    evidence: str,
    exps: Sequence[Experiment],
) -> Draft:
    return make_draft(RULES[rule_id], setting, key, basis, s, stat, p, support, n, evidence, exps)


def noise_dgb_vs_rgb(results: Results, setting: str, basis: str) -> list[Draft]:
    """Each DGB variant against RGB in a setting where every strategy has the same inverse noise."""
    exps = [e for e in results.experiments_of(setting) if not e.is_direct_optimization]
    if not exps or exps[0].config.get("inverse_sigma") is None:
        return []
    rgb = next((e for e in exps if e.is_rgb), None)
    out = []
    for d in (e for e in exps if e.is_dgb):
        if rgb is None:
            break
        s = samples(results, [d, rgb], "reached_exact", basis)
        if not s.comparable:
            continue
        t = welch_test(s[d.name], s[rgb.name], alternative="greater")
        mre = samples(results, [d, rgb], "mre_cm", basis, movements=s.movements)
        evidence = (
            f"exact {d.strategy_label} {s.mean(d.name):.1f} vs RGB {s.mean(rgb.name):.1f}; MRE "
            f"{mre.mean(d.name):.2f} vs {mre.mean(rgb.name):.2f} cm"
        )
        n = min(s.n(d.name), s.n(rgb.name))
        out.append(
            _draft(
                "noise-dgb-vs-rgb",
                f"{d.task_label}: {d.strategy_label} vs RGB",
                setting,
                basis,
                s,
                t.effect,
                t.p,
                t.effect > 0,
                n,
                evidence,
                [d, rgb],
            )
        )
    return out


def _groups(results: Results, field: str) -> dict[tuple, list[Experiment]]:
    """Experiments that differ only in ``field``, grouped by task, strategy and the rest."""
    groups: dict[tuple, list[Experiment]] = defaultdict(list)
    for e in results.experiments:
        if field not in e.variant:
            continue
        rest = tuple(sorted((k, repr(v)) for k, v in e.variant.items() if k != field))
        groups[(e.task, e.strategy, rest)].append(e)
    return {k: v for k, v in groups.items() if len({repr(e.variant[field]) for e in v}) > 1}


def _group_label(e: Experiment, field: str) -> str:
    rest = {k: v for k, v in e.variant.items() if k != field}
    return setting_label(e.config, rest) + f": {e.strategy_label}"


def motor_noise_lowers_exact_rate(results: Results, basis: str) -> list[Draft]:
    """Per task and strategy: Spearman correlation of each trial's exact rate with the motor noise."""
    out = []
    for key, exps in _groups(results, "motor_noise").items():
        exps = sorted(exps, key=lambda e: float(e.variant["motor_noise"]))
        s = samples(results, exps, "exact_rate", basis)
        if not s.comparable:
            continue
        mre = samples(results, exps, "mre_cm", basis, movements=s.movements)
        noise = np.concatenate(
            [np.full(len(s[e.name]), float(e.variant["motor_noise"])) for e in exps]
        )
        rate = np.concatenate([s[e.name] for e in exps])
        t = spearman_test(noise, rate, alternative="less")
        levels = " / ".join(f"{float(e.variant['motor_noise']):g}" for e in exps)
        evidence = (
            f"exact rate {' / '.join(f'{s.mean(e.name):.2f}' for e in exps)} and MRE "
            f"{' / '.join(f'{mre.mean(e.name):.2f}' for e in exps)} cm at motor noise {levels} rad"
        )
        n = min(s.n(e.name) for e in exps)
        out.append(
            _draft(
                "motor-noise-lowers-exact-rate",
                _group_label(exps[0], "motor_noise"),
                "/".join(map(str, key)),
                basis,
                s,
                t.statistic,
                t.p,
                bool(t.statistic < 0),
                n,
                evidence,
                exps,
            )
        )
    return out


def collisions_hand_vs_all(results: Results, basis: str) -> list[Draft]:
    """Per task and strategy: the hand-only collision rule against every link colliding."""
    out = []
    for key, exps in _groups(results, "collisions").items():
        hand = next((e for e in exps if e.variant["collisions"] == "hand"), None)
        every = next((e for e in exps if e.variant["collisions"] == "all"), None)
        if hand is None or every is None:
            continue
        s = samples(results, [hand, every], "reached_exact", basis)
        if not s.comparable:
            continue
        t = welch_test(s[hand.name], s[every.name], alternative="greater")
        rate = samples(results, [hand, every], "exact_rate", basis, movements=s.movements)
        evidence = (
            f"exact hand {s.mean(hand.name):.1f} vs all {s.mean(every.name):.1f} (exact rate "
            f"{rate.mean(hand.name):.2f} vs {rate.mean(every.name):.2f}, p {fmt_p(t.p)} raw)"
        )
        n = min(s.n(hand.name), s.n(every.name))
        out.append(
            _draft(
                "collisions-hand-vs-all",
                _group_label(hand, "collisions"),
                "/".join(map(str, key)),
                basis,
                s,
                t.effect,
                t.p,
                t.effect > 0,
                n,
                evidence,
                [hand, every],
            )
        )
    return out


def _cm(value: float) -> str:
    """An MRE in cm, or ``n/a (none reached)`` when no target was reached."""
    return f"{value:.2f}" if np.isfinite(value) else "n/a (none reached)"


def _more_exact_at_equal_movements(
    results: Results,
    rule_id: str,
    label: str,
    key: str,
    a: Experiment,
    b: Experiment,
    names: tuple[str, str],
) -> Draft | None:
    """``a`` reaches more test taxels exactly than ``b`` at equal movements (one-sided Welch)."""
    s = samples(results, [a, b], "reached_exact", "movements")
    if not s.comparable:
        return None
    t = welch_test(s[a.name], s[b.name], alternative="greater")
    mre = samples(results, [a, b], "mre_cm", "movements", movements=s.movements)
    evidence = (
        f"exact {names[0]} {s.mean(a.name):.1f} vs {names[1]} {s.mean(b.name):.1f}; MRE "
        f"{_cm(mre.mean(a.name))} vs {_cm(mre.mean(b.name))} cm"
    )
    n = min(s.n(a.name), s.n(b.name))
    return _draft(
        rule_id, label, key, "movements", s, t.effect, t.p, t.effect > 0, n, evidence, [a, b]
    )


def goal_babbling_vs_rl(results: Results, setting: str) -> list[Draft]:
    """Each goal-babbling strategy against each RL strategy of a setting, at equal movements."""
    exps = results.experiments_of(setting)
    drafts = (
        _more_exact_at_equal_movements(
            results,
            "goal-babbling-vs-rl",
            f"{g.task_label}: {g.strategy_label} vs {r.strategy_label}",
            setting,
            g,
            r,
            (g.strategy_label, r.strategy_label),
        )
        for g in exps
        if g.is_goal_babbling
        for r in exps
        if r.is_rl
    )
    return [d for d in drafts if d is not None]


_INVERSE = ("inverse_sigma", "inverse_sigma_unit")


def _without_inverse(variant: dict) -> dict:
    return {k: v for k, v in variant.items() if k not in _INVERSE}


def do_gain_vs_wide_dgb(results: Results) -> list[Draft]:
    """DGB + DO against DGB with a set (wider) inverse noise, per task, at equal movements."""
    out = []
    for d in results.experiments:
        if not (d.is_dgb and d.is_direct_optimization) or is_strategy_variant(d):
            continue
        for w in results.experiments:
            wide = w.is_dgb and not w.is_direct_optimization and w.task == d.task
            if not wide or w.config.get("inverse_sigma") is None:
                continue
            if _without_inverse(w.variant) != _without_inverse(d.variant):
                continue  # another body or study variant
            sigma = f"{float(w.config['inverse_sigma']):g} {w.config.get('inverse_sigma_unit')}"
            draft = _more_exact_at_equal_movements(
                results,
                "do-gain-vs-wide-dgb",
                f"{d.task_label}: {d.strategy_label} vs {w.strategy_label} (noise {sigma})",
                f"{d.setting}/{w.setting}",
                d,
                w,
                (d.strategy_label, f"{w.strategy_label} at inverse noise {sigma}"),
            )
            if draft is not None:
                out.append(draft)
    return out


def ablation_findings(results: Results) -> list[Draft]:
    """Every ablation finding the results allow, on both bases."""
    drafts: list[Draft] = [*do_gain_vs_wide_dgb(results)]
    for setting in results.settings:
        drafts.extend(goal_babbling_vs_rl(results, setting))
    for basis in BASES:
        for setting in results.settings:
            drafts.extend(noise_dgb_vs_rgb(results, setting, basis))
    for basis in BASES:
        drafts.extend(motor_noise_lowers_exact_rate(results, basis))
        drafts.extend(collisions_hand_vs_all(results, basis))
    return drafts


def is_strategy_variant(experiment: Experiment) -> bool:
    """Whether the experiment overrides a strategy parameter (so it is not the paper's strategy)."""
    return any(experiment.config.get(f) is not None for f in STRATEGY_OVERRIDES)
