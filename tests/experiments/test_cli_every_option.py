"""Every option of ``selftouch run``, and every ``selftouch run`` command the docs show, run for real.

A command that is only parsed is not a tested command: each case here runs a tiny experiment through
``cli.main`` (1 trial of 20 iterations, physical mode unless the case says otherwise) and requires
exit 0, a finished trial and the option's value in the written ``experiment.json``. A test fails when
``run --help`` lists an option that no case exercises, so a new option cannot go untested.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
import shlex
from pathlib import Path

import pytest

from selftouch import cli
from selftouch.experiments.config import STRATEGY_OVERRIDES, ExperimentConfig, _Name
from selftouch.experiments.study import StudyConfig

ROOT = Path(__file__).resolve().parents[2]
TINY = ["--trials", "1", "--iterations", "20", "--eval-every", "10", "--quiet", "--no-plots"]

#: option -> (extra argv, {experiment.json field: expected value}); each runs one tiny experiment.
CASES: dict[str, tuple[list[str], dict[str, object]]] = {
    "--label": (["--label", "my-run"], {"label": "my-run"}),
    "--body": (["--body", "toy"], {"body": "toy"}),
    "--robot": (["--robot", "icub", "--mode", "fast", "--part", "forearm"], {"body": "icub"}),
    "--hand": (["--hand", "left"], {"hand": "left"}),
    "--part": (["--part", "head"], {"part": "head"}),
    "--resolution": (["--resolution", "high"], {"resolution": "high"}),
    "--projection": (["--projection", "cylindrical"], {"projection": "cylindrical"}),
    "--metric": (["--metric", "graph"], {"metric": "graph"}),
    "--goal-padding": (["--goal-padding", "0.5"], {"goal_padding": 0.5}),
    "--neck": (
        ["--part", "whole-body", "--strategy", "amb-dgb", "--neck", "false"],
        {"neck": False, "strategy": "amb-dgb"},
    ),
    "--mode": (["--mode", "fast"], {"mode": "fast"}),
    "--collisions": (["--collisions", "all"], {"collisions": "all"}),
    "--motor-noise": (["--motor-noise", "0"], {"motor_noise": 0.0}),
    "--start-jitter": (["--start-jitter", "0.01"], {"start_jitter": 0.01}),
    "--strategy": (["--strategy", "rgb"], {"strategy": "rgb"}),
    "--inverse-sigma": (["--inverse-sigma", "0.05"], {"inverse_sigma": 0.05}),
    "--inverse-sigma-unit": (
        ["--inverse-sigma", "0.05", "--inverse-sigma-unit", "rad", "--strategy", "rgb"],
        {"inverse_sigma_unit": "rad"},
    ),
    "--eps": (["--eps", "0.2"], {"eps": 0.2}),
    "--cells": (["--cells", "16x16"], {"cells": [16, 16]}),
    "--do-trials": (["--strategy", "dgb-do", "--do-trials", "4"], {"do_trials": 4}),
    "--do-budget": (["--strategy", "rgb-do", "--do-budget", "scripts"], {"do_budget": "scripts"}),
    "--do-memory": (["--strategy", "dgb-do", "--do-memory", "all"], {"do_memory": "all"}),
    "--do-x0-noise": (["--strategy", "dgb-do", "--do-x0-noise", "true"], {"do_x0_noise": True}),
    "--bootstrap-until": (
        ["--bootstrap-until", "moves", "--bootstrap-moves", "15"],
        {"bootstrap_until": "moves", "bootstrap_moves": 15},
    ),
    "--bootstrap-touches": (["--bootstrap-touches", "3"], {"bootstrap_touches": 3}),
    "--bootstrap-moves": (
        ["--bootstrap-until", "moves", "--bootstrap-moves", "12"],
        {"bootstrap_moves": 12},
    ),
    "--bootstrap-radius": (["--bootstrap-radius", "0.3"], {"bootstrap_radius": 0.3}),
    "--trials": (["--trials", "2", "--body", "toy"], {"n_trials": 2}),
    "--iterations": (["--iterations", "30", "--eval-every", "15"], {"n_iterations": 30}),
    "--eval-every": (["--eval-every", "5"], {"eval_every": 5}),
    "--eval-repeats": (["--eval-repeats", "1"], {"eval_repeats": 1}),
    "--seed": (["--seed", "7"], {"seed": 7}),
    "--grid-size": (["--grid-size", "3"], {"grid_size": 3}),
    "--grid-tries": (["--grid-size", "3", "--grid-tries", "1"], {"grid_tries": 1}),
    "--grid-retry-sigma": (
        ["--grid-size", "3", "--grid-retry-sigma", "0.02"],
        {"grid_retry_sigma": 0.02},
    ),
    "--workers": (["--workers", "2", "--trials", "2", "--body", "toy"], {"n_trials": 2}),
    "--out": ([], {}),  # every case passes --out
    "--quiet": ([], {}),  # every case passes --quiet
    "--no-plots": ([], {}),  # every case but the plotting one passes --no-plots
    "--force-new": (["--force-new"], {}),
    "--allow-version-mix": (["--allow-version-mix"], {}),
    "--config": (["--config", "{config}"], {"strategy": "rmb", "seed": 3}),
    "--preset": (["--preset", "right-head-low__rgb"], {"part": "head", "strategy": "rgb"}),
}

#: Options run for real elsewhere, with the test that does it.
ELSEWHERE = {
    "--scheduler": "tests/experiments/test_dask.py (needs a Dask cluster)",
    "--scheduler-timeout": "tests/experiments/test_dask.py (needs a Dask cluster)",
    "--worker-timeout": "tests/experiments/test_dask.py (needs a Dask cluster)",
    "--budget": "tests/rl (an alias of --iterations for RL strategies)",
    "--help": "argparse",
}


def _run_options() -> set[str]:
    parser = cli.build_parser()
    run = next(
        action.choices["run"]
        for action in parser._actions  # noqa: SLF001 - the subparsers action
        if getattr(action, "choices", None) and "run" in action.choices
    )
    return {flag for action in run._actions for flag in action.option_strings if "--" in flag}


def test_every_run_option_has_a_case():
    options = _run_options()
    missing = options - set(CASES) - set(ELSEWHERE) - {"-h"}
    assert not missing, f"options of `selftouch run` that no test runs: {sorted(missing)}"
    stale = (set(CASES) | set(ELSEWHERE)) - options - {"--help"}
    assert not stale, f"cases for options `run` no longer has: {sorted(stale)}"


def _single_experiment(out: Path) -> tuple[Path, dict]:
    study = json.loads((out / "study.json").read_text())
    (name,) = study["experiments"] if isinstance(study["experiments"], list) else [None]
    directory = out / name
    return directory, json.loads((directory / "experiment.json").read_text())


@pytest.mark.parametrize("option", sorted(CASES), ids=sorted(CASES))
def test_each_run_option_runs(option, tmp_path, capsys):
    extra, expected = CASES[option]
    config = tmp_path / "exp.toml"
    config.write_text('strategy = "rmb"\nseed = 3\n')
    extra = [word.replace("{config}", str(config)) for word in extra]
    out = tmp_path / "res"
    code = cli.main(["run", *TINY, *extra, "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 0, captured.err[-2000:]
    assert captured.out.strip().splitlines()[-1] == str(out)
    directory, experiment = _single_experiment(out)
    config_data = experiment.get("config", experiment)
    for field, value in expected.items():
        assert config_data[field] == value, (field, config_data[field])
    trials = sorted(directory.glob("trial-*"))
    assert trials and all((t / "metrics.csv").is_file() for t in trials)


def test_a_variant_run_draws_its_figures(tmp_path, capsys):
    out = tmp_path / "res"
    argv = ["run", *TINY[:-1], "--motor-noise", "0", "--collisions", "all", "--out", str(out)]
    assert cli.main(argv) == 0, capsys.readouterr().err[-2000:]
    directory, _ = _single_experiment(out)
    assert directory.name == "right-torso-low__dgb-32x32@collisions-all@motor0"
    assert list((out / "figures").glob("*.png")), "no figure was drawn"


def _doc_run_commands() -> list[tuple[str, list[str]]]:
    """Every ``selftouch run ...`` of the docs' bash blocks and inline code, as argv after ``run``."""
    commands: list[tuple[str, list[str]]] = []
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text(encoding="utf-8").replace("\\\n", " ")
        for match in re.finditer(r"selftouch run((?: +(?:--?[\w-]+|[^\s`|&;#]+))*)", text):
            words = shlex.split(match.group(1))
            where = f"{path.relative_to(ROOT)}:{text[: match.start()].count(chr(10)) + 1}"
            if words and "[options]" not in match.group(0):
                commands.append((where, words))
        # inline option examples such as (`--motor-noise 0`, `--collisions all`, ...)
        for match in re.finditer(
            r"`(--[a-z][\w-]*(?: [^`\s-][^`\s]*)?(?: --[\w-]+ [^`\s]+)*)`", text
        ):
            words = shlex.split(match.group(1))
            if words[0] in _run_options() and words[0] not in ELSEWHERE and _concrete(words):
                where = f"{path.relative_to(ROOT)}:{text[: match.start()].count(chr(10)) + 1}"
                commands.append((where, words))
    unique: dict[tuple[str, ...], str] = {}
    for where, words in commands:
        unique.setdefault(tuple(words), where)
    return [(where, list(words)) for words, where in unique.items()]


