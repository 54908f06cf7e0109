"""Every ``selftouch study ...`` command the README and docs show runs for real, at a tiny size.

A command that is only parsed is not a tested command: each preset the docs name, with the options
they give it, runs through ``cli.main`` with 1 trial of 10 iterations on one worker, draws its
figures, and must exit 0 with every trial of its study finished. Options that need what a test does
not have (a Dask scheduler) are run elsewhere and dropped here; a ``&& selftouch report ...`` that
follows a study in the docs runs on its results.
"""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

from selftouch import cli
from selftouch.experiments.presets import study_preset_names

ROOT = Path(__file__).resolve().parents[2]
#: The tiny size every docs study runs at (the docs' sizes are the real study's).
TINY = ["--trials", "1", "--iterations", "10", "--eval-every", "10", "--workers", "1", "--quiet"]
#: Options a test cannot honour, and the test that runs them instead.
ELSEWHERE = {
    "--scheduler": "tests/experiments/test_dask.py (needs a Dask cluster)",
    "--out": "set to the test's own directory",
    "--workers": "one worker here; tests/experiments/test_parallel.py runs several",
    "--trials": "the tiny size",
    "--iterations": "the tiny size",
    "--eval-every": "the tiny size",
    "--budget": "the tiny size (an alias of --iterations for RL strategies)",
}
#: Presets whose trials need the rl extra (Stable-Baselines3 and torch).
RL_PRESETS = {"rl"}
_COMMAND = re.compile(r"selftouch study((?: +(?:--?[\w-]+|[^\s`|&;#()]+))*)(?P<tail>[^\n`]*)")


def _drop_elsewhere(words: list[str]) -> list[str]:
    """``words`` without the options of :data:`ELSEWHERE` and their values."""
    kept: list[str] = []
    skip = False
    for word in words:
        if skip:
            skip = False
            continue
        if word in ELSEWHERE:
            skip = True
            continue
        kept.append(word)
    return kept


def doc_study_commands() -> list[tuple[str, list[str], bool]]:
    """Each distinct docs ``selftouch study PRESET ...``: (where, argv after ``study``, report?)."""
    presets = set(study_preset_names())
    found: dict[tuple[str, ...], tuple[str, bool]] = {}
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text(encoding="utf-8").replace("\\\n", " ")
        for match in _COMMAND.finditer(text):
            words = shlex.split(match.group(1))
            if not words or words[0] not in presets:
                continue  # `selftouch study FILE`, `selftouch study STUDY`: a placeholder
            argv = _drop_elsewhere(words)
            report = "selftouch report" in match.group("tail")
            where = f"{path.relative_to(ROOT)}:{text[: match.start()].count(chr(10)) + 1}"
            old = found.get(tuple(argv))
            found[tuple(argv)] = (old[0] if old else where, report or bool(old and old[1]))
    return [(where, list(argv), report) for argv, (where, report) in found.items()]


def _params() -> list[object]:
    return [
        pytest.param(
            where,
            argv,
            report,
            marks=pytest.mark.rl if argv[0] in RL_PRESETS else pytest.mark.slow,
            id=f"{where} {' '.join(argv)}",
        )
        for where, argv, report in doc_study_commands()
    ]


@pytest.mark.parametrize(("where", "argv", "report"), _params())
def test_the_docs_study_commands_run(where, argv, report, tmp_path, capsys):
    out = tmp_path / "res"
    full = ["study", *argv, *TINY, "--out", str(out)]
    code = cli.main(full)
    err = capsys.readouterr().err[-3000:]
    assert code == 0, f"{where}: `selftouch {shlex.join(full)}` exited {code}:\n{err}"
    study = json.loads((out / "study.json").read_text(encoding="utf-8"))
    assert study["experiments"], f"{where}: the study has no experiment"
    for name in study["experiments"]:
        trials = sorted((out / name).glob("trial-*/meta.json"))
        assert trials, f"{where}: experiment {name} has no finished trial"
    assert list((out / "figures").glob("*.png")), f"{where}: no figure was drawn"
    assert cli.main(["check", str(out)]) == 0, f"{where}: `selftouch check` refused the results"
    if report:
        assert cli.main(["report", str(out), "--format", "json"]) == 0, where


def test_the_docs_show_study_commands_of_the_main_presets():
    shown = {argv[0] for _, argv, _ in doc_study_commands()}
    assert {"paper", "sensitivity", "whole-body", "motor-noise", "rl"} <= shown, shown
