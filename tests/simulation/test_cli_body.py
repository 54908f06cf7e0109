"""The body commands of the CLI: skin, reach, show."""

import csv
import io
import json

import numpy as np
import pytest

from selftouch.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_skin_prints_the_taxel_table(capsys):
    code, out, _ = run(capsys, "skin", "--part", "torso", "--resolution", "high")
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert len(rows) == 250
    assert list(rows[0]) == ["id", "triangle", "x", "y", "z", "nx", "ny", "nz", "u", "v"]
    assert rows[0]["id"] == "0" and rows[-1]["triangle"] == "24"
    # the high-res torso default projection is the cylinder: |u| reaches beyond the chest's y
    assert max(abs(float(r["u"])) for r in rows) > 0.085


def test_skin_json_parent_frame_adds_the_casing_offset(capsys):
    _, casing, _ = run(capsys, "skin", "--part", "head", "--format", "json")
    _, parent, _ = run(capsys, "skin", "--part", "head", "--format", "json", "--frame", "parent")
    a, b = json.loads(casing), json.loads(parent)
    assert a["projection"] == "planar" and len(a["taxels"]) == 24
    assert np.isclose(b["taxels"][3]["z"] - a["taxels"][3]["z"], 0.010)
    assert np.isclose(a["taxels"][3]["u"], a["taxels"][3]["y"])  # planar: u = y


def test_skin_bad_projection_is_a_clear_error(capsys):
    code, _, err = run(capsys, "skin", "--part", "torso", "--projection", "sleeve")
    assert code == 2
    assert "'projection' parameter for part 'torso' must be one of" in err


@pytest.mark.parametrize("mode", ["fast", "physical"])
def test_reach_home_json(capsys, mode):
    code, out, _ = run(
        capsys,
        "reach",
        "--part",
        "torso",
        "--posture",
        "home",
        "--mode",
        mode,
        "--json",
        "--motor-noise",
        "0",
    )
    assert code == 0
    document = json.loads(out)
    assert document["mode"] == mode and document["repeat"] == 1
    (record,) = document["outcomes"]
    assert record["part"] == "torso" and record["contact_geom"] == "tip"
    assert record["target_touched"] and len(record["observation"]) == 2
    assert record["mode"] == mode and record["steps"] > 0
    assert record["target_q"] == record["commanded_q"]


def test_reach_repeat_prints_one_document_with_every_outcome(capsys):
    argv = ("reach", "--part", "torso", "--posture", "home", "--repeat", "20", "--seed", "1")
    code, out, _ = run(capsys, *argv, "--json")
    assert code == 0
    noisy = json.loads(out)
    assert noisy["seed"] == 1 and noisy["motor_noise"] > 0 and noisy["collisions"] == "hand"
    assert len(noisy["outcomes"]) == 20 and sum(noisy["summary"].values()) == 20
    assert len({(r["part"], r["taxel"]) for r in noisy["outcomes"]}) >= 2
    assert len(noisy["summary"]) >= 2
    _, again, _ = run(capsys, *argv, "--json")
    assert json.loads(again) == noisy  # seeded
    _, out, _ = run(capsys, *argv, "--json", "--motor-noise", "0")
    quiet = json.loads(out)
    assert len(quiet["summary"]) == 1 and list(quiet["summary"].values()) == [20]
    assert len({json.dumps(r) for r in quiet["outcomes"]}) == 1
    code, text, _ = run(capsys, *argv, "--repeat", "3")
    assert code == 0 and text.startswith("[1/3] ") and "outcomes:" in text


def test_reach_collision_rule_option(capsys):
    posture = "--posture=0.45,0.27,1.2,1.23,-1.63"  # the upper arm on the chest
    argv = ("reach", posture, "--motor-noise", "0", "--json")
    _, out, _ = run(capsys, *argv, "--collisions", "all")
    assert json.loads(out)["outcomes"][0]["contact_geom"] == "upper_arm"
    _, out, _ = run(capsys, *argv)
    assert json.loads(out)["outcomes"][0]["contacts"] == 0


@pytest.mark.parametrize("form", [("--posture", "-0.5,0,0,0,0"), ("--posture=-0.5,0,0,0,0",)])
def test_reach_negative_postures(capsys, form):
    code, out, err = run(capsys, "reach", *form, "--json", "--mode", "fast")
    assert code == 0, err
    assert json.loads(out)["target"] == [-0.5, 0.0, 0.0, 0.0, 0.0]