def _concrete(words: list[str]) -> bool:
    """Whether an inline option example is runnable: it parses, and no value is a placeholder."""
    if any(re.fullmatch(r"[A-Z][A-Z_:/.]*", w) or "|" in w for w in words if not w.startswith("-")):
        return False  # `--seed S`, `--out DIR`, `--neck true|false`: a metavar, not an example
    try:
        with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
            cli.build_parser().parse_args(["run", *words])
    except SystemExit:
        return False  # `--out` without its value, `--eps` alone: names an option, shows no value
    return True


#: Doc commands that need something a test does not have, and where they are run instead.
_NEEDS = {"--config": "a user's file (test_each_run_option_runs runs --config)"}


@pytest.mark.parametrize(
    ("where", "argv"),
    _doc_run_commands(),
    ids=[f"{w} {' '.join(a)}" for w, a in _doc_run_commands()],
)
def test_the_docs_run_commands_run(where, argv, tmp_path, capsys):
    if any(word in _NEEDS or word in ELSEWHERE for word in argv):
        argv = [w for w in argv if w not in _NEEDS and w not in ELSEWHERE]
        argv = [w for w in argv if not w.endswith((".toml", ".yaml", ".json"))]
    # the docs' sizes are a study's; each is run at a tiny size and on one worker
    argv = [*argv, *TINY, "--workers", "1", "--out", str(tmp_path / "res")]
    code = cli.main(["run", *argv])
    assert code == 0, (
        f"{where}: `selftouch run {shlex.join(argv)}` failed:\n" + (capsys.readouterr().err[-2000:])
    )


