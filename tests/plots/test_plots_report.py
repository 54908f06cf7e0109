"""The report: tables and findings from the saved files, rendered by the templates, checked in a
real browser."""

from __future__ import annotations

import html as html_lib
import json
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib.image
import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgb
from scipy import stats

from selftouch.plots import load_results, plot_results, write_report
from selftouch.plots.analysis import BOOTSTRAP_SEED, bootstrap_ci, welch_test
from selftouch.plots.figures import strategy_styles
from selftouch.plots.labels import STAND_IN_TEST_SETS
from selftouch.plots.tables import strategy_tests, summary_table

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _final_csv(study: Path, experiment: str) -> pd.DataFrame:
    """The last metrics.csv row of every complete trial, read directly from disk."""
    rows = []
    for trial in sorted((study / experiment).glob("trial-*")):
        if (trial / "meta.json").is_file():
            rows.append(pd.read_csv(trial / "metrics.csv").iloc[-1])
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def small_study(tmp_path_factory: pytest.TempPathFactory, make_study) -> Path:
    """right hand -> torso low-res and head high-res (the stand-in test set), 3 strategies."""
    root = tmp_path_factory.mktemp("report") / "study"
    return make_study(root, settings=("right-torso-low", "right-head-high"), incomplete_trials=1)


@pytest.fixture(scope="module")
def reports(small_study: Path) -> dict[str, Path]:
    plot_results(small_study, formats=("png",))  # the reports use the PNGs (PDFs: slower)
    return {fmt: write_report(small_study, fmt) for fmt in ("md", "html", "json")}


def test_bootstrap_ci_is_seeded_and_brackets_the_mean() -> None:
    x = np.array([1.3, 2.1, 4.7, 8.2, 3.9, 0.4, 5.5])
    lo, hi = bootstrap_ci(x)
    assert lo < x.mean() < hi
    assert (lo, hi) == bootstrap_ci(x)  # same seed, same interval
    assert (lo, hi) != bootstrap_ci(x, seed=BOOTSTRAP_SEED + 1)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    means = x[rng.integers(0, 7, size=(10_000, 7))].mean(axis=1)
    assert (lo, hi) == tuple(np.percentile(means, [2.5, 97.5]))
    assert np.isnan(bootstrap_ci([1.0])[0])


def test_welch_test_matches_scipy() -> None:
    a, b = [1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 9.0, 12.0]
    w = welch_test(a, b)
    ref = stats.ttest_ind(a, b, equal_var=False)
    assert w.statistic == pytest.approx(ref.statistic) and w.p == pytest.approx(ref.pvalue)
    assert w.effect == pytest.approx(2.5 - 6.6)
    one = welch_test(a, b, alternative="less")
    assert one.p == pytest.approx(ref.pvalue / 2)
    assert np.isnan(welch_test([1.0], b).p)
    assert welch_test([1.0, 1.0], [1.0, 1.0]).p == 1.0  # no difference at all
    assert welch_test([2.0, 2.0], [1.0, 1.0], alternative="greater").p == 0.0


def test_summary_table_values(small_study: Path) -> None:
    r = load_results(small_study)
    tab = summary_table(r, "right-torso-low").set_index("strategy")
    assert list(tab.index) == ["rmb", "rgb", "dgb-32x32"]
    for strategy in tab.index:
        raw = _final_csv(small_study, f"right-torso-low__{strategy}")
        row = tab.loc[strategy]
        assert row["trials"] == 3 and row["iteration"] == 1000 and row["n_targets"] == 25
        assert row["eval_repeats"] == 2
        mre = raw["mre_cm"].dropna()
        assert row["mre_cm_mean"] == pytest.approx(mre.mean())
        assert row["mre_cm_sd"] == pytest.approx(mre.std(ddof=1))
        assert row["exact_rate_mean"] == pytest.approx(raw["exact_rate"].mean())
        assert row["unreached_mean"] == pytest.approx(raw["unreached"].mean())
        assert (row["mre_cm_ci_low"], row["mre_cm_ci_high"]) == bootstrap_ci(mre.to_numpy())


def test_strategy_tests_against_the_best(small_study: Path) -> None:
    r = load_results(small_study)
    t = strategy_tests(r, "right-torso-low")
    mre = t[t["metric"] == "mre_cm"]
    raw = {s: _final_csv(small_study, f"right-torso-low__{s}") for s in ("rmb", "rgb", "dgb-32x32")}
    means = {s: d["mre_cm"].mean() for s, d in raw.items()}
    best = min(means, key=means.get)
    assert set(mre["best"]) == {best}
    for row in mre.itertuples():
        ref = stats.ttest_ind(raw[row.strategy]["mre_cm"], raw[best]["mre_cm"], equal_var=False)
        assert row.p == pytest.approx(ref.pvalue)
    assert len(t[t["metric"] == "reached_exact"]) == 2


@pytest.mark.slow
def test_markdown_report(small_study: Path, reports: dict[str, Path]) -> None:
    path = reports["md"]
    assert path == small_study / "report.md"
    text = path.read_text()
    assert text.startswith("# selftouch report")
    # contents first, then the findings table, before any figure
    contents, findings, figures = (
        text.index(h) for h in ("## Contents", "## The findings", "## Figures")
    )
    assert contents < findings < figures
    assert "| finding | setting | basis | compared at | verdict |" in text
    assert "[The findings, checked on these results](#findings)" in text
    assert '<a id="setting-right-torso-low"></a>' in text
    assert "## Setting: right hand \u2192 torso, low-res" in text
    # the RGB row of the low-res table holds the CSV's numbers
    raw = _final_csv(small_study, "right-torso-low__rgb")
    cell = f"{raw['mre_cm'].mean():.2f} \u00b1 {raw['mre_cm'].std(ddof=1):.2f}"
    row = next(line for line in text.splitlines() if line.startswith("| RGB |"))
    assert cell in row
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert "figures/observation_right-torso-low.png" in links
    assert all((small_study / link).is_file() for link in links)
    assert "6 incomplete trial(s) skipped" in text
    assert STAND_IN_TEST_SETS[("head", "high")] in text
    assert "95 %% CI" not in text