def test_reach_zero_and_explicit_postures(capsys):
    code, out, _ = run(capsys, "reach", "--posture", "zero", "--json")
    assert code == 0 and json.loads(out)["outcomes"][0]["taxel"] is None
    code, out, _ = run(capsys, "reach", "--posture", "5,0,0,0.5,0", "--json")
    record = json.loads(out)["outcomes"][0]
    assert code == 0 and record["clipped"] == ["RShoulderPitch"]
    code, out, _ = run(capsys, "reach", "--part", "head", "--posture", "home", "--motor-noise", "0")
    assert code == 0 and "touched head taxel" in out


@pytest.mark.parametrize(
    "argv, message",
    [
        (("--posture", "1,2"), "--posture needs 5 values for joints ['RShoulderPitch'"),
        (("--posture", "a,b,c,d,e"), "--posture must be 'home', 'zero' or 5 comma-separated"),
        (("--posture", "nan,0,0,0,0"), "--posture values must be finite"),
        (("--repeat", "0"), "argument --repeat: must be an integer in [1, 100000]; got '0'."),
        (("--seed", "-1"), "argument --seed: must be an integer in [0, 9223372036854775807]"),
        (("--motor-noise", "-0.1"), "argument --motor-noise: must be a finite number >= 0 (rad)"),
        (("--motor-noise", "inf"), "argument --motor-noise: must be a finite number >= 0 (rad)"),
        (("--collisions", "arms"), "argument --collisions: invalid choice: 'arms'"),
    ],
)
def test_reach_bad_options(capsys, argv, message):
    code, _, err = run(capsys, "reach", *argv)
    assert code == 2 and message in err


@pytest.mark.parametrize(
    "argv, message",
    [
        (("--width", "0"), "argument --width: must be an integer in [16, 1600]; got '0'."),
        (("--height", "99999"), "argument --height: must be an integer in [16, 1200]"),
        (("--width", "wide"), "argument --width: must be an integer in [16, 1600]; got 'wide'."),
    ],
)
def test_show_bad_sizes_name_the_option(capsys, argv, message):
    code, _, err = run(capsys, "show", *argv)
    assert code == 2 and message in err and "MUJOCO_GL" not in err


def test_show_refuses_a_directory_or_a_non_png_out(capsys, tmp_path):
    code, _, err = run(capsys, "show", "--out", str(tmp_path))
    assert code == 2 and f"--out must be a .png file, not a directory; got {str(tmp_path)!r}" in err
    assert not (tmp_path.parent / (tmp_path.name + ".png")).exists()
    code, _, err = run(capsys, "show", "--out", str(tmp_path / "picture.jpg"))
    assert code == 2 and "--out must be a .png file" in err


def test_show_too_small_for_its_caption_says_so(capsys, tmp_path):
    argv = ["show", "--posture", "home", "--width", "100", "--height", "60"]
    code, _, err = run(capsys, *argv, "--out", str(tmp_path / "tiny.png"))
    assert code == 2 and "--height 60: A 100 x 60 picture leaves too little room" in err
    assert not (tmp_path / "tiny.png").exists()


@pytest.mark.slow
def test_show_renders_the_touched_taxel_visibly(capsys, tmp_path):
    out_file = tmp_path / "torso.png"
    code, out, err = run(
        capsys,
        "show",
        "--part",
        "torso",
        "--resolution",
        "high",
        "--posture",
        "home",
        "--motor-noise",
        "0",
        "--out",
        str(out_file),
        "--width",
        "400",
        "--height",
        "300",
    )
    assert code == 0, err
    import matplotlib.image

    image = matplotlib.image.imread(out_file)[..., :3]
    assert image.shape == (300, 400, 3)  # the requested size: caption and legend inside
    # a real picture: many distinct colours, not a blank frame
    assert len(np.unique(image.reshape(-1, 3).round(2), axis=0)) > 200
    # the close-up (top right, arm hidden) shows the touched taxel green and the 3 other activated
    # taxels the caption names orange (selftouch.palette), each a blob of pixels
    from scipy import ndimage

    inset = image[:130, 260:]
    r, g, b = inset[..., 0], inset[..., 1], inset[..., 2]
    green = (g > r + 0.25) & (g > b + 0.05)
    orange = (r > b + 0.45) & (g > b + 0.25) & (r > g + 0.1)
    assert ndimage.label(green)[1] >= 1 and green.sum() >= 10
    assert ndimage.label(orange)[1] >= 3 and orange.sum() >= 30


def test_show_defaults_to_low_resolution():
    from selftouch.cli import build_parser

    args = build_parser().parse_args(["show"])
    assert args.resolution == "low" and args.mode == "physical"
