"""The paper's MRE claims as findings, on hand-made results: each one can hold or fail."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_plots_findings import exp, find

from selftouch.plots import all_findings, load_results
from selftouch.plots.findings import RULES

LOW = [1.0, 1.1, 0.9, 1.05, 0.95]  # final MRE in cm, one per trial
HIGH = [3.0, 3.2, 2.9, 3.1, 2.8]


def _study(tmp_path: Path, make_handmade, mre: dict[str, list[float]], **kwargs):
    spec = {f"t__{name}": exp(name, mre_cm=values, **kwargs) for name, values in mre.items()}
    return all_findings(load_results(make_handmade(tmp_path, spec)))


def test_rmb_and_dgb_do_highest_holds_and_fails(tmp_path: Path, make_handmade) -> None:
    others = {"rgb": LOW, "dgb-32x32": [x + 0.05 for x in LOW]}
    f = _study(tmp_path / "a", make_handmade, {"rmb": HIGH, "dgb-do": HIGH, **others})
    # one movement per iteration here: the movements basis is the same comparison, reported once
    assert not [x for x in f if x.id.startswith("mre-") and x.basis == "movements"]
    for basis in ("iterations",):
        high = find(f, "mre-rmb-do-highest", basis)
        assert " = " in high.compared_at  # "iteration 1000 = 1000 movements"
        assert high.verdict == "holds" and high.p < 0.05
        assert high.statistic == pytest.approx(3.0 - 1.05, abs=0.01)  # lower high - top other
        assert find(f, "mre-others-similar", basis).verdict == "holds"
    # RMB as precise as the others: the claim fails
    f = _study(tmp_path / "b", make_handmade, {"rmb": LOW, "dgb-do": HIGH, **others})
    for basis in ("iterations",):
        assert find(f, "mre-rmb-do-highest", basis).verdict == "does not hold"


def test_others_similar_fails_on_a_clear_difference(tmp_path: Path, make_handmade) -> None:
    f = _study(tmp_path, make_handmade, {"rmb": HIGH, "rgb": LOW, "dgb-32x32": HIGH})
    similar = find(f, "mre-others-similar")
    assert similar.verdict == "does not hold" and similar.p < 0.05
    assert similar.statistic == pytest.approx(2.0, abs=0.01)
    assert "RGB 1.00" in similar.evidence


def test_flat_over_time_and_dgb_fall_on_high_res(tmp_path: Path, make_handmade) -> None:
    def trend(strategy: str, first: list[float], resolution: str = "low") -> dict:
        return {**exp(strategy, mre_cm=LOW, resolution=resolution), "first": {"mre_cm": first}}

    flat = [x + 0.02 * (-1) ** i for i, x in enumerate(LOW)]
    study = make_handmade(
        tmp_path / "a",
        {
            "lo__rgb": trend("rgb", flat),
            "lo__dgb-32x32": trend("dgb-32x32", HIGH),  # falls on low-res: not flat
            "hi__rgb": trend("rgb", flat, "high"),
            "hi__dgb-32x32": trend("dgb-32x32", HIGH, "high"),  # the paper's clear fall
            "hi__dgb-15x15": trend("dgb-15x15", [x - 0.5 for x in LOW], "high"),  # a rise
        },
    )
    f = all_findings(load_results(study))
    assert not [
        x
        for x in f
        if x.id in ("mre-flat-over-time", "dgb-mre-falls-high-res") and x.basis == "movements"
    ]
    rows = {(x.id, x.setting): x for x in f if x.id in RULES and "mre" in x.id}
    flat_rows = {k[1]: v for k, v in rows.items() if k[0] == "mre-flat-over-time"}
    assert flat_rows["right hand → torso, low-res: RGB"].verdict == "holds"
    low_dgb = flat_rows["right hand → torso, low-res: DGB 32x32"]
    assert low_dgb.verdict == "does not hold" and low_dgb.statistic == pytest.approx(-2.0)
    assert flat_rows["right hand → torso, high-res: RGB"].verdict == "holds"
    assert not [k for k in flat_rows if "high-res: DGB" in k]  # the paper's exception
    falls = {k[1]: v for k, v in rows.items() if k[0] == "dgb-mre-falls-high-res"}
    assert set(falls) == {
        "right hand → torso, high-res: DGB 32x32",
        "right hand → torso, high-res: DGB 15x15",
    }
    assert falls["right hand → torso, high-res: DGB 32x32"].verdict == "holds"
    assert falls["right hand → torso, high-res: DGB 15x15"].verdict == "does not hold"