def test_the_docs_name_run_commands():
    assert len(_doc_run_commands()) >= 5


def _variant_values() -> dict[str, list[object]]:
    """Extreme valid values of every strategy override and body option that names a variant."""
    return {
        "inverse_sigma": [0.0, 0.123456789, 1e6],
        "inverse_sigma_unit": ["rad", "range_ratio"],
        "eps": [0.0, 1.0, 0.333333333],
        "cells": [(4096,) * 8, (1,)],
        "do_trials": [1, 1000],
        "do_budget": ["exact", "scripts"],
        "do_x0_noise": [True, False],
        "do_memory": ["best", "all"],
        "bootstrap_until": ["touches", "moves"],
        "bootstrap_touches": [10_000],
        "bootstrap_moves": [100_000],
        "bootstrap_radius": [10.0, 1e-9],
        "collisions": ["all"],
        "motor_noise": [0.0, 0.5, 1.23456789e-5],
        "start_jitter": [0.5, 1e-7],
    }


def test_the_variant_overrides_are_covered():
    assert set(STRATEGY_OVERRIDES) <= set(_variant_values())


@pytest.mark.parametrize("strategy", ["dgb-do-scripts", "rgb-do", "dgb-32x32"])
def test_generated_names_are_always_valid_names(strategy):
    """The name rule and the name builder agree, for every variant option at its extremes."""
    import itertools

    from selftouch.experiments.variants import resolve_strategy
    from selftouch.validation import ParameterError

    values = _variant_values()
    fields = list(values)
    longest: dict[str, object] = {}
    # each option alone, then all of them at once at their longest values
    cases = [{f: v} for f in fields for v in values[f]]
    for field in fields:
        longest[field] = max(values[field], key=lambda v: len(repr(v)))
    cases.append(longest)
    cases += [
        dict(zip(fields, combo, strict=True))
        for combo in itertools.islice(itertools.product(*(values[f] for f in fields)), 0, 200, 7)
    ]
    checked = 0
    for changes in cases:
        for part in ("torso", "whole-body"):
            try:
                config = ExperimentConfig(
                    strategy=strategy if part == "torso" else "amb-dgb",
                    part=part,
                    resolution="high",
                    hand="left",
                    **(
                        {
                            k: v
                            for k, v in changes.items()
                            if part == "torso" or k in ("collisions", "motor_noise", "start_jitter")
                        }
                    ),
                )
                resolve_strategy(config)
            except ParameterError:
                continue  # an override the strategy has no use for is refused, cleanly
            assert _Name().check(config.name), config.name
            assert StudyConfig(name=config.name, experiments=(config,)).name == config.name
            checked += 1
    assert checked >= 10


