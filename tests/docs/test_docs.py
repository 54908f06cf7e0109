"""Every code block of README.md and docs/*.md is checked: Python runs, commands parse, configs load.

- ```python blocks are run as scripts, each in a fresh interpreter in an empty directory (so a block
  that starts worker processes needs its ``if __name__ == "__main__":`` guard, as a user's script does);
  a block that says ``selftouch[rl]`` or imports ``stable_baselines3`` is marked ``rl``, one that
  runs a study or an experiment ``slow`` (both run by ``pytest -m "slow or rl"``).
- ```bash blocks: every ``selftouch ...`` command is parsed by the real command-line parser (options,
  choices and values checked) - running them all would take a study's time; the commands the test
  suite runs for real are in tests/experiments/test_cli.py.
- ```toml / ```yaml blocks that hold an experiment or study are loaded with the real loaders.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)


def _blocks(kind: str) -> list[tuple[str, str]]:
    found = []
    for path in DOCS:
        text = path.read_text(encoding="utf-8")
        for match in _FENCE.finditer(text):
            if match.group(1) == kind:
                line = text[: match.start()].count("\n") + 1
                found.append((f"{path.relative_to(ROOT)}:{line}", match.group(2)))
    return found


def test_the_docs_have_code_blocks():
    assert len(_blocks("python")) >= 3 and len(_blocks("bash")) >= 3


def _marks(code: str) -> list[pytest.MarkDecorator]:
    """``rl`` for a block that needs the rl extra (it says ``selftouch[rl]`` or imports
    Stable-Baselines3), ``slow`` for one that runs a study or an experiment."""
    marks = []
    if "selftouch[rl]" in code or "stable_baselines3" in code:
        marks.append(pytest.mark.rl)
    if "run_study(" in code or "run_experiment(" in code:
        marks.append(pytest.mark.slow)
    return marks


def _python_params() -> list:
    """The python blocks, marked as :func:`_marks` says."""
    return [pytest.param(w, code, id=w, marks=_marks(code)) for w, code in _blocks("python")]


@pytest.mark.parametrize(("where", "code"), _python_params())
def test_python_blocks_run(where, code, tmp_path):
    script = tmp_path / "snippet.py"
    script.write_text(code, encoding="utf-8")
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    done = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert done.returncode == 0, f"{where} failed:\n{done.stderr[-3000:]}"


def _commands() -> list[tuple[str, list[str]]]:
    commands = []
    for where, code in _blocks("bash"):
        joined = code.replace("\\\n", " ")
        for line in joined.splitlines():
            line = line.split(" #")[0].strip()
            for part in re.split(r"&&|\|\||;", line):
                words = shlex.split(part.strip())
                if words[:1] == ["selftouch"]:
                    commands.append((where, words[1:]))
    return commands


@pytest.mark.parametrize(
    ("where", "argv"), _commands(), ids=[f"{w} {' '.join(a)}" for w, a in _commands()]
)
def test_commands_parse(where, argv):
    from selftouch.cli import build_parser

    parser = build_parser()
    try:
        parser.parse_args(argv)
    except SystemExit as exit_:
        assert exit_.code == 0, f"{where}: `selftouch {shlex.join(argv)}` does not parse"


_CONFIGS = _blocks("toml") + _blocks("yaml")


@pytest.mark.parametrize(("where", "code"), _CONFIGS, ids=[w for w, _ in _CONFIGS])
def test_config_blocks_load(where, code, tmp_path):
    from selftouch.experiments import load_experiment, load_study

    suffix = ".toml" if code.lstrip().startswith(("[", "#")) or " = " in code else ".yaml"
    path = tmp_path / f"block{suffix}"
    path.write_text(code, encoding="utf-8")
    if re.search(r"^(name|\[base\]|\[grid\]|\[\[experiments\]\]|base:|grid:)", code, re.M):
        study = load_study(path)
        assert study.experiments
    else:
        assert load_experiment(path).name
