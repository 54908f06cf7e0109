"""Report and figures: never written through a planted link; raw HTML inert in Markdown;
trials of different versions listed."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from selftouch.plots import load_results, plot_results
from selftouch.plots.report import render, trial_versions, write_report


def _copy(study_dir: Path, tmp_path: Path) -> Path:
    out = tmp_path / "res"
    shutil.copytree(study_dir, out)
    return out


def test_planted_links_at_the_old_temporary_names_are_not_followed(study_dir, tmp_path):
    out = _copy(study_dir, tmp_path)
    victim = tmp_path / "victim"
    victim.write_text("keep")
    (out / "figures").mkdir(exist_ok=True)
    (out / "figures" / ".summary.png.tmp").symlink_to(victim)
    (out / ".report.json.tmp").symlink_to(victim)
    (out / "report.md").symlink_to(victim)
    plot_results(out, formats=("png",))
    write_report(out, "json")
    write_report(out, "md")
    assert victim.read_text() == "keep"
    assert (out / "figures" / "summary.png").read_bytes()[:4] == b"\x89PNG"
    assert not (out / "report.md").is_symlink()


def test_markdown_report_makes_raw_html_inert(study_dir, tmp_path):
    out = _copy(study_dir, tmp_path)
    results = load_results(out)
    from selftouch.plots.report import report_context

    context = report_context(results, "md", out / "report.md", out / "figures")
    context["title"] = "x <script>alert(1)</script> & p < 0.05"
    text = render(context, "md")
    assert "<script>" not in text and "</script>" not in text
    assert "&lt;script>alert(1)&lt;/script> & p < 0.05" in text


def test_mixed_versions_are_listed_in_every_report_format(study_dir, tmp_path):
    out = _copy(study_dir, tmp_path)
    results = load_results(out)
    assert len(trial_versions(results)) == 1
    e = results.experiments[0]
    trial = e.path / "trial-000"
    meta = json.loads((trial / "meta.json").read_text())
    meta["versions"] = {"selftouch": "0.0.1", "mujoco": "2.0"}
    (trial / "meta.json").write_text(json.dumps(meta))
    results = load_results(out)
    versions = trial_versions(results)
    assert versions["selftouch 0.0.1 (MuJoCo 2.0)"] == [f"{e.name}/trial-000"]
    text = write_report(out, "md", results=results).read_text()
    assert "different versions" in text and "selftouch 0.0.1 (MuJoCo 2.0)" in text
    records = json.loads(write_report(out, "json", results=results).read_text())
    assert records[-1]["finding"] == "mixed-versions"
