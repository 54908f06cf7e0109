"""`selftouch plot` and `selftouch report` through the plots CLI hook."""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import pytest

from selftouch.cli.plots import add_commands, main


@pytest.fixture()
def small_study(study_dir: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "study"
    shutil.copytree(study_dir / "right-torso-low__rgb", copy / "right-torso-low__rgb")
    shutil.copytree(study_dir / "right-torso-low__dgb-32x32", copy / "right-torso-low__dgb-32x32")
    shutil.rmtree(copy / "right-torso-low__rgb" / "figures", ignore_errors=True)
    return copy


@pytest.mark.slow
def test_plot_png_only(small_study: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plot", str(small_study), "--format", "png"]) == 0
    out, err = capsys.readouterr()
    printed = [Path(line) for line in out.splitlines()]
    assert printed and all(p.suffix == ".png" and p.is_file() for p in printed)
    assert not list((small_study / "figures").glob("*.pdf"))
    # one line per skipped trial, then the count (the synthetic study has one per experiment)
    lines = err.splitlines()
    assert sorted(lines[:2]) == [
        "selftouch: note: skipped unfinished trial right-torso-low__dgb-32x32/trial-003: no "
        "meta.json (the trial never finished)",
        "selftouch: note: skipped unfinished trial right-torso-low__rgb/trial-003: no meta.json "
        "(the trial never finished)",
    ]
    assert lines[-1] == (
        "selftouch: note: 2 trial(s) skipped (2 incomplete); 6 complete trial(s) used."
    )


@pytest.mark.slow
def test_report_html_to_file(small_study: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "r" / "report.html"
    assert main(["report", str(small_study), "--format", "html", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    assert "DGB 32x32" in out.read_text()
    assert (small_study / "figures" / "summary.png").is_file()  # missing figures were drawn


def test_report_redraw_draws_existing_figures_again(small_study: Path, capsys) -> None:
    assert main(["report", str(small_study), "--format", "md"]) == 0
    summary = small_study / "figures" / "summary.png"
    before = summary.stat().st_mtime_ns
    assert main(["report", str(small_study), "--format", "md"]) == 0
    assert summary.stat().st_mtime_ns == before  # kept: it already existed
    assert main(["report", str(small_study), "--format", "md", "--redraw"]) == 0
    assert summary.stat().st_mtime_ns > before  # drawn again
    capsys.readouterr()


def test_report_json_writes_the_findings(small_study: Path, capsys) -> None:
    assert main(["report", str(small_study), "--format", "json"]) == 0
    path = Path(capsys.readouterr().out.strip())
    assert path == small_study / "report.json"
    records = json.loads(path.read_text())
    assert records and {"finding", "verdict", "p", "p_raw", "n"} <= set(records[0])
    assert not (small_study / "figures").exists()  # json draws no figures


def test_report_help_prints_percent_once(capsys) -> None:
    with pytest.raises(SystemExit):
        main(["report", "--help"])
    out = capsys.readouterr().out
    assert "95 % CIs" in out and "%%" not in out
    assert "{md,html,json}" in out


@pytest.mark.parametrize("command", ["plot", "report"])
def test_bad_results_directory_gives_one_line_error(tmp_path: Path, capsys, command: str) -> None:
    assert main([command, str(tmp_path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == (
        f"selftouch: error: RESULTS directory '{tmp_path}' has no complete trials (no meta.json "
        "found). "
        "Run `selftouch run` first.\n"
    )
    assert main([command, str(tmp_path / "missing")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_report_out_directory_is_refused(small_study: Path, tmp_path: Path, capsys) -> None:
    assert main(["report", str(small_study), "--out", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_hook_registers_both_commands_with_func() -> None:
    parser = argparse.ArgumentParser(prog="selftouch")
    add_commands(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["plot", "R"])
    assert args.format == "both" and callable(args.func)
    args = parser.parse_args(["report", "R", "--format", "html", "--out", "x.html"])
    assert (args.format, args.out, args.redraw) == ("html", "x.html", False)
    with pytest.raises(SystemExit):
        parser.parse_args(["plot", "R", "--format", "svg"])
