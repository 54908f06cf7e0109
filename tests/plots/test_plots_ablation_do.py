"""The do-noise ablation's finding, and reachability refined by the touches the trials made."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from synthetic_results import write_experiment, write_study_json

from selftouch.plots import all_findings, load_results
from selftouch.plots.load import _touched_unreachable


def _do_noise_study(root, wide_skill: float):
    rng = np.random.default_rng(3)
    names = []
    for strategy, extra in (
        ("dgb-32x32", {}),
        ("dgb-do", {}),
        ("dgb-32x32", {"inverse_sigma": 0.2, "inverse_sigma_unit": "rad"}),
    ):
        label = f"right-torso-low__{strategy}" + ("@sigma0.2rad" if extra else "")
        profile = {"skill": wide_skill} if extra else None
        write_experiment(
            root, rng=rng, strategy=strategy, n_trials=6, label=label, profile=profile, **extra
        )
        names.append(label)
    write_study_json(root, names, name="do-noise")
    return load_results(root)


def _wide(findings):
    return [f for f in findings if f.id == "do-gain-vs-wide-dgb"]


@pytest.mark.slow
def test_do_gain_against_a_dgb_that_explores_as_widely(tmp_path):
    level = _wide(all_findings(_do_noise_study(tmp_path / "level", wide_skill=0.82)))
    assert len(level) == 1 and level[0].basis == "movements"
    assert level[0].setting.startswith("right hand → torso, low-res: DGB + DO vs DGB 32x32")
    assert level[0].verdict in ("holds", "holds (not significant)")
    weak = _wide(all_findings(_do_noise_study(tmp_path / "weak", wide_skill=0.05)))
    assert len(weak) == 1 and weak[0].verdict == "does not hold"  # DO clearly gains over it


def test_a_touched_never_taxel_is_a_warning_not_a_correction():
    taxels = pd.DataFrame(
        {
            "experiment": ["a", "a", "a", "b", "b"],
            "taxel": [0, 1, 2, 0, 1],
            "reachable": pd.array([False, False, True, False, pd.NA], dtype="boolean"),
        }
    )
    tests = pd.DataFrame({"experiment": ["a", "a", "b"], "reached": [1, -1, 0]})

    class E:
        def __init__(self, name):
            self.name = name

    warnings = _touched_unreachable(taxels, tests, [E("a"), E("b")])
    assert len(warnings) == 2  # a touched taxel 1, b taxel 0: both marked never touched
    assert warnings[0].startswith("Experiment a: evaluation tries touched taxels [1]")
    assert _touched_unreachable(taxels, tests.iloc[1:2], [E("a"), E("b")]) == []