def test_an_overlong_generated_name_keeps_a_digest_of_all_its_tags():
    from selftouch.experiments.config import NAME_MAX_LENGTH

    common = dict(
        strategy="dgb-do-scripts",
        cells=(4096,) * 8,
        inverse_sigma=0.123456789,
        eps=0.333333333,
        do_trials=1000,
        do_budget="scripts",
        do_x0_noise=False,
        bootstrap_until="touches",
        bootstrap_touches=10_000,
        bootstrap_moves=100_000,
        bootstrap_radius=1e-9,
        collisions="all",
        motor_noise=1.23456789e-5,
    )
    a = ExperimentConfig(**common, start_jitter=1e-7)
    b = ExperimentConfig(**common, start_jitter=2e-7)
    assert len(a.name) <= NAME_MAX_LENGTH and len(b.name) <= NAME_MAX_LENGTH
    assert a.name != b.name  # the last tag does not fit, its digest tells them apart
    assert a.name.startswith("right-torso-low__dgb-do-scripts@sigma0.123457")
    assert re.search(r"@more-[0-9a-f]{10}$", a.name)
    assert ExperimentConfig(strategy="rgb", motor_noise=0.0).name == "right-torso-low__rgb@motor0"


def test_every_option_of_every_command_is_named_in_a_test():
    """Each option of each subcommand appears, quoted, in some test (which runs it through main)."""
    parser = cli.build_parser()
    commands = next(
        action.choices
        for action in parser._actions  # noqa: SLF001 - the subparsers action
        if getattr(action, "choices", None) and "run" in action.choices
    )
    tests = "\n".join(path.read_text() for path in (ROOT / "tests").rglob("*.py"))
    untested = [
        f"{name} {flag}"
        for name, sub in commands.items()
        for action in sub._actions  # noqa: SLF001
        for flag in action.option_strings
        if flag.startswith("--") and flag != "--help"
        if f'"{flag}"' not in tests and f"'{flag}'" not in tests
    ]
    assert not untested, f"options no test names: {untested}"
