"""The findings on hand-made results whose verdicts are known: each one can hold or fail."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from synthetic_results import BASE_CONFIG, UNREACHABLE_TORSO, lowres_torso_taxels

from selftouch.plots import all_findings, load_results
from selftouch.plots.analysis import holm
from selftouch.plots.compare import COMMON_RULE, MIN_TRIALS, VERDICTS
from selftouch.plots.findings import RULES
from selftouch.plots.labels import FAST_MODE_NOTE, STAND_IN_TEST_SETS
from selftouch.plots.report import findings_json


def exp(
    strategy: str,
    *,
    part: str = "torso",
    resolution: str = "low",
    moves: int = 1,
    rates: list[float] | None = None,
    **final: list[float],
) -> dict[str, Any]:
    """One hand-made experiment: ``final`` column -> one value per trial."""
    config = {k: final.pop(k) for k in list(final) if k in BASE_CONFIG}
    spec: dict[str, Any] = {
        "strategy": strategy,
        "part": part,
        "resolution": resolution,
        "moves": moves,
        "final": final,
        **config,
    }
    if rates is not None:
        spec["rates"] = rates
        spec.setdefault("eval_repeats", 20)  # fine enough to resolve the rates
    return spec


def find(findings, rule_id: str, basis: str = "iterations", setting: str | None = None):
    rows = [f for f in findings if f.id == rule_id and f.basis == basis]
    if setting is not None:
        rows = [f for f in rows if setting in f.setting]
    assert len(rows) == 1, [(f.id, f.setting, f.basis) for f in rows]
    return rows[0]


FEW = [4.0, 6.0, 5.0, 3.0, 7.0]  # touches of RMB in 1000 iterations
MANY = [300.0, 320.0, 310.0, 290.0, 305.0]


def test_rmb_and_goal_babbling_touches(tmp_path: Path, make_handmade) -> None:
    paper = make_handmade(
        tmp_path / "a",
        {
            "t__rmb": exp("rmb", cumulative_touches=FEW),
            "t__rgb": exp("rgb", cumulative_touches=MANY),
        },
    )
    f = all_findings(load_results(paper))
    rmb = find(f, "rmb-few-touches")
    assert rmb.verdict == "holds" and rmb.statistic == pytest.approx(0.5)
    assert rmb.n == 5 and rmb.p < 0.05 and rmb.p >= rmb.p_raw
    more = find(f, "goal-more-touches")
    assert more.verdict == "holds" and more.statistic == pytest.approx(305 / 5)
    # one movement per iteration: the equal-movements comparison is the same one, reported once
    assert rmb.compared_at == "iteration 1000 = 1000 movements"
    assert not [x for x in f if x.basis == "movements"]
    # the verdicts follow the data: RMB touching as often as RGB
    flipped = make_handmade(
        tmp_path / "b",
        {
            "t__rmb": exp("rmb", cumulative_touches=MANY),
            "t__rgb": exp("rgb", cumulative_touches=[200.0, 210.0, 190.0, 205.0, 195.0]),
        },
    )
    g = all_findings(load_results(flipped))
    assert find(g, "rmb-few-touches").verdict == "does not hold"
    assert find(g, "goal-more-touches").verdict == "does not hold"


@pytest.mark.slow
def test_dgb_most_taxels_and_mre_on_high_res(tmp_path: Path, make_handmade) -> None:
    high = {"resolution": "high"}
    study = make_handmade(
        tmp_path / "a",
        {
            "lo__rgb": exp("rgb", reached_exact=[10.0, 11, 12, 9, 10]),
            "lo__dgb": exp("dgb-32x32", reached_exact=[20.0, 21, 19, 22, 20]),
            "hi__rgb": exp(
                "rgb",
                **high,
                reached_exact=[12.0, 11, 12, 13, 12],
                mre_cm=[0.50, 0.55, 0.60, 0.52, 0.58],
            ),
            "hi__dgb": exp(
                "dgb-32x32",
                **high,
                reached_exact=[11.0, 12, 11, 13, 12],
                mre_cm=[0.20, 0.25, 0.22, 0.21, 0.24],
            ),
        },
    )
    f = all_findings(load_results(study))
    assert find(f, "dgb-most-taxels", setting="low-res").verdict == "holds"
    assert find(f, "dgb-most-taxels", setting="low-res").statistic == pytest.approx(10.0)
    assert find(f, "dgb-most-taxels", setting="high-res").verdict == "does not hold"
    mre = find(f, "dgb-lowest-mre-high-res")  # exactly one: only the high-res setting has it
    assert mre.verdict == "holds" and mre.statistic == pytest.approx(0.224 - 0.55)
    assert "high-res" in mre.setting


@pytest.mark.slow
def test_do_gain_per_iteration_vanishes_at_equal_movements(tmp_path: Path, make_handmade) -> None:
    # RGB + DO reaches many more taxels at iteration 1000, but makes 10 movements per iteration:
    # at RGB's 1000 movements it has made only 100 iterations.
    study = make_handmade(
        tmp_path / "a",
        {
            "t__rgb": exp(
                "rgb", reached_exact=[10.0, 11, 12, 9, 10], mre_cm=[1.0, 1.1, 0.9, 1.0, 1.05]
            ),
            "t__rgb-do": exp(
                "rgb-do",
                moves=10,
                reached_exact=[20.0, 21, 19, 22, 20],
                mre_cm=[1.0, 1.1, 0.9, 1.0, 1.05],
            ),
        },
    )
    f = all_findings(load_results(study))
    per_it = find(f, "do-no-clear-gain", "iterations")
    assert per_it.verdict == "does not hold" and per_it.statistic == pytest.approx(10.0)
    assert "10.0x the movements" in per_it.evidence
    per_mov = find(f, "do-no-clear-gain", "movements")
    assert per_mov.compared_at == "1000 movements"
    assert per_mov.verdict == "holds"  # 2.0 exact (10 % of 20) against RGB's 10.4
    assert per_mov.statistic == pytest.approx(2.04 - 10.4)
    # no gain at all: holds on both bases
    same = make_handmade(
        tmp_path / "b",
        {
            "t__rgb": exp("rgb", reached_exact=[10.0, 11, 12, 9, 10]),
            "t__rgb-do": exp("rgb-do", reached_exact=[10.0, 12, 11, 9, 10]),
        },
    )
    g = all_findings(load_results(same))
    assert find(g, "do-no-clear-gain").verdict == "holds"


def test_do_without_common_movement_count_is_not_comparable(tmp_path: Path, make_handmade) -> None:
    study = make_handmade(
        tmp_path / "a",
        {
            "t__rgb": exp("rgb", reached_exact=[10.0, 11, 12, 9, 10]),
            "t__rgb-do": exp("rgb-do", moves=11, reached_exact=[20.0, 21, 19, 22, 20]),
        },
    )
    row = find(all_findings(load_results(study)), "do-no-clear-gain", "movements")
    assert row.verdict == "not comparable" and math.isnan(row.p)
    assert "first checkpoint is at 1100 movements, after RGB's last at 1000" in row.evidence


@pytest.mark.slow
def test_head_better_than_torso(tmp_path: Path, make_handmade) -> None:
    study = make_handmade(
        tmp_path / "a",
        {
            "torso__rgb": exp("rgb", exact_rate=[0.40, 0.42, 0.38, 0.41, 0.39]),
            "head__rgb": exp("rgb", part="head", exact_rate=[0.80, 0.78, 0.82, 0.79, 0.81]),
            "torso__dgb": exp("dgb-32x32", exact_rate=[0.60, 0.62, 0.58, 0.61, 0.59]),
            "head__dgb": exp("dgb-32x32", part="head", exact_rate=[0.50, 0.52, 0.48, 0.51, 0.49]),
        },
    )
    f = all_findings(load_results(study))
    rgb = find(f, "head-better-than-torso", setting="RGB")
    assert rgb.verdict == "holds" and rgb.statistic == pytest.approx(0.4)
    assert rgb.setting == "right hand \u2192 head vs torso, low-res: RGB"
    assert find(f, "head-better-than-torso", setting="DGB").verdict == "does not hold"


def _rates_by_side(sign: float) -> list[float]:
    u = np.abs(lowres_torso_taxels()[:, 0])
    return list(np.clip(0.5 + sign * 0.4 * (u / u.max() - 0.5), 0, 1))


@pytest.mark.slow
def test_sides_hardest_leaves_out_unreachable_taxels(tmp_path: Path, make_handmade) -> None:
    final = {"cumulative_touches": MANY}
    study = make_handmade(tmp_path / "a", {"t__rgb": exp("rgb", rates=_rates_by_side(-1), **final)})
    row = find(all_findings(load_results(study)), "sides-hardest")
    assert row.verdict == "holds" and row.statistic < -0.8
    assert "over 23 taxels" in row.evidence  # the 2 unreachable taxels are left out ...
    assert (
        f"never touched (reachability table): taxels {UNREACHABLE_TORSO[0]} (|u| 5.0 cm)"
        in row.evidence
    )
    # the outer columns easiest: does not hold
    easy = make_handmade(tmp_path / "b", {"t__rgb": exp("rgb", rates=_rates_by_side(+1), **final)})
    assert find(all_findings(load_results(easy)), "sides-hardest").verdict == "does not hold"
    # unreachable outer taxels (rate 0) with every other taxel alike: a geometric
    # impossibility, not a learning difficulty; counted blindly they would make the finding hold
    flat = [0.5] * 25
    for i in UNREACHABLE_TORSO:
        flat[i] = 0.0
    flat_study = make_handmade(tmp_path / "c", {"t__rgb": exp("rgb", rates=flat, **final)})
    row = find(all_findings(load_results(flat_study)), "sides-hardest")
    assert row.verdict == "does not hold" and "over 23 taxels" in row.evidence
    blind = make_handmade(
        tmp_path / "d",
        {"t__rgb": {**exp("rgb", rates=flat, **final), "reachable": [None] * 25}},
    )
    row = find(all_findings(load_results(blind)), "sides-hardest")
    assert row.verdict.startswith("holds") and row.statistic < 0
    assert "reachability unknown" in row.evidence


def test_too_few_trials_below_five(tmp_path: Path, make_handmade) -> None:
    study = make_handmade(
        tmp_path / "a",
        {
            "t__rmb": exp("rmb", cumulative_touches=FEW[: MIN_TRIALS - 1]),
            "t__rgb": exp("rgb", cumulative_touches=MANY[: MIN_TRIALS - 1]),
        },
    )
    f = all_findings(load_results(study))
    assert f and {x.verdict for x in f} == {"too few trials"}
    row = find(f, "rmb-few-touches")
    assert row.n == MIN_TRIALS - 1 and math.isnan(row.p) and row.p_raw < 0.05


def test_holm_against_a_hand_computation() -> None:
    got = holm([0.01, 0.04, 0.03, 0.005])
    np.testing.assert_allclose(got, [0.03, 0.06, 0.06, 0.02])
    got = holm([np.nan, 0.01, 0.04, 0.9])
    assert np.isnan(got[0])
    np.testing.assert_allclose(got[1:], [0.03, 0.08, 0.9])
    np.testing.assert_allclose(holm([0.5, 0.6]), [1.0, 1.0])


def test_findings_are_holm_corrected_together(tmp_path: Path, make_handmade) -> None:
    study = make_handmade(
        tmp_path / "a",
        {
            "t__rmb": exp("rmb", cumulative_touches=FEW, reached_exact=[1.0, 2, 1, 0, 1]),
            "t__rgb": exp("rgb", cumulative_touches=MANY, reached_exact=[10.0, 11, 12, 9, 10]),
            "t__dgb": exp(
                "dgb-32x32", cumulative_touches=MANY, reached_exact=[11.0, 10, 12, 10, 12]
            ),
        },
    )
    f = all_findings(load_results(study))
    testable = [x for x in f if x.verdict not in ("too few trials", "not comparable")]
    np.testing.assert_allclose([x.p for x in testable], holm([x.p_raw for x in testable]))
    assert len({(x.id, x.setting, x.basis) for x in f}) == len(f)  # each comparison counted once
    weak = find(f, "dgb-most-taxels")
    assert weak.verdict == "holds (not significant)" and weak.p >= weak.p_raw
    assert all(COMMON_RULE in x.rule for x in f)


def test_json_schema_and_fast_mode_note(tmp_path: Path, make_handmade) -> None:
    fast = {"mode": "fast"}
    study = make_handmade(
        tmp_path / "a",
        {
            "t__rmb": exp("rmb", cumulative_touches=FEW, **fast),
            "t__rgb": exp("rgb", cumulative_touches=MANY, **fast),
            "h__rmb": exp("rmb", part="head", resolution="high", cumulative_touches=FEW, **fast),
            "h__rgb": exp("rgb", part="head", resolution="high", cumulative_touches=MANY, **fast),
        },
    )
    records = json.loads(findings_json(load_results(study)))
    assert isinstance(records, list) and records
    keys = {
        "finding",
        "setting",
        "verdict",
        "rule",
        "statistic",
        "p",
        "p_raw",
        "n",
        "basis",
        "compared_at",
        "evidence",
        "notes",
        "id",
        "source",
        "group",
        "variant",
        "statistic_name",
    }
    for rec in records:
        assert set(rec) == keys
        assert rec["verdict"] in VERDICTS and rec["basis"] in ("iterations", "movements")
        assert isinstance(rec["n"], int) and isinstance(rec["rule"], str) and rec["rule"]
        assert rec["p"] is None or 0 <= rec["p"] <= 1
        assert rec["p_raw"] is None or 0 <= rec["p_raw"] <= 1
        assert FAST_MODE_NOTE in rec["notes"]  # every finding says it is a stand-in
    assert {r["id"] for r in records} <= set(RULES) | {"noise-dgb-vs-rgb"}
    head = [r for r in records if "head" in r["setting"]]
    assert head and all(STAND_IN_TEST_SETS[("head", "high")] in r["notes"] for r in head)


def _ablation(tmp_path: Path, make_handmade, field: str, levels: list[Any], values) -> Path:
    spec = {}
    for strategy in ("rgb", "dgb-32x32"):
        for level, vals in zip(levels, values[strategy], strict=True):
            spec[f"t__{strategy}@{field}{level}"] = {**exp(strategy, **vals), field: level}
    return make_handmade(tmp_path, spec)


def test_noise_study_compares_dgb_with_rgb_at_equal_noise(tmp_path: Path, make_handmade) -> None:
    spec = {}
    exact = {
        ("rgb", 0.05): [10.0, 11, 12, 9, 10],
        ("dgb-32x32", 0.05): [15.0, 16, 14, 15, 16],
        ("rgb", 0.1): [14.0, 15, 13, 14, 15],
        ("dgb-32x32", 0.1): [10.0, 9, 11, 10, 10],
    }
    for (strategy, sigma), values in exact.items():
        unit = "rad" if sigma == 0.05 else "range_ratio"
        spec[f"t__{strategy}@{sigma}"] = {
            **exp(strategy, reached_exact=values),
            "inverse_sigma": sigma,
            "inverse_sigma_unit": unit,
        }
    f = all_findings(load_results(make_handmade(tmp_path, spec)))
    rows = [x for x in f if x.id == "noise-dgb-vs-rgb" and x.basis == "iterations"]
    by = {x.variant: x for x in rows}
    assert set(by) == {"inverse noise 0.05 rad", "inverse noise 0.1 x joint range"}
    assert by["inverse noise 0.05 rad"].verdict == "holds"
    assert by["inverse noise 0.1 x joint range"].verdict == "does not hold"
    assert not [x for x in f if x.source == "paper"]  # not the paper's strategies: no paper rows


@pytest.mark.slow
def test_motor_noise_and_collision_studies(tmp_path: Path, make_handmade) -> None:
    falling = [
        {"exact_rate": [r + d for d in (0.0, 0.01, -0.01, 0.02, -0.02)]}
        for r in (0.8, 0.6, 0.4, 0.2)
    ]
    flat = [{"exact_rate": [0.5 + d for d in (0.0, 0.01, -0.01, 0.02, -0.02)]} for _ in range(4)]
    study = _ablation(
        tmp_path / "m",
        make_handmade,
        "motor_noise",
        [0.0, 0.005, 0.01, 0.02],
        {"rgb": falling, "dgb-32x32": flat},
    )
    f = all_findings(load_results(study))
    rows = {
        x.setting.split(": ")[-1]: x
        for x in f
        if x.id == "motor-noise-lowers-exact-rate" and x.basis == "iterations"
    }
    assert rows["RGB"].verdict == "holds" and rows["RGB"].statistic < -0.9
    assert rows["DGB 32x32"].verdict == "does not hold"
    assert "0.80 / 0.60 / 0.40 / 0.20" in rows["RGB"].evidence
    # the paper's findings are checked again at every level (the robustness table's rows)
    levels = {x.variant for x in f if x.id == "dgb-most-taxels"}
    assert levels == {f"motor noise {v:g} rad" for v in (0.0, 0.005, 0.01, 0.02)}
    more = {"reached_exact": [15.0, 16, 14, 15, 16]}
    fewer = {"reached_exact": [10.0, 11, 9, 10, 11]}
    study = _ablation(
        tmp_path / "c",
        make_handmade,
        "collisions",
        ["hand", "all"],
        {"rgb": [more, fewer], "dgb-32x32": [fewer, more]},
    )
    f = all_findings(load_results(study))
    rows = {
        x.setting.split(": ")[-1]: x
        for x in f
        if x.id == "collisions-hand-vs-all" and x.basis == "iterations"
    }
    assert rows["RGB"].verdict == "holds" and rows["RGB"].statistic == pytest.approx(5.0)
    assert rows["DGB 32x32"].verdict == "does not hold"