@pytest.mark.slow
def test_html_report_is_self_contained(small_study: Path, reports: dict[str, Path]) -> None:
    text = reports["html"].read_text()
    assert text.startswith("<!DOCTYPE html>") and "<style>" in text
    assert "http://" not in text and "https://" not in text and "<script" not in text
    srcs = re.findall(r'<img src="([^"]+)"', text)
    assert len(srcs) == len(list((small_study / "figures").glob("*.png")))
    assert all(s.startswith("data:image/png;base64,") for s in srcs)
    # every contents link has its target, and the findings table comes first
    anchors = re.findall(r'<a href="#([^"]+)"', text)
    ids = set(re.findall(r'id="([^"]+)"', text))
    assert anchors and set(anchors) <= ids
    assert text.index('<nav id="contents">') < text.index('<table class="findings">')
    assert text.index('<table class="findings">') < text.index("<figure")
    assert '<td class="t na">too few trials</td>' in text  # 3 trials per group
    assert STAND_IN_TEST_SETS[("head", "high")] in html_lib.unescape(text)
    copy = reports["html"].with_name("moved.html")  # no other file needed: it moves freely
    shutil.copy(reports["html"], copy)
    with pytest.raises(ValueError, match=re.escape("format must be one of ['md', 'html', 'json']")):
        write_report(small_study, "pdf")


@pytest.mark.slow
def test_json_report(small_study: Path, reports: dict[str, Path]) -> None:
    records = json.loads(reports["json"].read_text())
    assert isinstance(records, list) and records
    assert {"finding", "setting", "verdict", "rule", "statistic", "p", "n", "p_raw"} <= set(
        records[0]
    )
    assert {r["finding"] for r in records} >= {
        "RMB generates almost no touches",
        "Goal babbling touches far more than RMB",
        "DGB reaches the most taxels (best coverage)",
        "The hardest taxels are on the sides of the torso",
    }
    assert {r["verdict"] for r in records} == {"too few trials"}  # 3 trials per group


def _chromium(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
    ]
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run(
            [str(CHROMIUM), *flags, f"--user-data-dir={profile}", *args],
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None,
    reason="no Chromium browser installed (apt-get install chromium); .ci/run installs it",
)
def test_html_report_renders_in_a_browser(reports: dict[str, Path], tmp_path: Path) -> None:
    report = reports["html"]
    n_img = report.read_text().count("<img ")
    # 1. every image decodes: a copy with a probe script records each img's natural size
    probe = tmp_path / "probe.html"
    script = (
        "<script>window.addEventListener('load', () => { document.body.setAttribute("
        "'data-probe', JSON.stringify(Array.from(document.images).map("
        "i => [i.complete, i.naturalWidth, i.naturalHeight]))); });</script>"
    )
    broken = '<img src="data:image/png;base64,iVBORw0KGgoAAAA" alt="control">'  # must fail
    probe.write_text(report.read_text().replace("</body>", broken + script + "</body>"))
    out = _chromium("--virtual-time-budget=20000", "--dump-dom", probe.as_uri())
    match = re.search(r'data-probe="([^"]*)"', out.stdout)
    assert match, out.stderr[-2000:]
    *sizes, control = json.loads(html_lib.unescape(match.group(1)))
    assert control[1] == 0  # the probe sees a broken image
    assert len(sizes) == n_img > 0
    assert all(complete and w > 300 and h > 150 for complete, w, h in sizes), sizes
    # 2. the page renders: a screenshot of the whole page is not blank and shows the figures
    shot = tmp_path / "shot.png"
    _chromium(f"--screenshot={shot}", "--window-size=1200,20000", report.as_uri())
    img = matplotlib.image.imread(shot)[..., :3]
    assert img.shape[:2] == (20000, 1200)
    assert (img.min(axis=-1) < 0.9).mean() > 0.02  # not blank: ink on over 2 % of the page
    colour = np.array(to_rgb(strategy_styles(["rmb"])["rmb"]["color"]))
    assert int((np.abs(img - colour).max(axis=-1) < 0.08).sum()) > 200  # RMB's orange curves
    # 3. the page fits its window: no horizontal page scroll at 1000-1400 px (a wide table
    # scrolls inside its own box), and every table box is visible in full width
    widths = (
        "<script>window.addEventListener('load', () => { document.body.setAttribute("
        "'data-widths', JSON.stringify([document.documentElement.scrollWidth, window.innerWidth, "
        "Array.from(document.querySelectorAll('table')).map(t => [t.parentElement.className, "
        "t.parentElement.getBoundingClientRect().right]) ])); });</script>"
    )
    sized = tmp_path / "sized.html"
    sized.write_text(report.read_text().replace("</body>", widths + "</body>"))
    for window in (1400, 1000):
        out = _chromium(
            f"--window-size={window},900",
            "--virtual-time-budget=20000",
            "--dump-dom",
            sized.as_uri(),
        )
        match = re.search(r'data-widths="([^"]*)"', out.stdout)
        assert match, out.stderr[-2000:]
        page, viewport, tables = json.loads(html_lib.unescape(match.group(1)))
        assert viewport == window and page <= viewport, (window, page)
        assert tables and all(box == "scroll" and right <= viewport for box, right in tables)
