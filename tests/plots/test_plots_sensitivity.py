"""The sensitivity study's tuned findings (3 and 4 at tuned noise and at the scripts' values) and its
figure, on synthetic results whose verdicts are known in advance."""

from __future__ import annotations

import json

import numpy as np
from synthetic_results import write_experiment

from selftouch.experiments import results as results_format
from selftouch.plots import all_findings, load_results, plot_results
from selftouch.plots.sensitivity import sensitivity_findings, tuning_table

TASK = "right-torso-low"
GRID = ((0.05, "rad"), (0.2, "rad"), (0.1, "range_ratio"))
SCRIPTS = {"rgb": (0.1, "range_ratio"), "dgb-32x32": (0.05, "rad")}


def _tag(sigma: float, unit: str) -> str:
    return f"@sigma{sigma:g}{'rad' if unit == 'rad' else 'range'}"


def _study(root, *, tuned_dgb_skill: float, do_skill: float = 0.8):
    """RGB and DGB 32x32 tuned over GRID (DGB best at 0.2 rad), then fresh trials at the chosen
    and the scripts' noise, and DGB + DO; DGB's fresh skill at its chosen noise is given."""
    rng = np.random.default_rng(5)
    skill = {"rgb": 0.6, "dgb-32x32": 0.5}
    tuning, fresh = [], []
    for strategy in ("rgb", "dgb-32x32"):
        for sigma, unit in GRID:
            best = strategy == "dgb-32x32" and sigma == 0.2
            name = f"{TASK}__{strategy}{_tag(sigma, unit)}@tuning"
            prof = {"skill": 0.9 if best else skill[strategy]}
            write_experiment(
                root,
                rng=rng,
                strategy=strategy,
                n_trials=3,
                label=name,
                profile=prof,
                inverse_sigma=sigma,
                inverse_sigma_unit=unit,
                seed=1000,
            )
            tuning.append(name)
    chosen = {"rgb": (0.1, "range_ratio"), "dgb-32x32": (0.2, "rad")}
    for strategy in ("rgb", "dgb-32x32"):
        for sigma, unit in dict.fromkeys([chosen[strategy], SCRIPTS[strategy]]):
            name = f"{TASK}__{strategy}{_tag(sigma, unit)}"
            picked = (sigma, unit) == chosen[strategy]
            prof = {
                "skill": tuned_dgb_skill if strategy == "dgb-32x32" and picked else skill[strategy]
            }
            write_experiment(
                root,
                rng=rng,
                strategy=strategy,
                n_trials=6,
                label=name,
                profile=prof,
                inverse_sigma=sigma,
                inverse_sigma_unit=unit,
                seed=0,
            )
            fresh.append(name)
    write_experiment(
        root,
        rng=rng,
        strategy="dgb-do",
        n_trials=6,
        label=f"{TASK}__dgb-do",
        profile={"skill": do_skill},
        seed=0,
    )
    fresh.append(f"{TASK}__dgb-do")
    for name in tuning + fresh:  # the arm's joint limits (rad), as a real space.json has them
        space = json.loads((root / name / "space.json").read_text())
        space.update(joint_low=[-2.0, -1.3, -2.0, 0.0, -1.8], joint_high=[2.0, 0.3, 2.0, 1.5, 1.8])
        results_format.atomic_write(root / name / "space.json", results_format.json_bytes(space))
    record = {
        "stage": "fresh",
        "tuning_seed": 1000,
        "fresh_seed": 0,
        "tuning": tuning,
        "fresh": fresh,
        "grid": [{"sigma": s, "unit": u} for s, u in GRID],
        "scripts": {k: {"sigma": s, "unit": u} for k, (s, u) in SCRIPTS.items()},
        "choice": {f"{TASK}__{k}": {"sigma": s, "unit": u} for k, (s, u) in chosen.items()},
    }
    data = {
        "name": "sensitivity",
        "experiments": tuning + fresh,
        "hash": "x",
        "sensitivity": record,
    }
    results_format.atomic_write(root / "study.json", results_format.json_bytes(data))
    return load_results(root)


def _by_id(findings, rule_id):
    return [f for f in findings if f.id == rule_id]


def test_dgb_most_taxels_tuned_holds_when_dgb_at_its_noise_beats_rgb(tmp_path):
    findings = all_findings(_study(tmp_path / "s", tuned_dgb_skill=0.95))
    tuned = _by_id(findings, "dgb-most-taxels-tuned")
    # one movement per iteration: the equal-movements comparison is the same one, reported once
    assert [f.basis for f in tuned] == ["iterations"]
    assert " = " in tuned[0].compared_at
    assert all("tuned" in f.setting for f in tuned)
    assert all(f.verdict == "holds" for f in tuned)
    assert all("0.2 rad" in f.evidence for f in tuned)  # the chosen noise is stated
    assert "fresh" in tuned[0].rule and "no part" in tuned[0].rule
    scripts = _by_id(findings, "dgb-most-taxels-scripts")
    assert scripts and all(f.verdict == "does not hold" for f in scripts)  # RGB leads there
    # only the sensitivity findings: the tuning trials make no other comparison
    assert {f.source for f in findings} == {"sensitivity"}


def test_dgb_most_taxels_tuned_fails_when_rgb_leads_on_fresh_seeds(tmp_path):
    findings = all_findings(_study(tmp_path / "s", tuned_dgb_skill=0.2))
    tuned = _by_id(findings, "dgb-most-taxels-tuned")
    assert tuned and all(f.verdict == "does not hold" for f in tuned)


def test_do_no_clear_gain_tuned_against_dgb_at_its_tuned_noise(tmp_path):
    # DGB + DO far above DGB at its tuned noise: DO's gain is clear, the finding fails
    findings = all_findings(_study(tmp_path / "gain", tuned_dgb_skill=0.3, do_skill=0.98))
    tuned = _by_id(findings, "do-no-clear-gain-tuned")
    assert tuned and all(f.verdict == "does not hold" for f in tuned)
    assert all("tuned" in f.setting and "DGB + DO vs DGB 32x32" in f.setting for f in tuned)
    # DGB + DO level with DGB at its tuned noise: no clear gain
    findings = all_findings(_study(tmp_path / "level", tuned_dgb_skill=0.95, do_skill=0.95))
    assert all(f.verdict == "holds" for f in _by_id(findings, "do-no-clear-gain-tuned"))
    assert _by_id(findings, "do-no-clear-gain-scripts")


def test_no_tuned_findings_before_the_fresh_stage(tmp_path):
    results = _study(tmp_path / "s", tuned_dgb_skill=0.95)
    results.study["sensitivity"]["stage"] = "tuning"
    assert sensitivity_findings(results) == []


def test_sensitivity_figure_per_task(tmp_path):
    results = _study(tmp_path / "s", tuned_dgb_skill=0.95)
    table = tuning_table(results)
    tuning = table[table["phase"] == "tuning"]
    assert len(tuning) == 6 and set(tuning["n"]) == {3}
    rr = tuning[tuning["unit"] == "range_ratio"]["x"]
    assert (rr > 0).all()  # placed at its mean joint range in rad
    written = plot_results(tmp_path / "s", formats=("png",))
    assert [p.name for p in written] == [f"sensitivity_{TASK}.png"]
    json.dumps([f.to_dict() for f in all_findings(results)])
