"""The iCub through the same commands: TaskSpec, names and hash, ``run``, ``skin``, ``show``,
``report``, the ``icub`` study preset, ``view``'s refusal and the missing extra's exit 2."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest

from selftouch import cli
from selftouch.experiments.config import ExperimentConfig
from selftouch.experiments.presets import ICUB_NOISE, ICUB_STRATEGIES, study_preset
from selftouch.experiments.variants import hashed_data
from selftouch.robot import icub as icub_robot
from selftouch.robot.icub_skin import icub_skin_part
from selftouch.simulation.spec import TaskSpec
from selftouch.validation import ParameterError

ROOT = Path(__file__).resolve().parents[2]
SKIN_CSV = ROOT / "src" / "selftouch" / "robot" / "data" / "icub_skin.csv"
EXTRA = 'pip install "selftouch[icub]"'


def test_the_icub_spec_has_its_own_values():
    spec = TaskSpec(body="icub", part="forearm", metric="graph", mode="fast")
    assert spec.name == "icub-forearm"
    cases = {
        "part": dict(part="head"),
        "hand": dict(hand="left"),
        "resolution": dict(resolution="high"),
        "projection": dict(projection="planar"),
    }
    for field, values in cases.items():
        with pytest.raises(ParameterError, match=rf"^The '{field}' parameter of TaskSpec .*'icub'"):
            TaskSpec(body="icub", **values)
    with pytest.raises(ParameterError, match=r"'part' parameter .* body 'nao'"):
        TaskSpec(part="forearm")


def test_icub_names_and_hash_carry_the_robot_and_its_model():
    config = ExperimentConfig(body="icub", part="torso", strategy="rgb")
    assert config.name == "icub-torso__rgb"
    version = hashed_data(config)["task_version"]
    assert version == (
        f"icub:iCubGazeboV2_5@icub-models-{icub_robot.icub_models_version()}/icub-task-1"
    )
    nao = ExperimentConfig(strategy="rgb")
    assert nao.hash != config.hash and nao.name == "right-torso-low__rgb"
    assert ExperimentConfig(body="icub", part="forearm", strategy="rgb").hash != config.hash


def test_robot_is_an_alias_of_body():
    args = cli.build_parser().parse_args(["run", "--robot", "icub"])
    assert args.body == "icub"
    assert cli.build_parser().parse_args(["run", "--body", "toy"]).body == "toy"


def test_the_icub_study_preset():
    study = study_preset("icub")
    names = [e.name for e in study.experiments]
    noise = ("", "@sigma0.4rad", "@sigma0.1range", "@sigma0.2rad")  # the Nao's tuned low-res torso
    assert names == [
        f"icub-{p}__{s}{n}"
        for p in ("torso", "forearm")
        for s, n in zip(ICUB_STRATEGIES, noise, strict=True)
    ]
    assert ICUB_STRATEGIES == ("rmb", "rgb", "dgb-15x15", "dgb-32x32")
    for e in study.experiments:
        assert (e.body, e.n_trials, e.n_iterations, e.mode) == ("icub", 10, 1000, "physical")
        if e.strategy != "rmb":
            assert (e.inverse_sigma, e.inverse_sigma_unit) == ICUB_NOISE[e.strategy]


def test_skin_lists_the_chest_taxels_as_the_calibration_figures(capsys):
    code = cli.main(["skin", "--robot", "icub", "--part", "torso", "--format", "csv"])
    out = capsys.readouterr().out
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert list(rows[0]) == ["id", "triangle", "x", "y", "z", "nx", "ny", "nz", "u", "v"]
    lines = [line for line in SKIN_CSV.read_text().splitlines() if not line.startswith("#")]
    figures = [r for r in csv.DictReader(lines) if r["part"] == "torso"]
    assert len(rows) == len(figures) == 430
    got = np.array([[float(r[k]) for k in "xyz"] for r in rows])
    want = np.array([[float(r[k]) for k in "xyz"] for r in figures])
    np.testing.assert_allclose(got, want, atol=1e-6)
    assert [int(r["id"]) for r in rows] == list(range(430))
    normals = np.array([[float(r[k]) for k in ("nx", "ny", "nz")] for r in rows])
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
    chest = icub_skin_part("torso")
    np.testing.assert_allclose(normals, chest.skin.normals, atol=1e-6)
    uv = np.array([[float(r["u"]), float(r["v"])] for r in rows])
    np.testing.assert_allclose(uv, chest.taxels_2d(), atol=1e-6)
    assert [int(r["triangle"]) for r in rows] == [int(t) for t in chest.skin.triangle]


def test_skin_json_of_the_forearm_and_refusals(capsys):
    assert cli.main(["skin", "--robot", "icub", "--part", "forearm", "--format", "json"]) == 0
    document = json.loads(capsys.readouterr().out)
    assert document["skin_part"] == "l_forearm" and len(document["taxels"]) == 240
    assert document["frame"] == "link l_forearm" and document["projection"] == "icub-sleeve"
    for argv, word in (
        (["--part", "head"], "--part"),
        (["--resolution", "high"], "--resolution"),
        (["--frame", "casing"], "--frame casing"),
    ):
        assert cli.main(["skin", "--robot", "icub", *argv]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and word in err
    assert cli.main(["skin", "--robot", "nao", "--part", "forearm"]) == 2
    assert "--robot nao" in capsys.readouterr().err


def test_show_draws_the_icub_and_the_touched_taxel(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    out = tmp_path / "icub.png"
    argv = ["show", "--robot", "icub", "--part", "torso", "--motor-noise", "0", "--mode", "fast"]
    code = cli.main([*argv, "--out", str(out), "--width", "400", "--height", "300"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    from PIL import Image

    with Image.open(out) as image:
        assert image.size == (400, 300)
        pixels = np.asarray(image.convert("RGB")).reshape(-1, 3).astype(int)
    green = np.array([0, 158, 115])  # the touched taxel's colour (palette: Okabe-Ito green)
    assert np.any(np.abs(pixels - green).sum(axis=1) < 60)


def test_view_refuses_the_icub(capsys):  # the gym env runs it: tests/gym/test_icub_env.py
    assert cli.main(["view", "--robot", "icub"]) == 2
    assert "selftouch view: error:" in capsys.readouterr().err


@pytest.fixture(scope="module")
def icub_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("icub") / "res"
    argv = ["run", "--robot", "icub", "--part", "forearm", "--mode", "fast", "--strategy", "rgb"]
    argv += ["--trials", "1", "--iterations", "10", "--eval-every", "10", "--quiet"]
    code = cli.main([*argv, "--workers", "1", "--out", str(out)])
    assert code == 0
    return out


def test_run_writes_icub_results_and_figures(icub_results):
    directory = icub_results / "icub-forearm__rgb"
    space = json.loads((directory / "space.json").read_text())
    assert space["body"] == "icub" and space["projection"] == "icub-sleeve"
    assert space["env_version"].startswith("icub:iCubGazeboV2_5@icub-models-")
    assert space["n_taxels"] == 240 and len(space["joints"]) == 7
    with (directory / "taxels.csv").open() as handle:
        taxels = list(csv.DictReader(handle))
    assert len(taxels) == 240 and sum(r["is_test"] == "True" for r in taxels) == 24
    from selftouch.simulation.icub_reachability import icub_table_reachable

    table = icub_table_reachable("forearm", space["env_version"])
    assert table is not None and [r["reachable"] == "True" for r in taxels] == table
    meta = json.loads((directory / "trial-000" / "meta.json").read_text())
    assert "icub:" in json.dumps(meta)
    figures = {p.name for p in (icub_results / "figures").glob("*.png")}
    assert {"observation_icub-forearm.png", "mre_vs_iterations.png"} <= figures


def test_report_on_icub_results(icub_results, capsys):
    capsys.readouterr()
    code = cli.main(["report", str(icub_results)])
    captured = capsys.readouterr()
    assert code == 0, captured.err[-2000:]
    report = (icub_results / "report.md").read_text()
    assert "iCub, right hand \u2192 left forearm" in report


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--robot", "icub", "--part", "torso", "--trials", "2", "--iterations", "200"],
        ["study", "icub", "--trials", "2", "--iterations", "200"],
        ["show", "--robot", "icub", "--part", "torso"],
        ["reach", "--robot", "icub", "--part", "forearm"],
    ],
    ids=lambda argv: argv[0],
)
def test_without_the_extra_every_command_exits_2_in_one_line(
    argv, tmp_path, capsys, no_icub_models
):
    icub_robot.load_icub.cache_clear()
    out = ["--out", str(tmp_path / ("x.png" if argv[0] == "show" else "res"))]
    code = cli.main([*argv, *(out if argv[0] != "reach" else [])])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and EXTRA in err and "Traceback" not in err
    assert err.startswith(f"selftouch {argv[0]}: error: icub-models is not installed")
    assert not (tmp_path / "res").exists() and not (tmp_path / "x.png").exists()
    icub_robot.load_icub.cache_clear()
